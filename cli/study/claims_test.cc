#include <gtest/gtest.h>

#include <map>

#include "cli/study/report.h"

namespace simcov::study {
namespace {

using storage::MissionRecord;
using storage::StudyCell;
using storage::Variant;

constexpr Variant kAll[] = {Variant::kAD, Variant::kOB, Variant::kSB,
                            Variant::kFP};

StudyCell Cell(const std::string& scenario, Variant v, int k, int m,
               double mean) {
  StudyCell c;
  c.scenario = scenario;
  c.variant = v;
  c.k = k;
  c.drones = m;
  c.runs = c.completed = 5;
  c.mission_time_s = {.n = 5, .mean = mean, .stddev = 4};
  c.mean_delta_px_per_m = {.n = 5, .mean = 300, .stddev = 10};
  return c;
}

// Mission times of a whole Fig. 6 grid (both scenarios, k 1..3, m 2..8)
// shaped so that every Fig. 6 claim holds (`holds`) or fails.
std::vector<StudyCell> Grid(bool holds) {
  std::vector<StudyCell> cells;
  for (const std::string scenario : {"scenario-a", "scenario-b"}) {
    for (Variant v : kAll) {
      for (int k = 1; k <= 3; ++k) {
        for (int m : {2, 4, 6, 8}) {
          if (k > m || (v == Variant::kFP && m % k != 0)) continue;
          const double base = holds ? 100.0 * k : 100.0 * (4 - k);
          const bool sb_cell = (scenario == "scenario-a" && k <= 2) ||
                               (scenario == "scenario-b" && k == 1);
          const double ob =
              holds ? (sb_cell ? 1.0 : 0.9) : (sb_cell ? 0.9 : 1.0);
          const double sb =
              holds ? (sb_cell ? 0.9 : 1.0) : (sb_cell ? 1.0 : 0.9);
          const double fp_ratio = holds ? (k == 1   ? 1.0
                                           : k == 2 ? 1.1
                                                    : 1.5)
                                        : (k == 1   ? 1.5
                                           : k == 2 ? 0.8
                                                    : 1.0);
          double f = 0;
          switch (v) {
            case Variant::kAD:
              f = holds ? 0.8 : 1.6;
              break;
            case Variant::kOB:
              f = ob;
              break;
            case Variant::kSB:
              f = sb;
              break;
            case Variant::kFP:
              f = ob * fp_ratio;
              break;
          }
          cells.push_back(Cell(scenario, v, k, m, base * f + m));
        }
      }
    }
  }
  return cells;
}

// A Fig. 7 mission: objects captured at the given tick lists (tick 0.05 s).
MissionRecord Mission(int m, int run, double time_s,
                      const std::vector<std::vector<int64_t>>& ticks,
                      double explore_s) {
  MissionRecord r;
  r.scenario = "scenario-a";
  r.variant = Variant::kAD;
  r.k = 2;
  r.drones = m;
  r.run_index = run;
  r.completed = true;
  r.mission_time_s = time_s;
  r.config_json = R"({"tick_s":0.05})";
  for (size_t o = 0; o < ticks.size(); ++o) {
    const std::string id = "block-" + std::to_string(o + 1);
    r.objects.push_back({.id = id,
                         .detected_at_s = 1.0 + o,
                         .ready_at_s = 2.0 + o,
                         .covered_at_s = 3.0 + o});
    for (int64_t t : ticks[o]) {
      storage::Capture c;
      c.object_id = id;
      c.drone_ids = {1, 2};
      c.tick = t;
      c.valid = true;
      r.captures.push_back(c);
    }
  }
  for (int d = 1; d <= m; ++d) {
    storage::DroneStats s;
    s.id = d;
    s.explore_s = explore_s + d % 2;  // a little spread between drones
    r.drone_stats.push_back(s);
  }
  return r;
}

StudyData Data(bool holds) {
  StudyData d;
  d.summary.name = "s";
  d.summary.cells = Grid(holds);
  const double deltas[] = {holds ? 420.0 : 250.0, 300, 310, 290};
  for (int i = 0; i < 4; ++i) {
    d.summary.delta_by_variant.push_back(
        {kAll[i], {.n = 20, .mean = deltas[i], .stddev = 15}});
  }
  // Ticks: sequential spans [0,400], [600,1000]; overlapping spans
  // [0,400] and [200,800]; a 30 s pause is 600 ticks.
  const std::vector<std::vector<int64_t>> sequential = {{0, 200, 400},
                                                        {600, 800, 1000}};
  const std::vector<std::vector<int64_t>> parallel_with_pause = {
      {0, 200, 400, 1000}, {200, 500, 800}};
  for (int run = 0; run < 3; ++run) {
    d.fig7[2].push_back(Mission(2, run, 300 + run,
                                holds ? sequential : parallel_with_pause,
                                holds ? 100 + run : 300 + run));
    for (int m : {4, 6, 8}) {
      d.fig7[m].push_back(Mission(m, run, 200 + run,
                                  holds ? parallel_with_pause : sequential,
                                  holds ? 100 + m + run : 300.0 / m * 2 + run));
    }
  }
  return d;
}

std::map<std::string, ClaimResult> ById(const std::vector<ClaimResult>& v) {
  std::map<std::string, ClaimResult> out;
  for (const ClaimResult& c : v) out[c.id] = c;
  return out;
}

const char* kIds[] = {"1",  "2a", "2b", "3a", "3b", "4a",
                      "4b", "4c", "5a", "5b", "5c", "6"};

TEST(Claims, EveryClaimMatchesWhenTheDataShowIt) {
  const auto claims = EvaluateClaims(Data(true), ReportOptions{});
  ASSERT_EQ(claims.size(), std::size(kIds));
  const auto by_id = ById(claims);
  for (const char* id : kIds) {
    ASSERT_TRUE(by_id.count(id)) << id;
    EXPECT_EQ(by_id.at(id).verdict, Verdict::kMatched)
        << id << ": " << by_id.at(id).numbers;
    EXPECT_FALSE(by_id.at(id).claim.empty());
    EXPECT_FALSE(by_id.at(id).test.empty());
  }
  // Steps in k per scenario: AD, OB, SB 1 (m = 2) + 3 x 2 = 7 each, FP 5.
  EXPECT_NE(by_id.at("1").numbers.find("52 of 52 steps"), std::string::npos)
      << by_id.at("1").numbers;
  EXPECT_NE(by_id.at("4b").numbers.find("mean FP/OB ratio 1.10"),
            std::string::npos)
      << by_id.at("4b").numbers;
  EXPECT_NE(by_id.at("5c").numbers.find("longest pause 30.0 s"),
            std::string::npos)
      << by_id.at("5c").numbers;
}

TEST(Claims, EveryClaimFailsWhenTheDataContradictIt) {
  const auto by_id = ById(EvaluateClaims(Data(false), ReportOptions{}));
  for (const char* id : kIds) {
    EXPECT_EQ(by_id.at(id).verdict, Verdict::kNotMatched)
        << id << ": " << by_id.at(id).numbers;
  }
  EXPECT_NE(by_id.at("1").numbers.find("0 of 52 steps"), std::string::npos)
      << by_id.at("1").numbers;
}

TEST(Claims, NothingToCompareIsNotEnoughData) {
  StudyData empty;
  for (const ClaimResult& c : EvaluateClaims(empty, ReportOptions{})) {
    EXPECT_EQ(c.verdict, Verdict::kNotEnoughData) << c.id << ": " << c.numbers;
  }
  // One completed run per cell is too few for a comparison.
  StudyData thin = Data(true);
  for (StudyCell& c : thin.summary.cells) c.mission_time_s.n = 1;
  const auto by_id = ById(EvaluateClaims(thin, ReportOptions{}));
  for (const char* id : {"1", "2a", "2b", "3a", "4a", "4b", "4c"}) {
    EXPECT_EQ(by_id.at(id).verdict, Verdict::kNotEnoughData) << id;
  }
}

TEST(Claims, MixedEvidenceIsPartlyMatched) {
  StudyData d = Data(true);
  // SB slower than OB at m = 2 only (one of four m values) in every 2a cell.
  for (StudyCell& c : d.summary.cells) {
    const bool sb_cell = (c.scenario == "scenario-a" && c.k <= 2) ||
                         (c.scenario == "scenario-b" && c.k == 1);
    if (sb_cell && c.variant == Variant::kSB && c.drones == 2) {
      c.mission_time_s.mean += 1000;
    }
  }
  const auto by_id = ById(EvaluateClaims(d, ReportOptions{}));
  EXPECT_EQ(by_id.at("2a").verdict, Verdict::kPartly) << by_id.at("2a").numbers;
  EXPECT_NE(by_id.at("2a").numbers.find("SB faster in 9 of 12 cells"),
            std::string::npos)
      << by_id.at("2a").numbers;
}

TEST(CoverageShape, SpansPausesAndParallelism) {
  MissionRecord r = Mission(4, 0, 100, {{0, 100, 200}, {300, 400}}, 10);
  CoverageShape s = AnalyseCoverage(r);
  EXPECT_EQ(s.objects_captured, 2);
  EXPECT_EQ(s.max_parallel, 1);
  EXPECT_EQ(s.interrupted, 0);
  EXPECT_DOUBLE_EQ(s.longest_pause_s, 5);
  // Touching spans ([0,200] and [200,400]) are not parallel.
  s = AnalyseCoverage(Mission(4, 0, 100, {{0, 200}, {200, 400}}, 10));
  EXPECT_EQ(s.max_parallel, 1);
  s = AnalyseCoverage(
      Mission(4, 0, 100, {{0, 900}, {100, 200}, {150, 300}}, 10));
  EXPECT_EQ(s.max_parallel, 3);
  EXPECT_EQ(s.interrupted, 1);  // 900 - 0 ticks = 45 s > 20 s
  EXPECT_DOUBLE_EQ(s.longest_pause_s, 45);
  // Invalid captures do not count.
  r.captures[1].valid = false;
  r.captures[2].tick = 1000;
  s = AnalyseCoverage(r);
  EXPECT_EQ(s.interrupted, 1);
  EXPECT_EQ(s.max_parallel, 2);
}

TEST(RepresentativeMission, PicksTheMedianCompletedRun) {
  std::vector<MissionRecord> v = {
      Mission(4, 0, 300, {}, 1), Mission(4, 1, 100, {}, 1),
      Mission(4, 2, 200, {}, 1), Mission(4, 3, 50, {}, 1)};
  v[3].completed = false;
  ASSERT_NE(RepresentativeMission(v), nullptr);
  EXPECT_EQ(RepresentativeMission(v)->run_index, 2);
  v.pop_back();
  v.pop_back();
  EXPECT_EQ(RepresentativeMission(v)->run_index, 1);  // lower of the two
  for (auto& r : v) r.completed = false;
  EXPECT_EQ(RepresentativeMission(v), nullptr);
}

}  // namespace
}  // namespace simcov::study
