// The mission store: where every mission, its timelines and its study are
// kept. PgStore (pg_store.h) is the PostgreSQL implementation; OpenStore()
// (open_store.h) picks the database the CLI uses.
#ifndef SIMCOV_STORAGE_STORE_H_
#define SIMCOV_STORAGE_STORE_H_

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "storage/mission.h"

namespace simcov::storage {

// Filters of ListMissions; every unset field matches everything. Filter
// values and cursors are bound as statement parameters, never pasted into
// SQL (limit and offset, validated integers, are part of the statement).
struct MissionFilter {
  std::optional<std::string> scenario;  // scenario name, exact
  std::optional<Variant> variant;
  std::optional<int> k;
  std::optional<int> drones;         // m
  std::optional<std::string> study;  // study name, exact
  std::optional<Timestamp> since;    // started_at >= since
  int limit = 50;                    // rows per page, 1..10000
  int offset = 0;                    // rows skipped, >= 0
  // Keyset paging (at most one of the two, and only with offset 0): the
  // page of the `limit` missions just older than mission `before_id`
  // (id < before_id), or just newer than mission `after_id` (id > after_id);
  // either way listed newest first. Unlike a large offset, costs the same on
  // every page.
  std::optional<int64_t> before_id;  // >= 1
  std::optional<int64_t> after_id;   // >= 0

  absl::Status Validate() const;
};

// One row of a mission listing.
struct MissionSummary {
  int64_t id = 0;
  std::string uid;
  std::string scenario;
  Variant variant = Variant::kAD;
  int k = 1;
  int drones = 1;
  uint64_t seed = 0;
  MissionStatus status = MissionStatus::kCompleted;
  bool completed = false;
  double mission_time_s = 0;     // simulated seconds
  double coverage_fraction = 0;  // 0..1
  // The fields of the same names of MissionRecord (units there).
  std::optional<double> mean_delta_px_per_m;     // achieved (truth), px/m
  std::optional<double> planned_delta_px_per_m;  // the plan's, px/m
  std::optional<double> agents_done_at_s;        // simulated seconds
  std::optional<std::string> study;
  std::optional<int> run_index;
  Timestamp started_at{};
  double wall_time_s = 0;
  int64_t collisions = 0;                  // contact episodes
  double collision_s = 0;                  // time in contact, seconds
  int64_t separation_violations = 0;       // drone pairs closer than 3 m
  int64_t object_distance_violations = 0;  // drone < 3 m of geometry
};

struct MissionPage {
  int64_t total = 0;  // rows matching the filter, ignoring limit/offset
  // The page's offset: rows matching the filter that are newer than its
  // first row (with before_id/after_id counted; otherwise the offset asked
  // for).
  int64_t newer = 0;
  std::vector<MissionSummary> missions;  // newest (highest id) first
};

struct StudyInfo {
  std::string name;
  Timestamp created_at{};
  int64_t missions = 0;   // stored missions of the study
  int64_t completed = 0;  // of which completed
};

// Mean ± sample standard deviation over the completed missions of one cell.
struct Stat {
  int64_t n = 0;
  double mean = 0;
  double stddev = 0;  // 0 when n < 2
};

// One cell of the study grid (the paper's Fig. 6a/6b bars).
struct StudyCell {
  std::string scenario;
  Variant variant = Variant::kAD;
  int k = 1;
  int drones = 1;
  int64_t runs = 0;       // stored missions, completed or not
  int64_t completed = 0;  // completed missions
  // The other ends (runs is the sum of the five counts).
  int64_t time_limit = 0;
  int64_t incomplete_coverage = 0;
  int64_t failed = 0;
  int64_t interrupted = 0;
  Stat mission_time_s;       // over completed missions
  Stat mean_delta_px_per_m;  // over completed missions, achieved (truth)
  // Safety, over every mission of the cell whatever its end.
  int64_t with_collision = 0;         // missions with at least one collision
  int64_t collisions = 0;             // contact episodes, summed
  double collision_s = 0;             // time in contact, summed, seconds
  int64_t separation_violations = 0;  // summed
  int64_t object_distance_violations = 0;  // summed
};

// δ by variant over all scenarios, k and m (the paper's Fig. 6c).
struct VariantDelta {
  Variant variant = Variant::kAD;
  Stat mean_delta_px_per_m;
};

struct StudySummary {
  std::string name;
  std::vector<StudyCell> cells;  // ordered by scenario, variant, k, m
  std::vector<VariantDelta> delta_by_variant;  // ordered by variant
};

// Identifies one run of a sweep grid within a study (for resuming).
struct RunKey {
  std::string scenario;
  Variant variant = Variant::kAD;
  int k = 1;
  int drones = 1;
  int run_index = 0;
};

// Result of SaveMission.
struct SaveResult {
  int64_t id = 0;        // the stored mission's id
  bool inserted = true;  // false when a mission with this uid already existed
};

// Thread-safe: every call may come from any thread (calls are serialised
// on one connection). Errors: UNAVAILABLE when the database cannot be
// reached; INVALID_ARGUMENT for a bad record or filter; NOT_FOUND for an
// unknown id or study; DATA_LOSS for a stored row simcov cannot read (the
// message names the column and the value); INTERNAL for anything else.
class Store {
 public:
  virtual ~Store() = default;

  // Brings the schema to the newest version this build knows. Idempotent and
  // safe when several processes migrate at once.
  virtual absl::Status Migrate() = 0;

  // Stores the whole record in one transaction: all of it or nothing.
  // Idempotent by record.uid: saving the same uid again stores nothing and
  // returns the existing id with inserted = false. REQUIRES Validate(record).
  virtual absl::StatusOr<SaveResult> SaveMission(
      const MissionRecord& record) = 0;

  // The record exactly as it was saved, with `id` set.
  virtual absl::StatusOr<MissionRecord> GetMission(int64_t id) = 0;

  virtual absl::StatusOr<MissionPage> ListMissions(
      const MissionFilter& filter) = 0;

  // Every study, newest first.
  virtual absl::StatusOr<std::vector<StudyInfo>> ListStudies() = 0;

  virtual absl::StatusOr<StudySummary> SummariseStudy(
      const std::string& name) = 0;

  // Whether the study already holds a mission for this grid cell and run.
  virtual absl::StatusOr<bool> HasRun(const std::string& study,
                                      const RunKey& key) = 0;
};

}  // namespace simcov::storage

#endif  // SIMCOV_STORAGE_STORE_H_
