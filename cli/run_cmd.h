// `simcov run`: one mission, end to end.
#ifndef SIMCOV_CLI_RUN_CMD_H_
#define SIMCOV_CLI_RUN_CMD_H_

namespace CLI {
class App;
}

namespace simcov::cli {

void AddRunCommand(CLI::App& app);

}  // namespace simcov::cli

#endif  // SIMCOV_CLI_RUN_CMD_H_
