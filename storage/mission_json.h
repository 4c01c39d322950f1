// MissionRecord <-> JSON. The `simcov run --json` object is exactly
// ToJson(record, JsonDetail::kSummary); `simcov missions show --json` prints
// ToJson(record, JsonDetail::kFull). Doubles are written in their shortest
// round-trip form and timestamps with microseconds, so
// FromJson(ToJson(r, kFull)) == r exactly.
//
// Keys: the scalars of issue 6 (scenario, variant, k, drones = m, seed,
// completed, mission_time_s, coverage_fraction, mean_delta_px_per_m,
// collisions, separation_violations, wall_time_s, sim_speed_factor), the
// later planned_delta_px_per_m, agents_done_at_s, collision_s and
// object_distance_violations, objects, drone_stats (per-drone times;
// "drones" is the count m), messages {sent, delivered, dropped, by_type},
// and the provenance (id, uid, scenario_hash, software_version, study,
// run_index, started_at, ended_at, status, config). kFull adds
// role_intervals, captures and trajectories.
#ifndef SIMCOV_STORAGE_MISSION_JSON_H_
#define SIMCOV_STORAGE_MISSION_JSON_H_

#include <string>

#include "absl/status/statusor.h"
#include "nlohmann/json.hpp"
#include "storage/mission.h"
#include "storage/store.h"

namespace simcov::storage {

enum class JsonDetail {
  kSummary,  // what `simcov run --json` prints: everything but the timelines
  kFull,     // plus role_intervals, captures, trajectories
};

nlohmann::json ToJson(const MissionRecord& record,
                      JsonDetail detail = JsonDetail::kFull);

// One row of a mission list (`simcov missions list --json`, the dashboard's
// /api/missions): id, uid, scenario, variant, k, drones, seed, status,
// completed, mission_time_s, coverage_fraction, mean_delta_px_per_m,
// planned_delta_px_per_m, agents_done_at_s, study, run_index, started_at,
// wall_time_s, collisions, collision_s, separation_violations,
// object_distance_violations.
nlohmann::json ToJson(const MissionSummary& summary);

// Parses either form (timelines absent = empty). The four later keys may be
// absent (records written before them): planned_delta_px_per_m and
// agents_done_at_s are then unset, collision_s and
// object_distance_violations 0. Errors name the key path and the offending
// value, e.g. "objects[1].covered_at_s must be a number or null, got
// \"soon\"". Does not call Validate().
absl::StatusOr<MissionRecord> FromJson(const nlohmann::json& json);

// "2026-12-13T22:59:34.123456Z" (UTC, microseconds) and back; the parser
// accepts any RFC 3339 offset.
std::string FormatTimestamp(Timestamp t);
absl::StatusOr<Timestamp> ParseTimestamp(const std::string& text);

}  // namespace simcov::storage

#endif  // SIMCOV_STORAGE_MISSION_JSON_H_
