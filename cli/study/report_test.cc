// The report end to end: synthetic missions stored in a throwaway cluster,
// read back by LoadStudyData, written by WriteReport, files checked.
#include "cli/study/report.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_split.h"
#include "cli/study/testing/xml_check.h"
#include "storage/pg_store.h"
#include "storage/testing/status_testing.h"
#include "storage/testing/test_cluster.h"

namespace simcov::study {
namespace {

using storage::MissionRecord;
using storage::MissionStatus;
using storage::Variant;
using testing::CountOf;
using testing::XmlProblem;

struct Spec {
  std::string study = "paper-test";
  std::string scenario = "scenario-a";
  Variant variant = Variant::kAD;
  int k = 1;
  int m = 2;
  int run = 0;
  double time_s = 100;
  double delta = 300;
  MissionStatus status = MissionStatus::kCompleted;
  double explore_base_s = 50;  // drone d explores base + 20 (d - 1) s
  int64_t collisions = 0;
  double collision_s = 0;
  int64_t separation_violations = 0;
  int64_t object_distance_violations = 0;
};

MissionRecord Make(const Spec& s) {
  MissionRecord r;
  r.uid = storage::NewUuid();
  r.scenario = s.scenario;
  r.scenario_hash = "00000000000000aa";
  r.software_version = "0.1.0";
  r.config_json = R"({"tick_s":0.05})";
  r.study = s.study;
  r.run_index = s.run;
  r.started_at = storage::Timestamp(
      std::chrono::microseconds(1765670400000000LL + s.run * 60000000LL));
  r.ended_at = r.started_at + std::chrono::seconds(5);
  r.status = s.status;
  r.completed = s.status == MissionStatus::kCompleted;
  if (s.status == MissionStatus::kCompleted ||
      s.status == MissionStatus::kIncompleteCoverage) {
    r.agents_done_at_s = s.time_s;
  }
  r.collisions = s.collisions;
  r.collision_s = s.collision_s;
  r.separation_violations = s.separation_violations;
  r.object_distance_violations = s.object_distance_violations;
  r.variant = s.variant;
  r.k = s.k;
  r.drones = s.m;
  r.seed = 1000 + s.run;
  r.mission_time_s = s.time_s;
  r.coverage_fraction = r.completed ? 1.0 : 0.5;
  r.mean_delta_px_per_m = s.delta;
  r.planned_delta_px_per_m = s.delta + 25;
  r.wall_time_s = 5;
  r.sim_speed_factor = s.time_s / 5;
  for (int o = 1; o <= 3; ++o) {
    const std::string id = "block-" + std::to_string(o);
    r.objects.push_back({.id = id,
                         .detected_at_s = 10.0 * o,
                         .ready_at_s = 10.0 * o + 5,
                         .covered_at_s = 10.0 * o + 40});
    for (int c = 0; c < 3; ++c) {
      storage::Capture cap;
      cap.group_id = o * 10 + c;
      cap.drone_ids = {1, 2};
      cap.object_id = id;
      cap.tick = static_cast<int64_t>((10.0 * o + 10 + 10 * c) / 0.05);
      cap.valid = true;
      r.captures.push_back(cap);
    }
  }
  for (int d = 1; d <= s.m; ++d) {
    storage::DroneStats ds;
    ds.id = d;
    ds.explore_s = s.explore_base_s + 20 * (d - 1);
    r.drone_stats.push_back(ds);
  }
  return r;
}

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// CSV rows keyed by the first `key_columns` fields joined with '/'.
std::map<std::string, std::vector<std::string>> Rows(const std::string& csv,
                                                     int key_columns) {
  std::map<std::string, std::vector<std::string>> out;
  bool header = true;
  for (absl::string_view line : absl::StrSplit(csv, '\n', absl::SkipEmpty())) {
    if (header) {
      header = false;
      continue;
    }
    std::vector<std::string> f = absl::StrSplit(line, ',');
    std::string key;
    for (int i = 0; i < key_columns; ++i) key += (i ? "/" : "") + f[i];
    out[key] = f;
  }
  return out;
}

double Num(const std::string& s) {
  double v = NAN;
  EXPECT_TRUE(absl::SimpleAtod(s, &v)) << s;
  return v;
}

class ReportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    storage::PgStoreOptions options;
    options.conninfo = storage::testing::TestCluster::Get().NewDatabase();
    auto store = storage::PgStore::Connect(options);
    ASSERT_TRUE(store.ok()) << store.status();
    store_ = std::move(*store);
    SIMCOV_ASSERT_OK(store_->Migrate());
    out_ = ::testing::TempDir() + "/report-" + std::to_string(::getpid()) +
           "-" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    std::filesystem::remove_all(out_);
  }
  void TearDown() override { std::filesystem::remove_all(out_); }

  void Save(const Spec& s) {
    MissionRecord r = Make(s);
    SIMCOV_ASSERT_OK(storage::Validate(r));
    auto saved = store_->SaveMission(r);
    ASSERT_TRUE(saved.ok()) << saved.status();
    ids_[std::make_tuple(s.study, s.variant, s.k, s.m, s.run, s.scenario)] =
        saved->id;
  }

  std::unique_ptr<storage::PgStore> store_;
  std::string out_;
  std::map<std::tuple<std::string, Variant, int, int, int, std::string>,
           int64_t>
      ids_;
};

TEST_F(ReportTest, TablesFiguresAndClaimsFromStoredMissions) {
  // Scenario A, AD, k = 1, m = 2: three completed runs and one that hit the
  // time limit (left out of the means).
  const double ad_k1[] = {100, 110, 130}, ad_k1_delta[] = {300, 320, 340};
  for (int i = 0; i < 3; ++i) {
    Save({.run = i, .time_s = ad_k1[i], .delta = ad_k1_delta[i]});
  }
  Save({.run = 3,
        .time_s = 3600,
        .delta = 999,
        .status = MissionStatus::kTimeLimit});
  Save({.variant = Variant::kOB, .run = 0, .time_s = 120, .delta = 250});
  Save({.variant = Variant::kOB, .run = 1, .time_s = 140, .delta = 270});
  Save({.scenario = "scenario-b",
        .variant = Variant::kSB,
        .k = 2,
        .m = 4,
        .time_s = 400,
        .delta = 280});
  // The Fig. 7 cells: A, AD, k = 2, m = 2 (three runs) and m = 4 (one).
  const double fig7a_times[] = {200, 300, 250};
  for (int i = 0; i < 3; ++i) {
    Save({.k = 2,
          .run = i,
          .time_s = fig7a_times[i],
          .delta = 330,
          .explore_base_s = 50.0 + 10 * i});
  }
  Save({.k = 2, .m = 4, .time_s = 180, .delta = 330});
  // Another study's mission must not leak in.
  Save({.study = "other", .run = 0, .time_s = 5000, .delta = 10});

  ReportOptions options;
  options.study = "paper-test";
  options.out_dir = out_;
  absl::StatusOr<StudyData> data = LoadStudyData(*store_, options);
  ASSERT_TRUE(data.ok()) << data.status();
  EXPECT_EQ(data->missions.size(), 11u);
  ASSERT_EQ(data->fig7.size(), 2u);
  EXPECT_EQ(data->fig7.at(2).size(), 3u);
  absl::StatusOr<std::vector<std::string>> written =
      WriteReport(*data, options);
  ASSERT_TRUE(written.ok()) << written.status();

  // Fig. 6a/6b table: hand-computed means and sample standard deviations.
  auto cells = Rows(Read(out_ + "/fig6_cells.csv"), 4);
  ASSERT_EQ(cells.size(), 5u);
  const auto& ad = cells.at("scenario-a/AD/1/2");
  EXPECT_EQ(ad[4], "4");  // runs
  EXPECT_EQ(ad[5], "3");  // completed
  EXPECT_EQ(ad[6], "3");
  EXPECT_NEAR(Num(ad[7]), 113.333333, 1e-4);  // (100 + 110 + 130) / 3
  EXPECT_NEAR(Num(ad[8]), 15.275252, 1e-4);   // sqrt(700 / 3)
  EXPECT_NEAR(Num(ad[10]), 320, 1e-9);
  EXPECT_NEAR(Num(ad[11]), 20, 1e-9);
  const auto& ob = cells.at("scenario-a/OB/1/2");
  EXPECT_NEAR(Num(ob[7]), 130, 1e-9);
  EXPECT_NEAR(Num(ob[8]), 14.142136, 1e-4);  // sqrt(200)
  const auto& fig7cell = cells.at("scenario-a/AD/2/2");
  EXPECT_NEAR(Num(fig7cell[7]), 250, 1e-9);
  EXPECT_NEAR(Num(fig7cell[8]), 50, 1e-9);
  EXPECT_EQ(cells.at("scenario-b/SB/2/4")[8], "0");  // one run: no spread

  // Fig. 6c: δ by variant over completed missions.
  auto deltas = Rows(Read(out_ + "/fig6c_delta.csv"), 1);
  ASSERT_EQ(deltas.size(), 3u);
  // AD: 300, 320, 340 and four times 330: mean 2280 / 7, variance
  // (25.714^2 + 5.714^2 + 14.286^2 + 4 x 4.286^2) / 6.
  EXPECT_EQ(deltas.at("AD")[1], "7");
  EXPECT_NEAR(Num(deltas.at("AD")[2]), 2280.0 / 7, 1e-3);
  EXPECT_NEAR(Num(deltas.at("AD")[3]), std::sqrt(971.428571 / 6), 1e-3);
  EXPECT_NEAR(Num(deltas.at("OB")[2]), 260, 1e-9);

  // Fig. 7e: the m = 2 missions explore 60, 70, 80 s per drone on average.
  auto explore = Rows(Read(out_ + "/fig7e_exploration.csv"), 1);
  EXPECT_EQ(explore.at("2")[1], "3");
  EXPECT_NEAR(Num(explore.at("2")[2]), 70, 1e-9);
  EXPECT_NEAR(Num(explore.at("2")[3]), 10, 1e-9);
  EXPECT_NEAR(Num(explore.at("4")[2]), 80, 1e-9);  // 50, 70, 90, 110

  // Object times: 3 objects of 4 missions; the median m = 2 run (250 s,
  // run 2) is the one shown.
  const std::string objects = Read(out_ + "/fig7_object_times.csv");
  EXPECT_EQ(CountOf(objects, "\n"), 1 + 12);
  const int64_t shown =
      ids_.at({"paper-test", Variant::kAD, 2, 2, 2, "scenario-a"});
  EXPECT_EQ(CountOf(objects, absl::StrCat("2,", shown, ",2,1,")), 3);
  EXPECT_EQ(CountOf(Read(out_ + "/missions.csv"), "\n"), 1 + 11);

  // Figures: well-formed, one bar per cell (per object on the timelines).
  for (const char* f : {"fig6a.svg", "fig6b.svg", "fig6c.svg", "fig7a.svg",
                        "fig7b.svg", "fig7e.svg"}) {
    const std::string svg = Read(out_ + "/" + f);
    ASSERT_FALSE(svg.empty()) << f;
    EXPECT_EQ(XmlProblem(svg), "") << f;
  }
  const std::string fig6a = Read(out_ + "/fig6a.svg");
  EXPECT_EQ(CountOf(fig6a, "class=\"bar\""), 4);
  EXPECT_EQ(CountOf(fig6a, "class=\"bar\" data-cell=\"scenario-a AD k=1 m=2\""),
            1);
  EXPECT_EQ(CountOf(Read(out_ + "/fig6b.svg"), "class=\"bar\""), 1);
  EXPECT_EQ(CountOf(Read(out_ + "/fig6c.svg"), "class=\"bar\""), 3);
  const std::string fig7a = Read(out_ + "/fig7a.svg");
  EXPECT_EQ(CountOf(fig7a, "class=\"bar\""), 3);
  EXPECT_EQ(CountOf(fig7a, "class=\"capture\""), 9);
  EXPECT_NE(fig7a.find(absl::StrCat("mission ", shown, ", run 2")),
            std::string::npos);
  EXPECT_EQ(CountOf(Read(out_ + "/fig7e.svg"), "class=\"bar\""), 2);
  EXPECT_FALSE(std::filesystem::exists(out_ + "/fig7c.svg"));

  // report.md: one row per claim, verdicts computed.
  const std::string md = Read(out_ + "/report.md");
  for (const char* id :
       {"1", "2a", "2b", "3a", "3b", "4a", "4b", "4c", "5a", "5b", "5c", "6"}) {
    EXPECT_EQ(CountOf(md, absl::StrCat("\n| ", id, " | ")), 1) << id;
  }
  auto row = [&](const std::string& id) {
    const size_t at = md.find(absl::StrCat("\n| ", id, " | "));
    return md.substr(at + 1, md.find('\n', at + 1) - at - 1);
  };
  // k = 1 -> 2 at m = 2 (AD): 113.3 -> 250 s.
  EXPECT_TRUE(absl::StrContains(row("1"), "1 of 1 steps")) << row("1");
  EXPECT_TRUE(absl::EndsWith(row("1"), "**matched** |")) << row("1");
  // AD 325.7 px/m against OB 260 (SB has one run only).
  EXPECT_TRUE(absl::EndsWith(row("3b"), "**matched** |")) << row("3b");
  // AD 113.3 s against OB 130 s at A k = 1 m = 2.
  EXPECT_TRUE(absl::EndsWith(row("3a"), "**matched** |")) << row("3a");
  EXPECT_TRUE(absl::EndsWith(row("4a"), "**not enough data** |")) << row("4a");
  // m = k = 2: spans [20,40], [30,50], [40,60] s overlap: not sequential.
  EXPECT_TRUE(absl::EndsWith(row("5a"), "**not matched** |")) << row("5a");
  EXPECT_TRUE(absl::StrContains(md, "11 missions in 5 cells")) << md;
  EXPECT_TRUE(absl::StrContains(md, "Fig. 7c: no completed mission")) << md;
}

// Line of `text` that starts with `prefix`; empty when none does.
std::string LineStarting(const std::string& text, const std::string& prefix) {
  for (absl::string_view line : absl::StrSplit(text, '\n')) {
    if (absl::StartsWith(line, prefix)) return std::string(line);
  }
  return "";
}

// How missions ended and their safety, per cell, in report.md, the CSV
// tables and the figures' markers, for a small study with known numbers.
TEST_F(ReportTest, SafetyAndEndsByCell) {
  // A, AD, k = 1, m = 2: two completed (one with two collisions), one at the
  // time limit with a collision, one ended by the agents with coverage
  // incomplete.
  Save({.run = 0, .time_s = 100, .delta = 300});
  Save({.run = 1,
        .time_s = 130,
        .delta = 340,
        .collisions = 2,
        .collision_s = 1.5,
        .separation_violations = 1,
        .object_distance_violations = 3});
  Save({.run = 2,
        .time_s = 3600,
        .status = MissionStatus::kTimeLimit,
        .collisions = 1,
        .collision_s = 0.25,
        .object_distance_violations = 1});
  Save({.run = 3,
        .time_s = 700,
        .status = MissionStatus::kIncompleteCoverage,
        .separation_violations = 2});
  // A, OB, k = 1, m = 2: both completed, safe but for one close pass.
  Save({.variant = Variant::kOB, .run = 0, .time_s = 120});
  Save({.variant = Variant::kOB,
        .run = 1,
        .time_s = 140,
        .object_distance_violations = 2});
  // B, SB, k = 2, m = 4: its only mission ended with incomplete coverage.
  Save({.scenario = "scenario-b",
        .variant = Variant::kSB,
        .k = 2,
        .m = 4,
        .time_s = 400,
        .status = MissionStatus::kIncompleteCoverage});
  // Fig. 7 cell (A, AD, k = 2, m = 2): two completed, one at the time limit.
  Save({.k = 2, .run = 0, .time_s = 200, .delta = 330});
  Save({.k = 2, .run = 1, .time_s = 260, .delta = 330});
  Save({.k = 2,
        .run = 2,
        .time_s = 3600,
        .status = MissionStatus::kTimeLimit,
        .collisions = 1,
        .collision_s = 0.5});

  ReportOptions options;
  options.study = "paper-test";
  options.out_dir = out_;
  absl::StatusOr<StudyData> data = LoadStudyData(*store_, options);
  ASSERT_TRUE(data.ok()) << data.status();
  ASSERT_TRUE(WriteReport(*data, options).ok());
  const std::string md = Read(out_ + "/report.md");

  // The cell table: how missions ended beside the means over the completed
  // ones; no failed or interrupted columns, as there are none.
  EXPECT_NE(md.find("| scenario | variant | k | m | runs | completed | time "
                    "limit | incomplete coverage | mission time (completed) | "
                    "δ (completed) |"),
            std::string::npos)
      << md;
  EXPECT_EQ(LineStarting(md, "| scenario-a | AD | 1 | 2 |"),
            "| scenario-a | AD | 1 | 2 | 4 | 2 | 1 | 1 | 115.0 ± 21.2 s (n=2) "
            "| 320.0 ± 28.3 px/m (n=2) |");
  EXPECT_EQ(LineStarting(md, "| scenario-b | SB | 2 | 4 |"),
            "| scenario-b | SB | 2 | 4 | 1 | 0 | 0 | 1 | – | – |");
  EXPECT_FALSE(absl::StrContains(md, "| failed |")) << md;
  EXPECT_TRUE(absl::StrContains(md, "2 incomplete_coverage")) << md;
  EXPECT_TRUE(absl::StrContains(md, "`incomplete_coverage`: the agents ended"))
      << md;

  // The safety table, over every mission whatever its end.
  EXPECT_TRUE(absl::StrContains(
      md,
      "| scenario | variant | k | m | runs | missions with a collision | "
      "collisions | contact time (s) | separation violations | "
      "object-distance violations |"))
      << md;
  const size_t safety = md.find("## Safety by cell");
  ASSERT_NE(safety, std::string::npos) << md;
  const std::string safety_md = md.substr(safety);
  EXPECT_EQ(LineStarting(safety_md, "| scenario-a | AD | 1 | 2 |"),
            "| scenario-a | AD | 1 | 2 | 4 | 2 | 3 | 1.8 | 3 | 4 |");
  EXPECT_EQ(LineStarting(safety_md, "| scenario-a | OB | 1 | 2 |"),
            "| scenario-a | OB | 1 | 2 | 2 | 0 | 0 | 0.0 | 0 | 2 |");
  EXPECT_EQ(LineStarting(safety_md, "| scenario-a | AD | 2 | 2 |"),
            "| scenario-a | AD | 2 | 2 | 3 | 1 | 1 | 0.5 | 0 | 0 |");
  EXPECT_EQ(LineStarting(safety_md, "| **all** |"),
            "| **all** | | | | 10 | 3 | 4 | 2.2 | 3 | 6 |");

  // fig6_cells.csv carries the same counts after its means.
  auto cells = Rows(Read(out_ + "/fig6_cells.csv"), 4);
  const std::vector<std::string>& ad = cells.at("scenario-a/AD/1/2");
  ASSERT_EQ(ad.size(), 21u);
  EXPECT_EQ(std::vector<std::string>(ad.begin() + 12, ad.end()),
            (std::vector<std::string>{"1", "1", "0", "0", "2", "3", "1.75", "3",
                                      "4"}));

  // missions.csv: status, both resolutions, the done time and safety of
  // every mission.
  const std::string csv = Read(out_ + "/missions.csv");
  EXPECT_TRUE(absl::StartsWith(
      csv,
      "id,uid,scenario,variant,k,m,run_index,seed,status,completed,"
      "mission_time_s,coverage_fraction,mean_delta_px_per_m,wall_time_s,"
      "planned_delta_px_per_m,agents_done_at_s,collisions,collision_s,"
      "separation_violations,object_distance_violations\n"))
      << csv;
  auto missions = Rows(csv, 1);
  const auto id = [&](Variant v, int k, int m, int run) {
    return absl::StrCat(ids_.at({"paper-test", v, k, m, run, "scenario-a"}));
  };
  const std::vector<std::string>& limit =
      missions.at(id(Variant::kAD, 1, 2, 2));
  EXPECT_EQ(limit[8], "time_limit");
  EXPECT_EQ(limit[14], "325");  // planned δ: δ + 25
  EXPECT_EQ(limit[15], "");     // not ended by the agents
  EXPECT_EQ(limit[16], "1");
  EXPECT_EQ(limit[17], "0.25");
  EXPECT_EQ(limit[19], "1");
  const std::vector<std::string>& incomplete =
      missions.at(id(Variant::kAD, 1, 2, 3));
  EXPECT_EQ(incomplete[8], "incomplete_coverage");
  EXPECT_EQ(incomplete[9], "0");
  EXPECT_EQ(incomplete[15], "700");
  EXPECT_EQ(incomplete[18], "2");

  // Figures: the cells that did not all complete or had a collision are
  // marked, with a legend line each.
  const std::string fig6a = Read(out_ + "/fig6a.svg");
  EXPECT_EQ(XmlProblem(fig6a), "");
  EXPECT_EQ(CountOf(fig6a, "class=\"incomplete\""), 2);  // AD k=1, AD k=2
  EXPECT_EQ(CountOf(fig6a,
                    "class=\"incomplete\" data-cell=\"scenario-a AD "
                    "k=1 m=2\""),
            1);
  EXPECT_EQ(CountOf(fig6a, "class=\"collision\""), 2);
  EXPECT_EQ(CountOf(fig6a, "data-cell=\"scenario-a OB k=1 m=2\""), 1);  // bar
  EXPECT_EQ(CountOf(fig6a, "class=\"mark-legend\""), 2);
  EXPECT_TRUE(absl::StrContains(
      fig6a,
      "<title>2 of 4 missions did not complete (1 time limit, 1 "
      "incomplete coverage)</title>"))
      << fig6a;
  EXPECT_TRUE(absl::StrContains(
      fig6a,
      "<title>3 collisions in 2 of 4 missions, 1.8 s in contact</title>"))
      << fig6a;
  EXPECT_TRUE(absl::StrContains(fig6a, "completed missions (s)"));
  // Scenario B's only cell never completed: its place holds the marker.
  const std::string fig6b = Read(out_ + "/fig6b.svg");
  EXPECT_EQ(XmlProblem(fig6b), "");
  EXPECT_EQ(CountOf(fig6b, "class=\"bar\""), 0);
  EXPECT_EQ(CountOf(fig6b, "class=\"missing\""), 1);
  EXPECT_EQ(CountOf(fig6b, "class=\"incomplete\""), 1);
  // δ by variant: AD (not all completed, collisions) and SB (none completed).
  const std::string fig6c = Read(out_ + "/fig6c.svg");
  EXPECT_EQ(CountOf(fig6c, "class=\"bar\""), 2);  // AD, OB
  EXPECT_EQ(CountOf(fig6c, "class=\"incomplete\" data-cell=\"AD\""), 1);
  EXPECT_EQ(CountOf(fig6c, "class=\"collision\" data-cell=\"AD\""), 1);
  EXPECT_EQ(CountOf(fig6c, "class=\"missing\" data-cell=\"SB\""), 1);
  EXPECT_EQ(CountOf(fig6c, "class=\"incomplete\" data-cell=\"OB\""), 0);
  // Fig. 7a shows a completed run of a cell that had a time limit.
  const std::string fig7a = Read(out_ + "/fig7a.svg");
  EXPECT_EQ(XmlProblem(fig7a), "");
  EXPECT_EQ(CountOf(fig7a,
                    "class=\"incomplete\" data-cell=\"scenario-a AD "
                    "k=2 m=2\""),
            1);
  EXPECT_TRUE(absl::StrContains(
      fig7a, "its cell: 1 of 3 missions did not complete (1 time limit)"))
      << fig7a;
  EXPECT_EQ(CountOf(fig7a, "class=\"collision\""), 1);
  const std::string fig7e = Read(out_ + "/fig7e.svg");
  EXPECT_EQ(CountOf(fig7e, "class=\"incomplete\" data-cell=\"m=2\""), 1);
}

TEST_F(ReportTest, UnknownStudyIsNotFound) {
  ReportOptions options;
  options.study = "nope";
  options.out_dir = out_;
  EXPECT_TRUE(absl::IsNotFound(LoadStudyData(*store_, options).status()));
}

}  // namespace
}  // namespace simcov::study
