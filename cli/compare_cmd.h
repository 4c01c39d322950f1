// `simcov compare`: two studies run on the same seeds, mission by mission.
#ifndef SIMCOV_CLI_COMPARE_CMD_H_
#define SIMCOV_CLI_COMPARE_CMD_H_

namespace CLI {
class App;
}

namespace simcov::cli {

void AddCompareCommand(CLI::App& app);

}  // namespace simcov::cli

#endif  // SIMCOV_CLI_COMPARE_CMD_H_
