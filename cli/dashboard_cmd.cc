#include "cli/dashboard_cmd.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "services/dashboard/core/options.h"
#include "services/dashboard/server.h"
#include "storage/embedded_cluster.h"
#include "storage/open_store.h"

namespace simcov::cli {
namespace {

int RunDashboardCommand(const std::string& db_flag,
                        dashboard::DashboardOptions options) {
  // The same database as every other command: --db, $SIMCOV_DB, or the
  // embedded cluster (started when it is not running).
  if (std::optional<std::string> external =
          storage::ExternalConninfo(db_flag)) {
    options.db = *external;
  } else {
    storage::EmbeddedCluster cluster(storage::EmbeddedClusterOptions());
    if (absl::Status s = cluster.Start(); !s.ok()) {
      std::fprintf(stderr, "dashboard: %s\n", std::string(s.message()).c_str());
      return 1;
    }
    absl::StatusOr<std::string> conninfo = cluster.ConnInfo();
    if (!conninfo.ok()) {
      std::fprintf(stderr, "dashboard: %s\n",
                   std::string(conninfo.status().message()).c_str());
      return 1;
    }
    options.db = *conninfo;
  }
  if (absl::Status s = options.Validate(); !s.ok()) {
    std::fprintf(stderr, "dashboard: %s\n", std::string(s.message()).c_str());
    return 2;
  }
  return dashboard::RunDashboard(options, dashboard::PgStoreOpener(options.db));
}

}  // namespace

void AddDashboardCommand(CLI::App& app) {
  struct Flags {
    std::string db;
    dashboard::DashboardOptions options;
  };
  auto flags = std::make_shared<Flags>();
  CLI::App* cmd = app.add_subcommand(
      "dashboard",
      "serve the web page and JSON API of past missions (read-only)");
  cmd->add_option("--listen", flags->options.listen,
                  "HOST:PORT to serve on (port 0: any free port)")
      ->capture_default_str();
  cmd->add_option("--db", flags->db,
                  "mission database (default: $SIMCOV_DB, else the embedded "
                  "cluster under var/)");
  cmd->add_option("--db-connections", flags->options.db_connections,
                  "database connections shared by the request threads")
      ->capture_default_str();
  cmd->add_option("--log-level", flags->options.log_level,
                  "trace|debug|info|warn|error|off")
      ->capture_default_str();
  cmd->callback([flags] {
    throw CLI::RuntimeError(RunDashboardCommand(flags->db, flags->options));
  });
}

}  // namespace simcov::cli
