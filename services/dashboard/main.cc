// simcov-dashboard: the web page and JSON API over the mission database.
//   simcov-dashboard --db CONNINFO [--listen 127.0.0.1:8080]
//   simcov-dashboard --probe HOST:PORT      (container health check)
// --db falls back to $SIMCOV_DB (how containers configure it).
#include <CLI/CLI.hpp>
#include <cstdlib>

#include "services/dashboard/core/options.h"
#include "services/dashboard/server.h"

int main(int argc, char** argv) {
  simcov::dashboard::DashboardOptions options;
  CLI::App app{"simcov-dashboard: past missions and studies, in a browser"};
  app.add_option("--listen", options.listen,
                 "HOST:PORT to serve on (port 0: any free port)")
      ->capture_default_str();
  app.add_option("--db", options.db,
                 "mission database: libpq conninfo or postgresql:// URL "
                 "(default: $SIMCOV_DB)");
  app.add_option("--db-connections", options.db_connections,
                 "database connections shared by the request threads")
      ->capture_default_str();
  app.add_option("--threads", options.threads, "request threads")
      ->capture_default_str();
  app.add_option("--log-level", options.log_level,
                 "trace|debug|info|warn|error|off")
      ->capture_default_str();
  std::string probe;
  app.add_option("--probe", probe,
                 "only check the dashboard at HOST:PORT (GET /healthz) and "
                 "exit 0 when it answers 200");
  CLI11_PARSE(app, argc, argv);
  if (!probe.empty()) return simcov::dashboard::ProbeDashboard(probe, 3000);
  if (options.db.empty()) {
    if (const char* env = std::getenv("SIMCOV_DB"); env != nullptr) {
      options.db = env;
    }
  }
  return simcov::dashboard::RunDashboard(
      options, simcov::dashboard::PgStoreOpener(options.db));
}
