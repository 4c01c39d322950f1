// `simcov sweep`: the study grid of Sec. 5 (scenarios x variants x k x m x
// runs), run in parallel, stored under one study, resumable.
#ifndef SIMCOV_CLI_SWEEP_CMD_H_
#define SIMCOV_CLI_SWEEP_CMD_H_

namespace CLI {
class App;
}

namespace simcov::cli {

void AddSweepCommand(CLI::App& app);

}  // namespace simcov::cli

#endif  // SIMCOV_CLI_SWEEP_CMD_H_
