// `simcov missions list [--scenario --variant --k --drones --study --since
// --limit --offset] [--json]` and `simcov missions show ID [--json]`: past
// missions from the store. Filters travel as values, never as SQL text.
#ifndef SIMCOV_CLI_MISSIONS_CMD_H_
#define SIMCOV_CLI_MISSIONS_CMD_H_

#include <string>

#include "absl/status/statusor.h"
#include "storage/mission.h"

namespace CLI {
class App;
}

namespace simcov::cli {

void AddMissionsCommands(CLI::App& app);

// Parses --since: an RFC 3339 time ("2026-12-01T08:00:00Z"), a UTC date
// ("2026-12-01"), or an age before `now` ("90m", "12h", "7d", "2w").
absl::StatusOr<storage::Timestamp> ParseSince(const std::string& text,
                                              storage::Timestamp now);

}  // namespace simcov::cli

#endif  // SIMCOV_CLI_MISSIONS_CMD_H_
