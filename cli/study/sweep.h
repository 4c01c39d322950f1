// The study grid of Sec. 5 as a sweep: which missions to run (scenarios x
// variants x k x m x runs), their seeds, which cells cannot be run, and the
// parallel execution with resume. Running a mission and storing it are
// passed in (SweepHooks), so the engine is independent of processes and of
// the database.
#ifndef SIMCOV_CLI_STUDY_SWEEP_H_
#define SIMCOV_CLI_STUDY_SWEEP_H_

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "storage/mission.h"
#include "storage/open_store.h"
#include "storage/store.h"

namespace simcov::study {

// A scenario of the grid: the file missions load and the name the world
// reports for it (the `scenario` the store keys runs by).
struct ScenarioRef {
  std::string path;  // scenario YAML file
  std::string name;  // its `name:` field, e.g. "scenario-a"
};

struct SweepGrid {
  std::vector<ScenarioRef> scenarios;      // at least one
  std::vector<storage::Variant> variants;  // at least one, no repeats
  std::vector<int> ks;                     // views per constellation, 1..8
  std::vector<int> drones;                 // m values, 1..256
  int runs = 10;                           // runs per cell, 1..10000

  absl::Status Validate() const;
};

// One mission of the sweep.
struct SweepRun {
  ScenarioRef scenario;
  storage::Variant variant = storage::Variant::kAD;
  int k = 1;
  int drones = 1;     // m
  int run_index = 0;  // 0..runs-1
  uint64_t seed = 0;  // DeriveSeed(study, run_index)

  storage::RunKey Key() const;
  // "scenario-a AD k=2 m=4 run 3".
  std::string Label() const;
};

// A cell of the grid that cannot be run, and why.
struct SkippedCell {
  std::string scenario;
  storage::Variant variant = storage::Variant::kAD;
  int k = 1;
  int drones = 1;
  std::string reason;  // e.g. "k = 3 > m = 2"
};

struct SweepPlan {
  std::vector<SweepRun> runs;  // grid order: scenario, variant, k, m, run
  std::vector<SkippedCell> skipped;
  int cells = 0;  // runnable cells
};

// The seed of run `run_index` of a study: a stable 64-bit hash of the study
// name and the run index (FNV-1a, then the SplitMix64 finaliser), the same on
// every machine and build. Every cell's run i shares it, so variants, k and m
// are compared on the same random exploration choices.
uint64_t DeriveSeed(const std::string& study, int run_index);

// The study name used when none is given: "sweep-" and 8 hex digits of a
// hash of the grid, so repeating the same command resumes the same study.
std::string DefaultStudyName(const SweepGrid& grid);

// Expands the grid. Cells with k > m, and FP cells with m not a multiple of
// k (FP forms fixed teams of k), are skipped and listed. Seeds are
// DeriveSeed(seeds_of, run) — `seeds_of` empty means the study itself; the
// name of another study pairs this one with it run by run (the same
// exploration choices under, e.g., another agent option). REQUIRES nothing;
// returns INVALID_ARGUMENT for a grid Validate() rejects or an empty study.
absl::StatusOr<SweepPlan> PlanSweep(const SweepGrid& grid,
                                    const std::string& study,
                                    const std::string& seeds_of = "");

// Resolves a --scenarios entry: an existing file is used as given; a bare
// name ("a", "B") means <scenario_dir>/<lowercase name>.yaml.
absl::StatusOr<std::string> ResolveScenarioPath(
    const std::string& entry, const std::string& scenario_dir);

// The scenarios/ folder of the source tree simcov was built from.
std::string DefaultScenarioDir();

// Where the sweep stands; passed to SweepHooks::on_progress.
struct SweepProgress {
  int total = 0;           // runs of the plan
  int already_stored = 0;  // skipped because the study holds them
  int to_run = 0;          // total - already_stored
  int running = 0;         // missions in flight
  int done = 0;            // finished and stored (or spooled)
  int not_completed = 0;   // of done: stopped by the time limit
  int spooled = 0;         // of done: waiting in the spool
  int failed = 0;          // could not run, ended failed, or not stored
  double elapsed_s = 0;    // wall seconds since the first mission started
  // Wall seconds left at the rate so far; unset before the first finish.
  std::optional<double> eta_s;
};

// What happened to one run (for on_progress).
struct RunEvent {
  const SweepRun* run = nullptr;
  bool ok = false;            // stored or spooled
  std::string status;         // mission status name, or "error"
  double mission_time_s = 0;  // simulated seconds (when ok)
  double wall_time_s = 0;     // wall seconds of the mission
  std::string message;        // error text, or where it was spooled
};

struct SweepHooks {
  // Whether the study already holds this run (Store::HasRun).
  std::function<absl::StatusOr<bool>(const storage::RunKey&)> has_run;
  // Runs one mission (RunMission with study, run_index and seed set).
  std::function<absl::StatusOr<storage::MissionRecord>(const SweepRun&)> run;
  // Stores one record (storage::SaveOrSpool).
  std::function<absl::StatusOr<storage::SaveOutcome>(
      const storage::MissionRecord&)>
      save;
  // Called after every state change, serialised (never concurrently);
  // `event` is null for periodic and start/end updates.
  std::function<void(const SweepProgress&, const RunEvent* event)> on_progress;
  // Wall clock for elapsed and ETA; steady_clock seconds when unset.
  std::function<double()> now_s;
};

struct SweepOutcome {
  SweepProgress progress;             // final counts
  bool interrupted = false;           // stopped before the plan was done
  std::vector<std::string> failures;  // "label: reason", in finishing order
};

// Runs every run of the plan the study does not hold yet, `jobs` at a time
// (1..64), each in its own thread. Checks each record against its run
// (scenario name, variant, k, m, study, run index, seed) before storing it.
// A record whose status is `failed` (a service or agent failed: no result)
// is a failure and is not stored, so a resume runs it again; `completed` and
// `time_limit` records are results and are stored. When `*stop` becomes
// true no new run starts and runs in flight finish; a `failed` record then
// counts as interrupted, not as a failure. Errors: has_run failing (the
// study cannot be read), INVALID_ARGUMENT for bad jobs.
absl::StatusOr<SweepOutcome> RunSweep(const SweepPlan& plan,
                                      const std::string& study, int jobs,
                                      const SweepHooks& hooks,
                                      const std::atomic<bool>* stop = nullptr);

// "[#######.......]  37/320  2 failed  ETA 1h 23m" for a terminal line.
std::string FormatProgressBar(const SweepProgress& progress, int width = 30);

// "1h 23m", "4m 05s", "12s".
std::string FormatDuration(double seconds);

}  // namespace simcov::study

#endif  // SIMCOV_CLI_STUDY_SWEEP_H_
