// `simcov scenario`: check and generate scenario files.
#ifndef SIMCOV_CLI_SCENARIO_CMD_H_
#define SIMCOV_CLI_SCENARIO_CMD_H_

namespace CLI {
class App;
}

namespace simcov::cli {

// simcov scenario check FILE
//   Prints a one-screen summary (objects, wall and roof areas) or the error
//   "FILE:LINE: key message, got value"; exit 0, or 2 on an invalid file.
// simcov scenario generate --objects N --seed S [--obstacles N] [--out FILE]
//   Writes a random valid scenario (stdout without --out); exit 0, or 2
//   when the shapes do not fit.
void AddScenarioCommands(CLI::App& app);

}  // namespace simcov::cli

#endif  // SIMCOV_CLI_SCENARIO_CMD_H_
