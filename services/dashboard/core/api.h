// The dashboard's JSON API over the mission store, independent of HTTP: a
// path and its decoded query parameters in, an HTTP status and a JSON body
// out. server.cc only moves bytes between cpp-httplib and this.
//
//   GET /api/missions?scenario=&variant=&k=&drones=&study=&since=&limit=
//                     &offset=&before=&after=
//       {total, offset, limit, next_before, prev_after,
//        missions: [summary, ...]}, newest first; each summary as
//        `simcov missions list --json` prints it (status, both δ, the done
//        time and the safety figures among its keys). Pages by keyset cursor:
//       before=ID is the page just older than mission ID, after=ID the one
//       just newer; next_before / prev_after are the neighbours' cursors
//       (null at either end) and offset the page's position. offset=N
//       pages still work; cursors and a non-zero offset do not combine.
//   GET /api/missions/{id}
//       ToJson(record, kFull) (what `simcov missions show --json` prints),
//       plus "scene" (the area and the footprints the map draws, from the
//       mission's config; null when the config has none) and, in every
//       capture, "positions_at_capture": the team's positions at the
//       capture time, interpolated from the trajectory samples
//   GET /api/studies                  {studies: [{name, created_at,
//                                       missions, completed}, ...]}
//   GET /api/studies/{name}/summary   {name, cells: [...],
//                                      delta_by_variant: [...]} (Fig. 6);
//       each cell with how its missions ended and its safety totals
//   GET /healthz                      {status: "ok", database: "up"|"down"}
//
// Errors are {"error": MESSAGE, "code": CODE[, "parameter": NAME]}: 400 for a
// bad or unknown parameter (named), 404 for an unknown path, mission or
// study, 503 when the database cannot be reached, 500 otherwise.
#ifndef SIMCOV_SERVICES_DASHBOARD_CORE_API_H_
#define SIMCOV_SERVICES_DASHBOARD_CORE_API_H_

#include <map>
#include <optional>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "nlohmann/json.hpp"
#include "services/dashboard/core/store_pool.h"
#include "storage/mission.h"
#include "storage/store.h"

namespace simcov::dashboard {

// Query parameters as decoded from the URL; a name may repeat.
using QueryParams = std::multimap<std::string, std::string>;

struct ApiResponse {
  int status = 200;     // HTTP status
  nlohmann::json body;  // sent as application/json
};

// A rejected request parameter.
struct ParamError {
  std::string parameter;  // e.g. "k"
  std::string message;  // e.g. "parameter 'k' must be an integer >= 1, got 'x'"
};

// Largest `limit` the API accepts (one page of the table).
inline constexpr int kMaxPageLimit = 1000;

// Parses the /api/missions parameters. Empty values mean "no filter" (what
// an HTML form sends for a blank field). Unknown or repeated parameters are
// errors, so a misspelt filter is never silently ignored.
absl::StatusOr<storage::MissionFilter> ParseMissionFilter(
    const QueryParams& params, ParamError* error);

// JSON forms of the store's results.
nlohmann::json SummaryJson(const storage::MissionSummary& summary);
nlohmann::json StudyInfoJson(const storage::StudyInfo& study);
nlohmann::json StudySummaryJson(const storage::StudySummary& summary);
// The mission view's JSON (see the file comment).
nlohmann::json MissionDetailJson(const storage::MissionRecord& record);

// Position of `drone_id` at `t_s`, linearly interpolated between the two
// trajectory samples around it (clamped to the first/last sample); nullopt
// when the drone has no samples. `samples` in record order (per drone
// ascending in time).
std::optional<storage::TrajectorySample> InterpolatePosition(
    const std::vector<storage::TrajectorySample>& samples, int drone_id,
    double t_s);

// HTTP status for a store error.
int HttpStatusFor(const absl::Status& status);

class Api {
 public:
  explicit Api(StorePool& pool) : pool_(pool) {}

  // Serves GET `path` (already URL-decoded) with `params`.
  ApiResponse Get(const std::string& path, const QueryParams& params);

 private:
  ApiResponse ListMissions(const QueryParams& params);
  ApiResponse GetMission(const std::string& id_text, const QueryParams& params);
  ApiResponse ListStudies(const QueryParams& params);
  ApiResponse StudySummary(const std::string& name, const QueryParams& params);
  ApiResponse Health();

  StorePool& pool_;
};

}  // namespace simcov::dashboard

#endif  // SIMCOV_SERVICES_DASHBOARD_CORE_API_H_
