// `simcov dashboard`: the web page and JSON API over the mission database,
// the embedded one unless --db / $SIMCOV_DB name another.
#ifndef SIMCOV_CLI_DASHBOARD_CMD_H_
#define SIMCOV_CLI_DASHBOARD_CMD_H_

namespace CLI {
class App;
}

namespace simcov::cli {

void AddDashboardCommand(CLI::App& app);

}  // namespace simcov::cli

#endif  // SIMCOV_CLI_DASHBOARD_CMD_H_
