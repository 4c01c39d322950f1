// What `simcov missions list` and `missions show` print, on synthetic
// missions (no database).
#include "cli/missions_cmd.h"

#include <gtest/gtest.h>

#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_split.h"
#include "storage/testing/sample_mission.h"

namespace simcov::cli {
namespace {

using storage::MissionStatus;
using storage::MissionSummary;

MissionSummary Row(int64_t id, MissionStatus status) {
  MissionSummary m;
  m.id = id;
  m.uid = "3f0b6c1e-8d2a-4c55-9e7b-0a1d2c3e4f5" + std::to_string(id);
  m.scenario = "scenario-b";
  m.variant = storage::Variant::kSB;
  m.k = 2;
  m.drones = 6;
  m.seed = 77;
  m.status = status;
  m.completed = status == MissionStatus::kCompleted;
  m.mission_time_s = 1248.04;
  m.coverage_fraction = 0.9312;
  m.mean_delta_px_per_m = 301.26;
  m.planned_delta_px_per_m = 344.5;
  m.started_at = storage::Timestamp(std::chrono::microseconds(
      1765670400000000LL + id * 1000000LL));  // 2025-12-14 00:00:0N
  m.wall_time_s = 61.5;
  m.study = "paper";
  m.run_index = 1;
  return m;
}

// The whitespace-separated fields of the line of `text` starting (after
// its padding) with `first`.
std::vector<std::string> Fields(const std::string& text,
                                const std::string& first) {
  for (absl::string_view line : absl::StrSplit(text, '\n')) {
    std::vector<std::string> f =
        absl::StrSplit(line, ' ', absl::SkipWhitespace());
    if (!f.empty() && f[0] == first) return f;
  }
  return {};
}

TEST(MissionsList, RowsShowStatusAndSafety) {
  storage::MissionPage page;
  page.total = 7;
  page.missions = {Row(12, MissionStatus::kIncompleteCoverage),
                   Row(11, MissionStatus::kCompleted)};
  page.missions[0].agents_done_at_s = 1248.04;
  page.missions[0].collisions = 3;
  page.missions[0].collision_s = 4.26;
  page.missions[0].separation_violations = 5;
  page.missions[0].object_distance_violations = 9;
  const std::string out = FormatMissionList(page, 0);
  const std::vector<std::string> header = Fields(out, "ID");
  EXPECT_EQ(header,
            (std::vector<std::string>{
                "ID",  "STARTED", "(UTC)",  "SCENARIO", "VAR", "K",
                "M",   "SEED",    "STATUS", "TIME",     "s",   "COVERAGE",
                "δ",   "px/m",    "COLL",   "COLL",     "s",   "SEP",
                "OBJ", "WALL",    "s",      "STUDY"}))
      << out;
  EXPECT_EQ(Fields(out, "12"),
            (std::vector<std::string>{
                "12",         "2025-12-14", "00:00:12",
                "scenario-b", "SB",         "2",
                "6",          "77",         "incomplete_coverage",
                "1248.0",     "93.1",       "%",
                "301.3",      "3",          "4.3",
                "5",          "9",          "61.5",
                "paper",      "#1"}))
      << out;
  EXPECT_EQ(
      Fields(out, "11"),
      (std::vector<std::string>{
          "11",  "2025-12-14", "00:00:11", "scenario-b", "SB",    "2",     "6",
          "77",  "completed",  "1248.0",   "93.1",       "%",     "301.3", "0",
          "0.0", "0",          "0",        "61.5",       "paper", "#1"}))
      << out;
  EXPECT_TRUE(absl::StrContains(
      out, "2 of 7 matching missions (from #1, newest first)\n"))
      << out;
  EXPECT_TRUE(absl::StrContains(out,
                                "OBJ: drones closer than 3 m to a "
                                "building or obstacle"))
      << out;

  storage::MissionPage none;
  EXPECT_EQ(FormatMissionList(none, 0), "no missions match\n");
  none.total = 3;
  EXPECT_EQ(FormatMissionList(none, 50),
            "no missions on this page (3 match)\n");
}

TEST(MissionsList, JsonRowsCarryTheNewFields) {
  storage::MissionPage page;
  page.total = 1;
  page.missions = {Row(4, MissionStatus::kIncompleteCoverage)};
  page.missions[0].agents_done_at_s = 900.5;
  page.missions[0].collision_s = 0.75;
  page.missions[0].object_distance_violations = 2;
  const nlohmann::json j = MissionListJson(page, 0);
  EXPECT_EQ(j["total"], 1);
  EXPECT_EQ(j["offset"], 0);
  ASSERT_EQ(j["missions"].size(), 1u);
  const nlohmann::json& row = j["missions"][0];
  EXPECT_EQ(row["status"], "incomplete_coverage");
  EXPECT_EQ(row["completed"], false);
  EXPECT_EQ(row["collisions"], 0);
  EXPECT_EQ(row["collision_s"], 0.75);
  EXPECT_EQ(row["separation_violations"], 0);
  EXPECT_EQ(row["object_distance_violations"], 2);
  EXPECT_EQ(row["planned_delta_px_per_m"], 344.5);
  EXPECT_EQ(row["mean_delta_px_per_m"], 301.26);
  EXPECT_EQ(row["agents_done_at_s"], 900.5);
  page.missions[0].agents_done_at_s.reset();
  page.missions[0].planned_delta_px_per_m.reset();
  const nlohmann::json unset = MissionListJson(page, 0)["missions"][0];
  EXPECT_TRUE(unset["agents_done_at_s"].is_null());
  EXPECT_TRUE(unset["planned_delta_px_per_m"].is_null());
}

TEST(MissionsShow, FieldsShowTheEndTheResolutionsAndSafety) {
  storage::MissionRecord r = storage::testing::MakeSampleMission(6);
  ASSERT_EQ(r.status, MissionStatus::kIncompleteCoverage);
  r.id = 31;
  r.agents_done_at_s = 517.45;
  r.mean_delta_px_per_m = 287.34;
  r.planned_delta_px_per_m = 401.12;
  r.collisions = 4;
  r.collision_s = 2.06;
  r.separation_violations = 1;
  r.object_distance_violations = 11;
  const std::string out = FormatMission(r);
  for (const char* line :
       {"  status        incomplete_coverage (the agents reported done; the "
        "truth says not everything is covered)\n",
        "  agents done   517.5 s (simulated)\n",
        "  mean δ        287.3 px/m (achieved on the true surfaces)\n",
        "  planned δ     401.1 px/m (mean over the captured groups)\n",
        "  safety        4 collisions (2.1 s in contact), 1 separation "
        "violation (drones < 3 m apart), 11 object-distance violations (drone "
        "< 3 m from a building or obstacle)\n"}) {
    EXPECT_TRUE(absl::StrContains(out, line)) << line << "\nin:\n" << out;
  }

  // A time-limit mission has no done time; an old record no planned δ.
  r.status = MissionStatus::kTimeLimit;
  r.agents_done_at_s.reset();
  r.planned_delta_px_per_m.reset();
  r.collisions = 1;
  r.collision_s = 0;
  r.object_distance_violations = 0;
  const std::string other = FormatMission(r);
  EXPECT_TRUE(absl::StrContains(other, "  status        time_limit\n"))
      << other;
  EXPECT_TRUE(absl::StrContains(
      other, "  agents done   - (the mission ended otherwise)\n"))
      << other;
  EXPECT_TRUE(absl::StrContains(
      other, "  planned δ     - (nothing captured, or not recorded)\n"))
      << other;
  EXPECT_TRUE(absl::StrContains(
      other,
      "1 collision (0.0 s in contact), 1 separation violation (drones "
      "< 3 m apart), 0 object-distance violations"))
      << other;
}

}  // namespace
}  // namespace simcov::cli
