#include "cli/db_cmd.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>

#include "storage/embedded_cluster.h"
#include "storage/open_store.h"
#include "storage/spool.h"

namespace simcov::cli {
namespace {

using storage::ClusterState;
using storage::EmbeddedCluster;

// Exit code of `db status` when the cluster is not running (as pg_ctl's).
constexpr int kNotRunning = 3;

int Fail(const char* command, const absl::Status& status) {
  std::fprintf(stderr, "simcov db %s: %s\n", command,
               std::string(status.message()).c_str());
  return 1;
}

void PrintState(const ClusterState& s, const std::string& url) {
  std::printf("  data     %s\n", s.data_dir.c_str());
  std::printf("  socket   %s\n", s.socket_dir.c_str());
  std::printf("  log      %s\n", s.log_file.c_str());
  std::printf("  url      %s\n", url.c_str());
}

int Start() {
  EmbeddedCluster cluster(storage::EmbeddedClusterOptions());
  if (absl::Status s = cluster.Start(); !s.ok()) return Fail("start", s);
  absl::StatusOr<ClusterState> state = cluster.State();
  absl::StatusOr<std::string> url = cluster.Url();
  if (!state.ok()) return Fail("start", state.status());
  if (!url.ok()) return Fail("start", url.status());
  std::printf("embedded PostgreSQL running (pid %d), database %s\n",
              state->pid.value_or(0), cluster.options().database.c_str());
  PrintState(*state, *url);
  return 0;
}

int Stop() {
  EmbeddedCluster cluster(storage::EmbeddedClusterOptions());
  absl::StatusOr<ClusterState> before = cluster.State();
  if (!before.ok()) return Fail("stop", before.status());
  if (absl::Status s = cluster.Stop(); !s.ok()) return Fail("stop", s);
  std::printf(before->running ? "embedded PostgreSQL stopped\n"
                              : "embedded PostgreSQL was not running\n");
  return 0;
}

int Status() {
  EmbeddedCluster cluster(storage::EmbeddedClusterOptions());
  absl::StatusOr<ClusterState> state = cluster.State();
  absl::StatusOr<std::string> url = cluster.Url();
  if (!state.ok()) return Fail("status", state.status());
  if (!url.ok()) return Fail("status", url.status());
  if (!state->initialized) {
    std::printf(
        "embedded PostgreSQL not initialised (simcov db start, or "
        "any command that needs the database, creates it)\n");
  } else if (state->running) {
    std::printf("embedded PostgreSQL running (pid %d)\n",
                state->pid.value_or(0));
  } else {
    std::printf("embedded PostgreSQL stopped\n");
  }
  PrintState(*state, *url);
  const size_t spooled = storage::SpooledFiles(storage::SpoolDir()).size();
  std::printf("  spool    %s (%zu mission%s waiting)\n",
              storage::SpoolDir().c_str(), spooled, spooled == 1 ? "" : "s");
  if (std::optional<std::string> external = storage::ExternalConninfo("")) {
    std::printf("note: %s is set, so commands use that database instead\n",
                storage::kDbEnvVar);
  }
  return state->running ? 0 : kNotRunning;
}

int Url() {
  EmbeddedCluster cluster(storage::EmbeddedClusterOptions());
  absl::StatusOr<std::string> url = cluster.Url();
  if (!url.ok()) return Fail("url", url.status());
  std::printf("%s\n", url->c_str());
  return 0;
}

int Flush(const std::string& db) {
  absl::StatusOr<std::unique_ptr<storage::Store>> store =
      storage::OpenStore(db, storage::OpenOptions{.flush_spool = false});
  if (!store.ok()) return Fail("flush", store.status());
  absl::StatusOr<storage::FlushReport> report =
      storage::FlushSpool(**store, storage::SpoolDir());
  if (!report.ok()) return Fail("flush", report.status());
  std::printf("stored %d spooled mission%s", report->stored,
              report->stored == 1 ? "" : "s");
  if (report->already_stored > 0) {
    std::printf(", %d already stored", report->already_stored);
  }
  std::printf(" (%s)\n", storage::SpoolDir().c_str());
  for (const std::string& r : report->rejected) {
    std::fprintf(stderr, "rejected, moved to %s/rejected: %s\n",
                 storage::SpoolDir().c_str(), r.c_str());
  }
  return report->rejected.empty() ? 0 : 1;
}

}  // namespace

void AddDbCommands(CLI::App& app) {
  CLI::App* db = app.add_subcommand(
      "db", "the embedded PostgreSQL under var/ and the mission spool");
  db->require_subcommand(1);
  db->add_subcommand("start",
                     "initialise (once) and start the embedded "
                     "cluster, create the database")
      ->callback([] { throw CLI::RuntimeError(Start()); });
  db->add_subcommand("stop", "stop the embedded cluster")->callback([] {
    throw CLI::RuntimeError(Stop());
  });
  db->add_subcommand("status",
                     "say whether the embedded cluster runs (exit 3 if not)")
      ->callback([] { throw CLI::RuntimeError(Status()); });
  db->add_subcommand("url", "print the embedded database's postgresql:// URL")
      ->callback([] { throw CLI::RuntimeError(Url()); });
  auto flush_db = std::make_shared<std::string>();
  CLI::App* flush = db->add_subcommand(
      "flush", "store the missions waiting in var/spool, each once");
  flush->add_option("--db", *flush_db,
                    "libpq conninfo or URL; default $SIMCOV_DB, else the "
                    "embedded cluster");
  flush->callback([flush_db] { throw CLI::RuntimeError(Flush(*flush_db)); });
}

}  // namespace simcov::cli
