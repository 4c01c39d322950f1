// `simcov compare`: two studies run on the same seeds (`simcov sweep
// --seeds-of`) compared mission by mission. Missions pair up when scenario,
// variant, k, m and seed agree; each pair differs only by what the second
// study changed (an agent option, a build).
#ifndef SIMCOV_CLI_STUDY_COMPARE_H_
#define SIMCOV_CLI_STUDY_COMPARE_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "storage/store.h"

namespace simcov::study {

// Paired figures of one group of pairs: baseline -> study.
struct PairedFigures {
  std::string label;  // "all", or "scenario-b k=2 AD"
  int pairs = 0;
  int completed_baseline = 0, completed_study = 0;
  // Missions with at least one collision, and collisions in all.
  int with_collision_baseline = 0, with_collision_study = 0;
  int64_t collisions_baseline = 0, collisions_study = 0;
  double collision_s_baseline = 0, collision_s_study = 0;  // in contact, s
  int64_t separation_violations_baseline = 0, separation_violations_study = 0;
  int64_t object_distance_violations_baseline = 0,
          object_distance_violations_study = 0;
  // Mission time of the study over the baseline's, pairs both completed.
  int both_completed = 0;
  double time_ratio_mean = 0, time_ratio_median = 0;
  double time_ratio_min = 0, time_ratio_max = 0;
};

struct Comparison {
  std::string baseline, study;
  int unpaired_baseline = 0;  // missions with no twin in the other study
  int unpaired_study = 0;
  PairedFigures all;
  std::vector<PairedFigures> groups;  // by scenario, k, variant
};

// INVALID_ARGUMENT when a study holds two missions of one key (the pairing
// would be ambiguous), naming it; FAILED_PRECONDITION when no mission
// pairs up.
absl::StatusOr<Comparison> Compare(
    const std::string& baseline_name,
    const std::vector<storage::MissionSummary>& baseline,
    const std::string& study_name,
    const std::vector<storage::MissionSummary>& study);

// Every mission of study `name`, oldest first; NOT_FOUND for an unknown
// study.
absl::StatusOr<std::vector<storage::MissionSummary>> LoadStudyMissions(
    storage::Store& store, const std::string& name);

// The comparison as a table (one row per group, then "all").
std::string FormatComparison(const Comparison& comparison);
// As one JSON object: {baseline, study, unpaired_baseline, unpaired_study,
// all, groups}, each group with the fields of PairedFigures.
std::string ComparisonJson(const Comparison& comparison);

}  // namespace simcov::study

#endif  // SIMCOV_CLI_STUDY_COMPARE_H_
