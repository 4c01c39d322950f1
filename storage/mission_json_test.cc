#include "storage/mission_json.h"

#include "gtest/gtest.h"
#include "storage/testing/sample_mission.h"

namespace simcov::storage {
namespace {

using ::nlohmann::json;
using ::simcov::storage::testing::MakeSampleMission;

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
  for (const char* key :
       {"scenario", "variant", "k", "drones", "seed", "completed",
        "mission_time_s", "coverage_fraction", "mean_delta_px_per_m", "objects",
        "drone_stats", "messages", "collisions", "separation_violations",
        "wall_time_s", "sim_speed_factor"}) {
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

TEST(MissionJson, UnsetValuesAreNull) {
  MissionRecord r = MakeSampleMission(3);
  r.mean_delta_px_per_m.reset();
  r.objects[0].covered_at_s.reset();
  const json j = ToJson(r);
  EXPECT_TRUE(j["id"].is_null());
  EXPECT_TRUE(j["study"].is_null());
  EXPECT_TRUE(j["mean_delta_px_per_m"].is_null());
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
