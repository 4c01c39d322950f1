// `simcov constellation`: ask a constellation service (remote, or a local one
// started for the call) for delta, partitions and viewpoints of one object.
#ifndef SIMCOV_CLI_CONSTELLATION_CMD_H_
#define SIMCOV_CLI_CONSTELLATION_CMD_H_

namespace CLI {
class App;
}

namespace simcov::cli {

// simcov constellation [--server HOST:PORT] --object FILE --k K [--seed S]
//                      [--json]
// Exit 0 on success, 2 with the server's message on INVALID_ARGUMENT (or a
// bad object file), 1 on any other failure.
void AddConstellationCommand(CLI::App& app);

}  // namespace simcov::cli

#endif  // SIMCOV_CLI_CONSTELLATION_CMD_H_
