// Runs a command against a throwaway PostgreSQL and, optionally, a
// dashboard serving it:
//
//   dashboard_fixture [--dashboard BIN] [--scenario a.yaml --scenario b.yaml]
//                     [--missions 12] -- node dashboard.test.mjs ...
//
// starts a private cluster (storage/testing/test_cluster.h), creates a
// migrated database and stores sample missions with the scenarios' scenes
// in it; with --dashboard, starts `BIN --db CONNINFO --listen 127.0.0.1:0`
// and reads its "listening on HOST:PORT" line. The command runs with
// SIMCOV_TEST_DB=CONNINFO (and DASHBOARD_URL=http://HOST:PORT) in its
// environment; the fixture stops the dashboard and exits with the
// command's exit code (the cluster is deleted at exit).
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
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

}  // namespace

int main(int argc, char** argv) {
  std::string dashboard;
  simcov::dashboard::testing::SampleDataOptions data;
  std::vector<std::string> command;
  CLI::App app{"runs a command against a dashboard over sample missions"};
  app.add_option("--dashboard", dashboard, "simcov-dashboard binary to start");
  app.add_option("--scenario", data.scenario_files,
                 "scenario file(s) giving the missions' scenes");
  app.add_option("--missions", data.missions, "sample missions to store");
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
