// Runs a command against a throwaway PostgreSQL and, optionally, a
// dashboard serving it:
//
//   dashboard_fixture [--dashboard BIN] [--scenario a.yaml --scenario b.yaml]
//                     [--missions 12]
//                     [--simcov BIN --fly a.yaml [--fly-drones 3]
//                      [--fly-k 2] [--fly-max-sim-time 900] [--log-dir D]]
//                     -- node dashboard.test.mjs ...
//
// starts a private cluster (storage/testing/test_cluster.h), creates a
// migrated database and stores sample missions with the scenarios' scenes
// in it; with --simcov and --fly, then flies one real mission into it
// (`simcov run --scenario FLY ... --db CONNINFO`: every service and agent as
// its own process), checks that it was stored with a trajectory per drone
// and passes its id as REAL_MISSION_ID; with --dashboard, starts `BIN --db
// CONNINFO --listen 127.0.0.1:0` and reads its "listening on HOST:PORT"
// line. The command runs with SIMCOV_TEST_DB=CONNINFO (and
// DASHBOARD_URL=http://HOST:PORT) in its environment; the fixture stops the
// dashboard and exits with the command's exit code (the cluster is deleted
// at exit).
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "services/dashboard/testing/sample_data.h"
#include "storage/pg_store.h"
#include "storage/testing/test_cluster.h"

extern char** environ;

namespace {

// Starts argv[0] with stdout on a pipe; returns the pid and the read end.
pid_t Spawn(const std::vector<std::string>& args, int* stdout_fd) {
  std::vector<char*> argv;
  for (const std::string& a : args)
    argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  int fds[2];
  if (pipe(fds) != 0) return -1;
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_addclose(&actions, fds[0]);
  pid_t pid = -1;
  const int rc =
      posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(fds[1]);
  if (rc != 0) {
    close(fds[0]);
    return -1;
  }
  *stdout_fd = fds[0];
  return pid;
}

// Copies what a child writes to `fd` to our stdout until it closes.
void CopyThrough(int fd) {
  char buffer[4096];
  ssize_t n;
  while ((n = read(fd, buffer, sizeof buffer)) > 0) {
    fwrite(buffer, 1, static_cast<size_t>(n), stdout);
  }
  fflush(stdout);
  close(fd);
}

simcov::storage::PgStoreOptions PgOptions(const std::string& conninfo) {
  simcov::storage::PgStoreOptions options;
  options.conninfo = conninfo;
  return options;
}

int ExitCode(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

// Reads what a child writes to `fd` until it closes.
std::string ReadAll(int fd) {
  std::string out;
  char buffer[4096];
  ssize_t n;
  while ((n = read(fd, buffer, sizeof buffer)) > 0) {
    out.append(buffer, static_cast<size_t>(n));
  }
  close(fd);
  return out;
}

struct Flight {
  std::string simcov;    // simcov binary
  std::string scenario;  // scenario file to fly
  int drones = 3;
  int k = 2;
  double max_sim_time_s = 900;
  std::string log_dir;  // service and agent logs ("" = the cluster's dir)
};

// Flies one real mission into `conninfo` (after `stored` sample missions)
// and returns its id; checks it is the newest mission, with the drones asked
// for and a trajectory for each.
absl::StatusOr<int64_t> FlyMission(const Flight& f, const std::string& conninfo,
                                   size_t stored) {
  const std::string cluster_dir =
      simcov::storage::testing::TestCluster::Get().dir();
  const std::string log_dir =
      f.log_dir.empty() ? cluster_dir + "/simcov-run-logs" : f.log_dir;
  std::filesystem::create_directories(log_dir);
  // A var/ of its own: the run must neither start nor flush into anyone
  // else's embedded cluster or spool.
  setenv("SIMCOV_VAR_DIR", (cluster_dir + "/var").c_str(), 1);
  const std::vector<std::string> args = {f.simcov,
                                         "run",
                                         "--scenario",
                                         f.scenario,
                                         "--drones",
                                         std::to_string(f.drones),
                                         "--k",
                                         std::to_string(f.k),
                                         "--variant",
                                         "AD",
                                         "--seed",
                                         "1",
                                         "--max-sim-time",
                                         std::to_string(f.max_sim_time_s),
                                         "--db",
                                         conninfo,
                                         "--log-dir",
                                         log_dir,
                                         "--log-level",
                                         "warn",
                                         "--json"};
  std::string shown;
  for (const std::string& a : args) shown += (shown.empty() ? "" : " ") + a;
  std::fprintf(stderr, "flying: %s\n", shown.c_str());
  int out = -1;
  const pid_t child = Spawn(args, &out);
  if (child < 0) {
    return absl::FailedPreconditionError("cannot run " + f.simcov);
  }
  const std::string output = ReadAll(out);
  int status = 0;
  waitpid(child, &status, 0);
  // 0: completed; 1: stopped at the time limit (still stored) or failed.
  const int code = ExitCode(status);
  if (code != 0 && code != 1) {
    return absl::InternalError("simcov run exited with " +
                               std::to_string(code) + " (logs in " + log_dir +
                               "): " + output);
  }
  auto store = simcov::storage::PgStore::Connect(PgOptions(conninfo));
  if (!store.ok()) return store.status();
  simcov::storage::MissionFilter newest;
  newest.limit = 1;
  absl::StatusOr<simcov::storage::MissionPage> page =
      (*store)->ListMissions(newest);
  if (!page.ok()) return page.status();
  if (page->total != static_cast<int64_t>(stored) + 1 ||
      page->missions.empty()) {
    return absl::InternalError(
        "simcov run (exit " + std::to_string(code) + ") stored no mission: " +
        std::to_string(page->total) + " missions after " +
        std::to_string(stored) + " samples; output: " + output);
  }
  const int64_t id = page->missions[0].id;
  absl::StatusOr<simcov::storage::MissionRecord> record =
      (*store)->GetMission(id);
  if (!record.ok()) return record.status();
  std::set<int> flown;
  for (const simcov::storage::TrajectorySample& t : record->trajectories) {
    flown.insert(t.drone_id);
  }
  if (record->drones != f.drones ||
      static_cast<int>(flown.size()) != f.drones) {
    return absl::InternalError("mission " + std::to_string(id) + " has " +
                               std::to_string(record->drones) +
                               " drones and trajectories of " +
                               std::to_string(flown.size()) + ", expected " +
                               std::to_string(f.drones));
  }
  std::fprintf(
      stderr,
      "flew mission %lld: %s after %.1f s simulated, coverage %.0f "
      "%%, %zu trajectory samples\n",
      static_cast<long long>(id),
      std::string(simcov::storage::MissionStatusName(record->status)).c_str(),
      record->mission_time_s, 100 * record->coverage_fraction,
      record->trajectories.size());
  return id;
}

}  // namespace

int main(int argc, char** argv) {
  std::string dashboard;
  simcov::dashboard::testing::SampleDataOptions data;
  Flight flight;
  std::vector<std::string> command;
  CLI::App app{"runs a command against a dashboard over sample missions"};
  app.add_option("--dashboard", dashboard, "simcov-dashboard binary to start");
  app.add_option("--scenario", data.scenario_files,
                 "scenario file(s) giving the missions' scenes");
  app.add_option("--missions", data.missions, "sample missions to store");
  app.add_option("--simcov", flight.simcov, "simcov binary (for --fly)");
  app.add_option("--fly", flight.scenario,
                 "then fly one real mission on this scenario (AD, seed 1)");
  app.add_option("--fly-drones", flight.drones, "its drones")
      ->capture_default_str();
  app.add_option("--fly-k", flight.k, "its k")->capture_default_str();
  app.add_option("--fly-max-sim-time", flight.max_sim_time_s,
                 "its simulated-time limit, seconds")
      ->capture_default_str();
  app.add_option("--log-dir", flight.log_dir,
                 "where its service and agent logs go");
  app.add_option("command", command, "command to run (after --)")->required();
  CLI11_PARSE(app, argc, argv);

  const std::string conninfo =
      simcov::storage::testing::TestCluster::Get().NewDatabase();
  {
    auto store = simcov::storage::PgStore::Connect(PgOptions(conninfo));
    if (!store.ok() || !(*store)->Migrate().ok()) {
      std::fprintf(stderr, "cannot prepare the database %s\n",
                   conninfo.c_str());
      return 1;
    }
    auto ids = simcov::dashboard::testing::StoreSampleMissions(**store, data);
    if (!ids.ok()) {
      std::fprintf(stderr, "%s\n", ids.status().ToString().c_str());
      return 1;
    }
    std::fprintf(stderr, "stored %zu sample missions\n", ids->size());
    if (!flight.scenario.empty()) {
      if (flight.simcov.empty()) {
        std::fprintf(stderr, "--fly needs --simcov\n");
        return 1;
      }
      absl::StatusOr<int64_t> id = FlyMission(flight, conninfo, ids->size());
      if (!id.ok()) {
        std::fprintf(stderr, "%s\n", id.status().ToString().c_str());
        return 1;
      }
      setenv("REAL_MISSION_ID", std::to_string(*id).c_str(), 1);
    }
  }

  setenv("SIMCOV_TEST_DB", conninfo.c_str(), 1);
  if (dashboard.empty()) {
    int out = -1;
    const pid_t child = Spawn(command, &out);
    if (child < 0) {
      std::fprintf(stderr, "cannot run %s\n", command[0].c_str());
      return 1;
    }
    CopyThrough(out);
    int status = 0;
    waitpid(child, &status, 0);
    return ExitCode(status);
  }

  int out = -1;
  const pid_t server = Spawn({dashboard, "--db", conninfo, "--listen",
                              "127.0.0.1:0", "--log-level", "warn"},
                             &out);
  if (server < 0) {
    std::fprintf(stderr, "cannot start %s\n", dashboard.c_str());
    return 1;
  }
  std::string line;
  char c = 0;
  while (read(out, &c, 1) == 1 && c != '\n') line.push_back(c);
  const std::string kPrefix = "listening on ";
  if (line.rfind(kPrefix, 0) != 0) {
    std::fprintf(stderr, "the dashboard did not start (said '%s')\n",
                 line.c_str());
    kill(server, SIGTERM);
    waitpid(server, nullptr, 0);
    return 1;
  }
  const std::string url = "http://" + line.substr(kPrefix.size());
  std::fprintf(stderr, "dashboard at %s\n", url.c_str());
  setenv("DASHBOARD_URL", url.c_str(), 1);

  int ignored = -1;
  const pid_t child = Spawn(command, &ignored);
  int status = 0;
  int code = 1;
  if (child < 0) {
    std::fprintf(stderr, "cannot run %s\n", command[0].c_str());
  } else {
    CopyThrough(ignored);
    waitpid(child, &status, 0);
    code = ExitCode(status);
  }
  kill(server, SIGTERM);
  waitpid(server, &status, 0);
  close(out);
  if (ExitCode(status) != 0) {
    std::fprintf(stderr, "the dashboard exited with %d on SIGTERM\n",
                 ExitCode(status));
    if (code == 0) code = 1;
  }
  return code;
}
