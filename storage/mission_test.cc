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
        MissionStatus::kIncompleteCoverage, MissionStatus::kFailed,
        MissionStatus::kInterrupted}) {
    EXPECT_EQ(*ParseMissionStatus(MissionStatusName(s)), s);
  }
  EXPECT_EQ(MissionStatusName(MissionStatus::kIncompleteCoverage),
            "incomplete_coverage");
  const absl::Status status = ParseMissionStatus("incomplete").status();
  EXPECT_NE(status.message().find("unknown status 'incomplete' (known: "
                                  "completed, time_limit, incomplete_coverage, "
                                  "failed, interrupted)"),
            std::string::npos)
      << status;
  const absl::Status bad = ParseVariant("XY").status();
  EXPECT_EQ(bad.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(bad.message().find("'XY'"), std::string::npos) << bad;
  EXPECT_FALSE(ParseVariant("ad").ok());
}

TEST(MissionValidate, SampleMissionIsValid) {
  std::set<MissionStatus> statuses;
  for (uint64_t seed = 0; seed < 8; ++seed) {
    EXPECT_TRUE(Validate(MakeSampleMission(seed)).ok())
        << Validate(MakeSampleMission(seed));
    statuses.insert(MakeSampleMission(seed).status);
  }
  EXPECT_TRUE(statuses.count(MissionStatus::kIncompleteCoverage));
}

// The new fields' edge values are valid: unset optionals, zeros, and an
// incomplete-coverage end with its done time.
TEST(MissionValidate, NewFieldsAcceptTheirRange) {
  MissionRecord r = MakeSampleMission(2);
  r.planned_delta_px_per_m.reset();
  r.agents_done_at_s.reset();
  r.collision_s = 0;
  r.object_distance_violations = 0;
  EXPECT_TRUE(Validate(r).ok()) << Validate(r);
  r.status = MissionStatus::kIncompleteCoverage;
  r.completed = false;
  r.agents_done_at_s = 0;
  r.collisions = 3;
  r.collision_s = 12.5;
  r.object_distance_violations = 7;
  EXPECT_TRUE(Validate(r).ok()) << Validate(r);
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
      {"completed must be true exactly when status is 'completed', got "
       "completed=true with status 'incomplete_coverage'",
       [](MissionRecord& r) { r.status = MissionStatus::kIncompleteCoverage; }},
      {"planned_delta_px_per_m must be >= 0, got nan",
       [](MissionRecord& r) {
         r.planned_delta_px_per_m = std::numeric_limits<double>::quiet_NaN();
       }},
      {"agents_done_at_s must be >= 0, got -1",
       [](MissionRecord& r) { r.agents_done_at_s = -1; }},
      {"agents_done_at_s must be unset when the mission did not end by the "
       "agents' done reports, got 12.5 with status 'time_limit'",
       [](MissionRecord& r) {
         r.status = MissionStatus::kTimeLimit;
         r.completed = false;
         r.agents_done_at_s = 12.5;
       }},
      {"agents_done_at_s must be set with status 'incomplete_coverage'",
       [](MissionRecord& r) {
         r.status = MissionStatus::kIncompleteCoverage;
         r.completed = false;
         r.agents_done_at_s.reset();
       }},
      {"collision_s must be >= 0, got inf",
       [](MissionRecord& r) {
         r.collision_s = std::numeric_limits<double>::infinity();
       }},
      {"collision_s must be >= 0, got -0.5",
       [](MissionRecord& r) { r.collision_s = -0.5; }},
      {"collisions must be >= 0, got -3",
       [](MissionRecord& r) { r.collisions = -3; }},
      {"separation_violations must be >= 0, got -1",
       [](MissionRecord& r) { r.separation_violations = -1; }},
      {"object_distance_violations must be >= 0, got -2",
       [](MissionRecord& r) { r.object_distance_violations = -2; }},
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
