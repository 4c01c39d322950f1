#include "cli/study/sweep.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>

#include "absl/strings/match.h"

namespace simcov::study {
namespace {

using storage::MissionRecord;
using storage::MissionStatus;
using storage::RunKey;
using storage::Variant;

SweepGrid PaperGrid(int runs) {
  SweepGrid g;
  g.scenarios = {{"scenarios/a.yaml", "scenario-a"},
                 {"scenarios/b.yaml", "scenario-b"}};
  g.variants = {Variant::kAD, Variant::kOB, Variant::kSB, Variant::kFP};
  g.ks = {1, 2, 3};
  g.drones = {2, 4, 6, 8};
  g.runs = runs;
  return g;
}

std::string KeyText(const RunKey& k) {
  return absl::StrCat(k.scenario, "/", storage::VariantName(k.variant), "/",
                      k.k, "/", k.drones, "/", k.run_index);
}

TEST(PlanSweep, ExpandsThePaperGridAndSkipsInvalidCells) {
  absl::StatusOr<SweepPlan> plan = PlanSweep(PaperGrid(3), "paper");
  ASSERT_TRUE(plan.ok()) << plan.status();
  // 2 scenarios x 4 variants x 3 k x 4 m = 96 cells; k = 3 > m = 2 for every
  // variant (8 cells) and FP k = 3 with m = 4, 8 (4 cells) cannot run.
  EXPECT_EQ(plan->cells, 84);
  EXPECT_EQ(plan->runs.size(), 84u * 3);
  ASSERT_EQ(plan->skipped.size(), 12u);
  int k_above_m = 0, fp_multiple = 0;
  for (const SkippedCell& s : plan->skipped) {
    if (s.k > s.drones) {
      ++k_above_m;
      EXPECT_EQ(s.reason, absl::StrCat("k = ", s.k, " > m = ", s.drones));
    } else {
      ++fp_multiple;
      EXPECT_EQ(s.variant, Variant::kFP);
      EXPECT_NE(s.drones % s.k, 0);
      EXPECT_TRUE(absl::StrContains(s.reason, "multiple of k")) << s.reason;
    }
  }
  EXPECT_EQ(k_above_m, 8);
  EXPECT_EQ(fp_multiple, 4);

  std::set<std::string> keys;
  bool fp_k3_m6 = false;
  for (const SweepRun& r : plan->runs) {
    EXPECT_LE(r.k, r.drones);
    if (r.variant == Variant::kFP) {
      EXPECT_EQ(r.drones % r.k, 0);
    }
    fp_k3_m6 |= r.variant == Variant::kFP && r.k == 3 && r.drones == 6;
    EXPECT_TRUE(keys.insert(KeyText(r.Key())).second) << r.Label();
  }
  EXPECT_TRUE(fp_k3_m6);
  // Grid order: scenario, variant, k, m, run.
  EXPECT_EQ(plan->runs[0].Label(), "scenario-a AD k=1 m=2 run 0");
  EXPECT_EQ(plan->runs[1].Label(), "scenario-a AD k=1 m=2 run 1");
  EXPECT_EQ(plan->runs[3].Label(), "scenario-a AD k=1 m=4 run 0");
  EXPECT_EQ(plan->runs.back().Label(), "scenario-b FP k=3 m=6 run 2");
}

TEST(PlanSweep, SeedsDependOnStudyAndRunIndexOnly) {
  absl::StatusOr<SweepPlan> plan = PlanSweep(PaperGrid(4), "paper");
  ASSERT_TRUE(plan.ok());
  for (const SweepRun& r : plan->runs) {
    EXPECT_EQ(r.seed, DeriveSeed("paper", r.run_index)) << r.Label();
  }
  std::set<uint64_t> seeds;
  for (int i = 0; i < 1000; ++i) seeds.insert(DeriveSeed("paper", i));
  EXPECT_EQ(seeds.size(), 1000u);
  EXPECT_NE(DeriveSeed("paper", 0), DeriveSeed("paper2", 0));
  EXPECT_NE(DeriveSeed("paper", 1), DeriveSeed("paper", 10));
  // "ab" + run 1 must not collide with "a" + run "b1"-like concatenations.
  EXPECT_NE(DeriveSeed("a1", 1), DeriveSeed("a", 11));
  // Stable across builds and machines: fixed values (also computed by an
  // independent FNV-1a + SplitMix64 implementation).
  EXPECT_EQ(DeriveSeed("paper", 0), 0x72eece64662cc015ull);
  EXPECT_EQ(DeriveSeed("paper", 9), 0x184a6f5d0f00a717ull);
}

TEST(PlanSweep, SeedsOfAnotherStudyPairTheRuns) {
  absl::StatusOr<SweepPlan> paired =
      PlanSweep(PaperGrid(3), "paper-option", "paper");
  absl::StatusOr<SweepPlan> own = PlanSweep(PaperGrid(3), "paper-option");
  ASSERT_TRUE(paired.ok() && own.ok());
  ASSERT_EQ(paired->runs.size(), own->runs.size());
  for (const SweepRun& r : paired->runs) {
    EXPECT_EQ(r.seed, DeriveSeed("paper", r.run_index)) << r.Label();
    EXPECT_NE(r.seed, DeriveSeed("paper-option", r.run_index)) << r.Label();
  }
}

TEST(PlanSweep, DefaultStudyNameFollowsTheGrid) {
  const std::string name = DefaultStudyName(PaperGrid(10));
  EXPECT_EQ(name, DefaultStudyName(PaperGrid(10)));
  EXPECT_NE(name, DefaultStudyName(PaperGrid(9)));
  EXPECT_EQ(name.size(), std::string("sweep-01234567").size());
  EXPECT_TRUE(absl::StartsWith(name, "sweep-"));
}

TEST(PlanSweep, RejectsBadGrids) {
  struct Case {
    const char* expected;
    void (*breaker)(SweepGrid&);
  };
  const Case cases[] = {
      {"--scenarios must name at least one",
       [](SweepGrid& g) { g.scenarios.clear(); }},
      {"names scenario 'scenario-a' twice",
       [](SweepGrid& g) { g.scenarios[1].name = "scenario-a"; }},
      {"--k values must be in 1..8, got 0", [](SweepGrid& g) { g.ks = {0}; }},
      {"--k must list at least one value, each once",
       [](SweepGrid& g) {
         g.ks = {2, 2};
       }},
      {"--drones values must be in 1..256, got 300",
       [](SweepGrid& g) { g.drones = {300}; }},
      {"--variants must list", [](SweepGrid& g) { g.variants = {}; }},
      {"--runs must be in 1..10000, got 0", [](SweepGrid& g) { g.runs = 0; }},
  };
  for (const Case& c : cases) {
    SweepGrid g = PaperGrid(2);
    c.breaker(g);
    absl::StatusOr<SweepPlan> plan = PlanSweep(g, "s");
    ASSERT_FALSE(plan.ok()) << c.expected;
    EXPECT_TRUE(absl::StrContains(plan.status().message(), c.expected))
        << plan.status();
  }
  EXPECT_FALSE(PlanSweep(PaperGrid(2), "").ok());
}

TEST(ResolveScenarioPath, NamesMapToTheScenarioFolder) {
  const std::string dir =
      ::testing::TempDir() + "/scenarios-" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/a.yaml") << "name: scenario-a\n";
  EXPECT_EQ(*ResolveScenarioPath("a", dir), dir + "/a.yaml");
  EXPECT_EQ(*ResolveScenarioPath("A", dir), dir + "/a.yaml");
  EXPECT_EQ(*ResolveScenarioPath(dir + "/a.yaml", "/nowhere"), dir + "/a.yaml");
  EXPECT_TRUE(absl::IsNotFound(ResolveScenarioPath("b", dir).status()));
  EXPECT_TRUE(
      absl::IsNotFound(ResolveScenarioPath("x/none.yaml", dir).status()));
  EXPECT_FALSE(ResolveScenarioPath("", dir).ok());
  std::filesystem::remove_all(dir);
}

// A store and a mission runner in memory: which runs the study holds, how
// often each run was started, what was saved.
class FakeStudy {
 public:
  explicit FakeStudy(std::string study) : study_(std::move(study)) {}

  void Hold(const RunKey& key) { stored_.insert(KeyText(key)); }

  SweepHooks Hooks() {
    SweepHooks h;
    h.has_run = [this](const RunKey& key) -> absl::StatusOr<bool> {
      std::lock_guard lock(mu_);
      return stored_.count(KeyText(key)) > 0;
    };
    h.run = [this](const SweepRun& run) -> absl::StatusOr<MissionRecord> {
      const int now = ++in_flight_;
      int seen = max_in_flight_.load();
      while (now > seen && !max_in_flight_.compare_exchange_weak(seen, now)) {
      }
      absl::StatusOr<MissionRecord> out = Make(run);
      --in_flight_;
      return out;
    };
    h.save =
        [this](const MissionRecord& r) -> absl::StatusOr<storage::SaveOutcome> {
      std::lock_guard lock(mu_);
      RunKey key{r.scenario, r.variant, r.k, r.drones, *r.run_index};
      EXPECT_TRUE(stored_.insert(KeyText(key)).second) << KeyText(key);
      ++saves_[KeyText(key)];
      storage::SaveOutcome outcome;
      if (spool_all_) {
        outcome.spool_path = "/spool/" + KeyText(key);
      } else {
        outcome.mission_id = static_cast<int64_t>(stored_.size());
      }
      return outcome;
    };
    h.on_progress = [this](const SweepProgress& p, const RunEvent* e) {
      EXPECT_FALSE(in_progress_.exchange(true)) << "on_progress re-entered";
      last_ = p;
      if (e != nullptr) events_.push_back(*e);
      in_progress_ = false;
    };
    double* clock = &clock_s_;
    h.now_s = [clock] { return *clock += 1; };
    return h;
  }

  // Hooks for the test to shape each run's result.
  std::function<absl::StatusOr<MissionRecord>(const SweepRun&, MissionRecord)>
      shape;

  std::set<std::string> stored_;
  std::map<std::string, int> saves_;
  std::map<std::string, int> starts_;
  std::vector<RunEvent> events_;
  SweepProgress last_;
  std::atomic<int> in_flight_{0}, max_in_flight_{0};
  bool spool_all_ = false;

 private:
  absl::StatusOr<MissionRecord> Make(const SweepRun& run) {
    {
      std::lock_guard lock(mu_);
      ++starts_[KeyText(run.Key())];
    }
    MissionRecord r;
    r.scenario = run.scenario.name;
    r.variant = run.variant;
    r.k = run.k;
    r.drones = run.drones;
    r.seed = run.seed;
    r.study = study_;
    r.run_index = run.run_index;
    r.status = MissionStatus::kCompleted;
    r.completed = true;
    r.mission_time_s = 100 + run.run_index;
    if (shape) return shape(run, std::move(r));
    return r;
  }

  std::string study_;
  std::mutex mu_;
  std::atomic<bool> in_progress_{false};
  double clock_s_ = 0;
};

TEST(RunSweep, RunsWhatTheStudyLacksOnceEach) {
  SweepGrid grid = PaperGrid(2);
  grid.scenarios.resize(1);
  absl::StatusOr<SweepPlan> plan = PlanSweep(grid, "s1");
  ASSERT_TRUE(plan.ok());
  FakeStudy fake("s1");
  // Already stored: run 0 of every AD cell.
  int held = 0;
  for (const SweepRun& r : plan->runs) {
    if (r.variant == Variant::kAD && r.run_index == 0) {
      fake.Hold(r.Key());
      ++held;
    }
  }
  absl::StatusOr<SweepOutcome> out = RunSweep(*plan, "s1", 3, fake.Hooks());
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_FALSE(out->interrupted);
  EXPECT_EQ(out->progress.total, static_cast<int>(plan->runs.size()));
  EXPECT_EQ(out->progress.already_stored, held);
  EXPECT_EQ(out->progress.done, static_cast<int>(plan->runs.size()) - held);
  EXPECT_EQ(out->progress.failed, 0);
  EXPECT_EQ(fake.stored_.size(), plan->runs.size());
  for (const auto& [key, n] : fake.starts_) EXPECT_EQ(n, 1) << key;
  EXPECT_EQ(fake.starts_.size(), plan->runs.size() - held);
  EXPECT_LE(fake.max_in_flight_.load(), 3);
  EXPECT_EQ(fake.last_.running, 0);
  EXPECT_EQ(fake.events_.size(), plan->runs.size() - held);
}

TEST(RunSweep, ResumesAfterAStopAndAfterFailures) {
  SweepGrid grid = PaperGrid(3);
  grid.scenarios.resize(1);
  grid.variants = {Variant::kOB};
  grid.drones = {4};
  absl::StatusOr<SweepPlan> plan = PlanSweep(grid, "s2");  // 3 k x 3 runs
  ASSERT_TRUE(plan.ok());
  ASSERT_EQ(plan->runs.size(), 9u);
  FakeStudy fake("s2");
  std::atomic<bool> stop{false};
  std::atomic<int> calls{0};
  // First pass: run index 1 cannot run; the 5th start asks to stop, and
  // its record ends "failed" (its processes got the interrupt too).
  fake.shape = [&](const SweepRun& run,
                   MissionRecord r) -> absl::StatusOr<MissionRecord> {
    if (++calls == 5) {
      stop = true;
      r.status = MissionStatus::kFailed;
      r.completed = false;
      return r;
    }
    if (run.run_index == 1) return absl::UnavailableError("world: gone");
    return r;
  };
  absl::StatusOr<SweepOutcome> first =
      RunSweep(*plan, "s2", 1, fake.Hooks(), &stop);
  ASSERT_TRUE(first.ok());
  EXPECT_TRUE(first->interrupted);
  // Starts 1..4: runs 0, 1 (error), 2 of k=1 and run 0 of k=2; start 5
  // (run 1 of k=2) is discarded.
  EXPECT_EQ(first->progress.done, 3);
  EXPECT_EQ(first->progress.failed, 1);
  ASSERT_EQ(first->failures.size(), 1u);
  EXPECT_EQ(first->failures[0], "scenario-a OB k=1 m=4 run 1: world: gone");
  EXPECT_EQ(fake.stored_.size(), 3u);
  EXPECT_EQ(fake.events_.back().status, "interrupted");

  // Second pass: everything works; only the 6 missing runs start.
  fake.shape = nullptr;
  fake.starts_.clear();
  stop = false;
  absl::StatusOr<SweepOutcome> second =
      RunSweep(*plan, "s2", 2, fake.Hooks(), &stop);
  ASSERT_TRUE(second.ok());
  EXPECT_FALSE(second->interrupted);
  EXPECT_EQ(second->progress.already_stored, 3);
  EXPECT_EQ(second->progress.done, 6);
  EXPECT_EQ(fake.starts_.size(), 6u);
  EXPECT_EQ(fake.stored_.size(), 9u);
  for (const auto& [key, n] : fake.saves_) EXPECT_EQ(n, 1) << key;

  // Third pass: nothing left.
  fake.starts_.clear();
  absl::StatusOr<SweepOutcome> third = RunSweep(*plan, "s2", 2, fake.Hooks());
  ASSERT_TRUE(third.ok());
  EXPECT_EQ(third->progress.already_stored, 9);
  EXPECT_EQ(third->progress.to_run, 0);
  EXPECT_TRUE(fake.starts_.empty());
}

TEST(RunSweep, ForeignRecordsAreFailuresAndNotStored) {
  SweepGrid grid = PaperGrid(2);
  grid.scenarios.resize(1);
  grid.variants = {Variant::kSB};
  grid.ks = {1};
  grid.drones = {2};
  absl::StatusOr<SweepPlan> plan = PlanSweep(grid, "s3");
  ASSERT_TRUE(plan.ok());
  FakeStudy fake("s3");
  fake.shape = [](const SweepRun& run,
                  MissionRecord r) -> absl::StatusOr<MissionRecord> {
    if (run.run_index == 0) r.scenario = "scenario-x";
    if (run.run_index == 1) r.seed ^= 1;
    return r;
  };
  absl::StatusOr<SweepOutcome> out = RunSweep(*plan, "s3", 1, fake.Hooks());
  ASSERT_TRUE(out.ok());
  EXPECT_EQ(out->progress.failed, 2);
  EXPECT_EQ(out->progress.done, 0);
  EXPECT_TRUE(fake.stored_.empty());
  EXPECT_TRUE(absl::StrContains(out->failures[0], "'scenario-x'"));
  EXPECT_TRUE(absl::StrContains(out->failures[1], "seed"));
}

TEST(RunSweep, FailedMissionsAreNotStoredAndRunAgain) {
  SweepGrid grid = PaperGrid(3);
  grid.scenarios.resize(1);
  grid.variants = {Variant::kAD};
  grid.ks = {1};
  grid.drones = {2};
  absl::StatusOr<SweepPlan> plan = PlanSweep(grid, "s6");
  ASSERT_TRUE(plan.ok());
  FakeStudy fake("s6");
  fake.shape = [](const SweepRun& run,
                  MissionRecord r) -> absl::StatusOr<MissionRecord> {
    if (run.run_index == 1) {
      r.status = MissionStatus::kFailed;
      r.completed = false;
    }
    return r;
  };
  absl::StatusOr<SweepOutcome> out = RunSweep(*plan, "s6", 1, fake.Hooks());
  ASSERT_TRUE(out.ok());
  EXPECT_FALSE(out->interrupted);
  EXPECT_EQ(out->progress.done, 2);
  EXPECT_EQ(out->progress.failed, 1);
  EXPECT_EQ(fake.stored_.size(), 2u);
  ASSERT_EQ(out->failures.size(), 1u);
  EXPECT_TRUE(absl::StartsWith(out->failures[0],
                               "scenario-a AD k=1 m=2 run 1: a service"));
  fake.shape = nullptr;
  fake.starts_.clear();
  out = RunSweep(*plan, "s6", 1, fake.Hooks());
  ASSERT_TRUE(out.ok());
  EXPECT_EQ(out->progress.done, 1);
  EXPECT_EQ(fake.starts_.size(), 1u);
  EXPECT_EQ(fake.starts_.begin()->first, "scenario-a/AD/1/2/1");
}

TEST(RunSweep, CountsSpooledAndNotCompletedMissions) {
  SweepGrid grid = PaperGrid(4);
  grid.scenarios.resize(1);
  grid.variants = {Variant::kAD};
  grid.ks = {2};
  grid.drones = {4};
  absl::StatusOr<SweepPlan> plan = PlanSweep(grid, "s4");
  ASSERT_TRUE(plan.ok());
  FakeStudy fake("s4");
  fake.spool_all_ = true;
  fake.shape = [](const SweepRun& run,
                  MissionRecord r) -> absl::StatusOr<MissionRecord> {
    if (run.run_index % 2 == 1) {
      r.status = MissionStatus::kTimeLimit;
      r.completed = false;
    }
    return r;
  };
  absl::StatusOr<SweepOutcome> out = RunSweep(*plan, "s4", 2, fake.Hooks());
  ASSERT_TRUE(out.ok());
  EXPECT_EQ(out->progress.done, 4);
  EXPECT_EQ(out->progress.spooled, 4);
  EXPECT_EQ(out->progress.not_completed, 2);
  EXPECT_EQ(out->progress.failed, 0);
  // The fake clock advances one second per reading: ETA is 0 at the end.
  ASSERT_TRUE(out->progress.eta_s.has_value());
  EXPECT_EQ(*out->progress.eta_s, 0);
}

TEST(RunSweep, AnUnreadableStudyIsAnError) {
  absl::StatusOr<SweepPlan> plan = PlanSweep(PaperGrid(1), "s5");
  ASSERT_TRUE(plan.ok());
  FakeStudy fake("s5");
  SweepHooks hooks = fake.Hooks();
  hooks.has_run = [](const RunKey&) -> absl::StatusOr<bool> {
    return absl::UnavailableError("connection refused");
  };
  absl::StatusOr<SweepOutcome> out = RunSweep(*plan, "s5", 1, hooks);
  EXPECT_TRUE(absl::IsUnavailable(out.status())) << out.status();
  EXPECT_TRUE(fake.starts_.empty());
  EXPECT_FALSE(RunSweep(*plan, "s5", 0, fake.Hooks()).ok());
}

TEST(ProgressBar, ShowsCountsAndEta) {
  SweepProgress p;
  p.to_run = 10;
  p.done = 3;
  p.failed = 1;
  p.running = 2;
  p.elapsed_s = 40;
  p.eta_s = 60;
  EXPECT_EQ(FormatProgressBar(p, 10),
            "[####......]  4/10  1 failed  2 running  40s elapsed  ETA 1m 00s");
  p.eta_s.reset();
  EXPECT_TRUE(absl::EndsWith(FormatProgressBar(p, 10), "ETA ?"));
  EXPECT_EQ(FormatDuration(3725), "1h 02m");
  EXPECT_EQ(FormatDuration(59.6), "1m 00s");
}

}  // namespace
}  // namespace simcov::study
