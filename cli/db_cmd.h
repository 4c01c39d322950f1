// `simcov db start|stop|status|url|flush`: the embedded PostgreSQL cluster
// under var/ and the spool of missions that wait for a database.
#ifndef SIMCOV_CLI_DB_CMD_H_
#define SIMCOV_CLI_DB_CMD_H_

namespace CLI {
class App;
}

namespace simcov::cli {

void AddDbCommands(CLI::App& app);

}  // namespace simcov::cli

#endif  // SIMCOV_CLI_DB_CMD_H_
