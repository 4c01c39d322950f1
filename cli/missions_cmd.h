// `simcov missions list [--scenario --variant --k --drones --study --since
// --limit --offset] [--json]` and `simcov missions show ID [--json]`: past
// missions from the store. Filters travel as values, never as SQL text.
#ifndef SIMCOV_CLI_MISSIONS_CMD_H_
#define SIMCOV_CLI_MISSIONS_CMD_H_

#include <string>

#include "absl/status/statusor.h"
#include "nlohmann/json.hpp"
#include "storage/mission.h"
#include "storage/store.h"

namespace CLI {
class App;
}

namespace simcov::cli {

void AddMissionsCommands(CLI::App& app);

// What `missions list` prints for one page (rows from #offset + 1): the
// table (with status, δ and the safety columns: collisions, time in
// contact, separation and object-distance violations), the count line and
// the key to the columns; "no missions match" when there are none.
std::string FormatMissionList(const storage::MissionPage& page, int offset);

// What `missions list --json` prints: {total, offset, missions: [row, ...]},
// each row storage::ToJson(MissionSummary).
nlohmann::json MissionListJson(const storage::MissionPage& page, int offset);

// What `missions show ID` prints: the mission's fields (status, times, both
// resolutions, safety, ...), then its objects, drones, messages, role
// timeline, captures and trajectories in brief.
std::string FormatMission(const storage::MissionRecord& record);

// Parses --since: an RFC 3339 time ("2026-12-01T08:00:00Z"), a UTC date
// ("2026-12-01"), or an age before `now` ("90m", "12h", "7d", "2w").
absl::StatusOr<storage::Timestamp> ParseSince(const std::string& text,
                                              storage::Timestamp now);

}  // namespace simcov::cli

#endif  // SIMCOV_CLI_MISSIONS_CMD_H_
