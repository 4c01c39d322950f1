// `simcov report`: the paper's figures (Fig. 6a-c, 7a-e) as CSV tables and
// SVG, and report.md with one verdict per claim of Sec. 5.2, computed from
// the missions of one study.
#ifndef SIMCOV_CLI_STUDY_REPORT_H_
#define SIMCOV_CLI_STUDY_REPORT_H_

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "storage/mission.h"
#include "storage/store.h"

namespace simcov::study {

struct ReportOptions {
  std::string study;                      // study name
  std::string out_dir;                    // created if missing
  std::string scenario_a = "scenario-a";  // the paper's scenario A (name:)
  std::string scenario_b = "scenario-b";  // the paper's scenario B
  int fig7_k = 2;                         // Fig. 7: scenario A, k = 2, AD
  std::vector<int> fig7_drones = {2, 4, 6, 8};  // Fig. 7a-d: m values

  absl::Status Validate() const;
};

// Everything a report is computed from.
struct StudyData {
  storage::StudySummary summary;                  // Fig. 6 cells
  std::vector<storage::MissionSummary> missions;  // every mission, by id
  // Full records of scenario A, k = fig7_k, AD, by m (Fig. 7, claims 5-6).
  std::map<int, std::vector<storage::MissionRecord>> fig7;
};

// Reads the study: SummariseStudy, every mission listed, and the records of
// the Fig. 7 cells. NOT_FOUND for an unknown study.
absl::StatusOr<StudyData> LoadStudyData(storage::Store& store,
                                        const ReportOptions& options);

// A pause longer than this between two consecutive valid captures of one
// object counts as an interruption of its coverage (simulated seconds):
// longer than a role request, an auction and an acknowledgment timeout
// together (T_r + T_a + T_c = 18 s) could explain without a wait for drones.
inline constexpr double kInterruptionGapS = 20;

// How the coverage of one mission's objects unfolded, from its valid
// captures: an object is "being covered" from its first to its last capture.
struct CoverageShape {
  int objects_captured = 0;    // objects with at least one valid capture
  int max_parallel = 0;        // most objects being covered at one instant
  int interrupted = 0;         // objects with a pause > kInterruptionGapS
  double longest_pause_s = 0;  // longest such pause of any object
};
CoverageShape AnalyseCoverage(const storage::MissionRecord& record);

// Simulated seconds per tick: the config's tick_s, else 0.05.
double TickSeconds(const storage::MissionRecord& record);

// Mean exploration seconds per drone of one mission (Fig. 7e).
double MeanExploreSPerDrone(const storage::MissionRecord& record);

// The Fig. 7a-d mission shown for one m: the completed run with the median
// mission time (lower run index on ties); null when none completed.
const storage::MissionRecord* RepresentativeMission(
    const std::vector<storage::MissionRecord>& records);

enum class Verdict { kMatched, kPartly, kNotMatched, kNotEnoughData };
// "matched", "partly matched", "not matched", "not enough data".
std::string VerdictName(Verdict verdict);

struct ClaimResult {
  std::string id;       // "1", "2a", ...
  std::string claim;    // the claim as PAPER-NOTES states it
  std::string test;     // how we test it
  std::string numbers;  // our numbers
  Verdict verdict = Verdict::kNotEnoughData;
};

// One result per claim of PAPER-NOTES.md, "What the figures claimed".
std::vector<ClaimResult> EvaluateClaims(const StudyData& data,
                                        const ReportOptions& options);

// Writes the CSV tables, SVG figures and report.md into options.out_dir;
// returns the paths written.
absl::StatusOr<std::vector<std::string>> WriteReport(
    const StudyData& data, const ReportOptions& options);

}  // namespace simcov::study

#endif  // SIMCOV_CLI_STUDY_REPORT_H_
