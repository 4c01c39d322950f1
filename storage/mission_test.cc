#include "storage/mission.h"

#include <cmath>
#include <limits>
#include <set>

#include "gtest/gtest.h"
#include "storage/testing/sample_mission.h"

namespace simcov::storage {
namespace {

using ::simcov::storage::testing::MakeSampleMission;

TEST(MissionNames, EveryEnumValueParsesBack) {
  for (Variant v : {Variant::kAD, Variant::kOB, Variant::kSB, Variant::kFP}) {
    ASSERT_TRUE(ParseVariant(VariantName(v)).ok());
    EXPECT_EQ(*ParseVariant(VariantName(v)), v);
  }
  for (Role r :
       {Role::kExplore, Role::kObserve, Role::kAuction, Role::kCover}) {
    EXPECT_EQ(*ParseRole(RoleName(r)), r);
  }
  for (MissionStatus s :
       {MissionStatus::kCompleted, MissionStatus::kTimeLimit,
        MissionStatus::kFailed, MissionStatus::kInterrupted}) {
    EXPECT_EQ(*ParseMissionStatus(MissionStatusName(s)), s);
  }
  const absl::Status bad = ParseVariant("XY").status();
  EXPECT_EQ(bad.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(bad.message().find("'XY'"), std::string::npos) << bad;
  EXPECT_FALSE(ParseVariant("ad").ok());
}

TEST(MissionValidate, SampleMissionIsValid) {
  for (uint64_t seed = 0; seed < 8; ++seed) {
    EXPECT_TRUE(Validate(MakeSampleMission(seed)).ok())
        << Validate(MakeSampleMission(seed));
  }
}

// Each broken record must fail with a message naming the field and value.
TEST(MissionValidate, ErrorsNameFieldAndValue) {
  struct Case {
    const char* expected;
    void (*breaker)(MissionRecord&);
  };
  const Case cases[] = {
      {"uid must be a lowercase UUID, got 'nope'",
       [](MissionRecord& r) { r.uid = "nope"; }},
      {"k must be >= 1, got 0", [](MissionRecord& r) { r.k = 0; }},
      {"coverage_fraction must be in [0, 1], got 1.5",
       [](MissionRecord& r) { r.coverage_fraction = 1.5; }},
      {"mean_delta_px_per_m must be >= 0, got nan",
       [](MissionRecord& r) {
         r.mean_delta_px_per_m = std::numeric_limits<double>::quiet_NaN();
       }},
      {"objects[1].covered_at_s must be >= 0, got -2",
       [](MissionRecord& r) { r.objects[1].covered_at_s = -2; }},
      {"objects[0].id must not be empty",
       [](MissionRecord& r) { r.objects[0].id.clear(); }},
      {"objects[2].id 'block-1' appears twice",
       [](MissionRecord& r) { r.objects[2].id = "block-1"; }},
      {"captures[1].object_id must not be empty",
       [](MissionRecord& r) { r.captures[1].object_id.clear(); }},
      {"captures[4].object_id must not contain a NUL byte, got 'a\\x00z'",
       [](MissionRecord& r) {
         r.captures[4].object_id = std::string("a\0z", 3);
       }},
      {"drone_stats[0].id must be a drone id in 1..8, got 9",
       [](MissionRecord& r) { r.drone_stats[0].id = 9; }},
      {"role_intervals[3].end_s must be >= start_s",
       [](MissionRecord& r) {
         r.role_intervals[3].end_s = r.role_intervals[3].start_s - 1;
       }},
      {"captures[2].drone_ids[0] must be a drone id in 1..8, got 0",
       [](MissionRecord& r) { r.captures[2].drone_ids[0] = 0; }},
      {"trajectories[5].x_m must be finite, got inf",
       [](MissionRecord& r) {
         r.trajectories[5].x_m = std::numeric_limits<double>::infinity();
       }},
      {"config_json must be JSON text",
       [](MissionRecord& r) { r.config_json = "{broken"; }},
      {"completed must be true exactly when status is 'completed'",
       [](MissionRecord& r) { r.status = MissionStatus::kFailed; }},
  };
  for (const Case& c : cases) {
    MissionRecord r = MakeSampleMission(2);
    c.breaker(r);
    const absl::Status s = Validate(r);
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << c.expected;
    EXPECT_NE(s.message().find(c.expected), std::string::npos)
        << "want: " << c.expected << "\ngot:  " << s;
  }
}

TEST(MissionUuid, WellFormedAndDistinct) {
  std::set<std::string> seen;
  ::simcov::storage::testing::SampleShape shape;
  shape.timelines = false;
  MissionRecord r = MakeSampleMission(0, shape);
  for (int i = 0; i < 1000; ++i) {
    r.uid = NewUuid();
    ASSERT_TRUE(Validate(r).ok()) << r.uid;
    EXPECT_EQ(r.uid[14], '4');
    EXPECT_NE(std::string("89ab").find(r.uid[19]), std::string::npos);
    seen.insert(r.uid);
  }
  EXPECT_EQ(seen.size(), 1000u);
}

}  // namespace
}  // namespace simcov::storage
