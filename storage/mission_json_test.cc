#include "storage/mission_json.h"

#include "gtest/gtest.h"
#include "storage/testing/sample_mission.h"

namespace simcov::storage {
namespace {

using ::nlohmann::json;
using ::simcov::storage::testing::MakeSampleMission;
using ::simcov::storage::testing::OldFormatMissionJson;

TEST(MissionJson, FullFormRoundTripsExactly) {
  for (uint64_t seed = 0; seed < 6; ++seed) {
    MissionRecord r = MakeSampleMission(seed);
    r.id = static_cast<int64_t>(seed) + 40;
    r.seed = 18446744073709551615ull - seed;  // the whole uint64 range
    if (seed % 2) {
      r.study = "paper-2020";
      r.run_index = static_cast<int>(seed);
    }
    // Through text, as a script or the spool sees it.
    const std::string text = ToJson(r, JsonDetail::kFull).dump();
    absl::StatusOr<MissionRecord> back = FromJson(json::parse(text));
    ASSERT_TRUE(back.ok()) << back.status();
    EXPECT_TRUE(*back == r) << "seed " << seed;
    EXPECT_EQ(ToJson(*back).dump(), text);
  }
}

TEST(MissionJson, SummaryHasTheRunJsonKeysAndNoTimelines) {
  const MissionRecord r = MakeSampleMission(4);
  const json j = ToJson(r, JsonDetail::kSummary);
  for (const char* key : {"scenario",
                          "variant",
                          "k",
                          "drones",
                          "seed",
                          "completed",
                          "mission_time_s",
                          "coverage_fraction",
                          "mean_delta_px_per_m",
                          "objects",
                          "drone_stats",
                          "messages",
                          "collisions",
                          "separation_violations",
                          "wall_time_s",
                          "sim_speed_factor",
                          "planned_delta_px_per_m",
                          "agents_done_at_s",
                          "collision_s",
                          "object_distance_violations"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  for (const char* key : {"role_intervals", "captures", "trajectories"}) {
    EXPECT_FALSE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["drones"], 8);
  EXPECT_EQ(j["drone_stats"].size(), 8u);
  for (const char* key :
       {"id", "detected_at_s", "ready_at_s", "covered_at_s"}) {
    EXPECT_TRUE(j["objects"][0].contains(key)) << key;
  }
  for (const char* key :
       {"id", "explore_s", "observe_s", "auction_s", "cover_s", "distance_m"}) {
    EXPECT_TRUE(j["drone_stats"][0].contains(key)) << key;
  }
  EXPECT_EQ(j["messages"]["sent"], r.messages.sent);
  EXPECT_EQ(j["messages"]["by_type"]["bid"]["dropped"],
            r.messages_by_type.at("bid").dropped);
  EXPECT_EQ(j["config"]["k"], 2);

  // The summary parses back to the record without its timelines.
  MissionRecord expected = r;
  expected.role_intervals.clear();
  expected.captures.clear();
  expected.trajectories.clear();
  absl::StatusOr<MissionRecord> back = FromJson(j);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_TRUE(*back == expected);
}

TEST(MissionJson, NewFieldsRoundTrip) {
  MissionRecord r = MakeSampleMission(6);
  ASSERT_EQ(r.status, MissionStatus::kIncompleteCoverage);
  r.planned_delta_px_per_m = 401.12345678901234;
  r.mean_delta_px_per_m = 287.30000000000001;
  r.agents_done_at_s = 517.45000000000005;
  r.collisions = 4;
  r.collision_s = 2.0999999999999996;
  r.separation_violations = 9;
  r.object_distance_violations = 11;
  const json j = ToJson(r);
  EXPECT_EQ(j["status"], "incomplete_coverage");
  EXPECT_EQ(j["planned_delta_px_per_m"], 401.12345678901234);
  EXPECT_EQ(j["agents_done_at_s"], 517.45000000000005);
  EXPECT_EQ(j["collision_s"], 2.0999999999999996);
  EXPECT_EQ(j["object_distance_violations"], 11);
  absl::StatusOr<MissionRecord> back = FromJson(json::parse(j.dump()));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_TRUE(*back == r);
  EXPECT_TRUE(Validate(*back).ok()) << Validate(*back);
}

// A record spooled or printed before the four later keys existed still
// loads, with their defaults, and is valid; written again it has them.
TEST(MissionJson, OldFormatWithoutTheNewKeysLoads) {
  const json old = json::parse(OldFormatMissionJson());
  for (const char* key : {"planned_delta_px_per_m", "agents_done_at_s",
                          "collision_s", "object_distance_violations"}) {
    ASSERT_FALSE(old.contains(key)) << key;
  }
  absl::StatusOr<MissionRecord> r = FromJson(old);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_TRUE(Validate(*r).ok()) << Validate(*r);
  EXPECT_EQ(r->uid, "3f0b6c1e-8d2a-4c55-9e7b-0a1d2c3e4f50");
  EXPECT_EQ(r->status, MissionStatus::kCompleted);
  EXPECT_EQ(r->mean_delta_px_per_m, 312.5);
  EXPECT_EQ(r->collisions, 1);
  EXPECT_EQ(r->separation_violations, 3);
  EXPECT_FALSE(r->planned_delta_px_per_m.has_value());
  EXPECT_FALSE(r->agents_done_at_s.has_value());
  EXPECT_EQ(r->collision_s, 0);
  EXPECT_EQ(r->object_distance_violations, 0);
  EXPECT_EQ(r->captures.size(), 1u);
  const json again = ToJson(*r);
  EXPECT_TRUE(again["planned_delta_px_per_m"].is_null());
  EXPECT_TRUE(again["agents_done_at_s"].is_null());
  EXPECT_EQ(again["collision_s"], 0);
  EXPECT_EQ(again["object_distance_violations"], 0);
  // Every old key is written back as it was.
  for (const auto& [key, value] : old.items()) {
    EXPECT_EQ(again[key], value) << key;
  }
}

TEST(MissionJson, UnsetValuesAreNull) {
  MissionRecord r = MakeSampleMission(3);
  r.mean_delta_px_per_m.reset();
  r.planned_delta_px_per_m.reset();
  r.agents_done_at_s.reset();
  r.objects[0].covered_at_s.reset();
  const json j = ToJson(r);
  EXPECT_TRUE(j["id"].is_null());
  EXPECT_TRUE(j["study"].is_null());
  EXPECT_TRUE(j["mean_delta_px_per_m"].is_null());
  EXPECT_TRUE(j["planned_delta_px_per_m"].is_null());
  EXPECT_TRUE(j["agents_done_at_s"].is_null());
  EXPECT_TRUE(j["objects"][0]["covered_at_s"].is_null());
  absl::StatusOr<MissionRecord> back = FromJson(j);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_TRUE(*back == r);
}

TEST(MissionJson, ErrorsNameTheKeyPath) {
  const json good = ToJson(MakeSampleMission(1));
  struct Case {
    const char* expected;
    void (*breaker)(json&);
  };
  const Case cases[] = {
      {"objects[1].covered_at_s must be a number or null, got \"soon\"",
       [](json& j) { j["objects"][1]["covered_at_s"] = "soon"; }},
      {"k is missing", [](json& j) { j.erase("k"); }},
      {"variant: unknown variant 'XX'", [](json& j) { j["variant"] = "XX"; }},
      {"seed must be an unsigned integer, got -1",
       [](json& j) { j["seed"] = -1; }},
      {"role_intervals[0].role: unknown role 'nap'",
       [](json& j) { j["role_intervals"][0]["role"] = "nap"; }},
      {"captures[0].partition_corners_m must be 4 points of 3 numbers",
       [](json& j) {
         j["captures"][0]["partition_corners_m"] = json::array();
       }},
      {"started_at: 'yesterday' is not an RFC 3339 timestamp",
       [](json& j) { j["started_at"] = "yesterday"; }},
      {"messages.by_type.bid.sent must be an integer",
       [](json& j) { j["messages"]["by_type"]["bid"]["sent"] = 1.5; }},
      {"status: unknown status 'done'", [](json& j) { j["status"] = "done"; }},
      {"planned_delta_px_per_m must be a number or null, got \"high\"",
       [](json& j) { j["planned_delta_px_per_m"] = "high"; }},
      {"agents_done_at_s must be a number or null, got true",
       [](json& j) { j["agents_done_at_s"] = true; }},
      {"collision_s must be a number, got null",
       [](json& j) { j["collision_s"] = nullptr; }},
      {"object_distance_violations must be an integer, got 2.5",
       [](json& j) { j["object_distance_violations"] = 2.5; }},
  };
  for (const Case& c : cases) {
    json j = good;
    c.breaker(j);
    const absl::Status s = FromJson(j).status();
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << c.expected;
    EXPECT_NE(s.message().find(c.expected), std::string::npos)
        << "want: " << c.expected << "\ngot:  " << s;
  }
}

TEST(MissionJson, TimestampsKeepMicroseconds) {
  const Timestamp t(std::chrono::microseconds(1765670400123456LL));
  EXPECT_EQ(FormatTimestamp(t), "2025-12-14T00:00:00.123456Z");
  EXPECT_EQ(*ParseTimestamp("2025-12-14T00:00:00.123456Z"), t);
  EXPECT_EQ(*ParseTimestamp("2025-12-14T01:00:00.123456+01:00"), t);
}

}  // namespace
}  // namespace simcov::storage
