// Pairing and paired figures of `simcov compare`, on synthetic missions.
#include "cli/study/compare.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace simcov::study {
namespace {

using storage::MissionSummary;
using storage::Variant;

MissionSummary M(int64_t id, Variant variant, int k, uint64_t seed,
                 bool completed, double time_s, int64_t collisions = 0) {
  MissionSummary m;
  m.id = id;
  m.scenario = "scenario-b";
  m.variant = variant;
  m.k = k;
  m.drones = 4;
  m.seed = seed;
  m.completed = completed;
  m.mission_time_s = time_s;
  m.collisions = collisions;
  m.collision_s = 0.75 * static_cast<double>(collisions);
  m.separation_violations = collisions * 2;
  m.object_distance_violations = collisions * 3 + 1;
  return m;
}

TEST(CompareTest, PairsBySeedAndCountsPerGroup) {
  const std::vector<MissionSummary> base = {
      M(1, Variant::kAD, 2, 11, true, 1000, 2),
      M(2, Variant::kAD, 2, 12, false, 2400, 1),
      M(3, Variant::kOB, 2, 11, true, 800),
      M(4, Variant::kOB, 3, 11, true, 900),  // no twin
  };
  const std::vector<MissionSummary> next = {
      M(10, Variant::kAD, 2, 11, true, 1100),
      M(11, Variant::kAD, 2, 12, true, 2000),
      M(12, Variant::kOB, 2, 11, true, 400, 1),
      M(13, Variant::kSB, 2, 11, true, 500),  // no twin
  };
  absl::StatusOr<Comparison> c = Compare("off", base, "on", next);
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->all.pairs, 3);
  EXPECT_EQ(c->unpaired_baseline, 1);
  EXPECT_EQ(c->unpaired_study, 1);
  EXPECT_EQ(c->all.completed_baseline, 2);
  EXPECT_EQ(c->all.completed_study, 3);
  EXPECT_EQ(c->all.with_collision_baseline, 2);
  EXPECT_EQ(c->all.with_collision_study, 1);
  EXPECT_EQ(c->all.collisions_baseline, 3);
  EXPECT_EQ(c->all.collisions_study, 1);
  EXPECT_EQ(c->all.separation_violations_baseline, 6);
  EXPECT_EQ(c->all.separation_violations_study, 2);
  // Contact time and object-distance violations of the three pairs.
  EXPECT_DOUBLE_EQ(c->all.collision_s_baseline, 2.25);
  EXPECT_DOUBLE_EQ(c->all.collision_s_study, 0.75);
  EXPECT_EQ(c->all.object_distance_violations_baseline, 12);  // 7 + 4 + 1
  EXPECT_EQ(c->all.object_distance_violations_study, 6);      // 1 + 1 + 4
  // Time ratios of pairs both completed only: 1.1 and 0.5.
  EXPECT_EQ(c->all.both_completed, 2);
  EXPECT_DOUBLE_EQ(c->all.time_ratio_mean, 0.8);
  EXPECT_DOUBLE_EQ(c->all.time_ratio_median, 0.8);
  EXPECT_DOUBLE_EQ(c->all.time_ratio_min, 0.5);
  EXPECT_DOUBLE_EQ(c->all.time_ratio_max, 1.1);
  // Groups in (scenario, k, variant) order.
  ASSERT_EQ(c->groups.size(), 2u);
  EXPECT_EQ(c->groups[0].label, "scenario-b k=2 AD");
  EXPECT_EQ(c->groups[0].pairs, 2);
  EXPECT_EQ(c->groups[0].both_completed, 1);
  EXPECT_DOUBLE_EQ(c->groups[0].time_ratio_median, 1.1);
  EXPECT_EQ(c->groups[1].label, "scenario-b k=2 OB");

  const std::string table = FormatComparison(*c);
  EXPECT_NE(table.find("on against off (baseline): 3 pairs"), std::string::npos)
      << table;
  EXPECT_NE(table.find("2 -> 3"), std::string::npos) << table;
  EXPECT_NE(table.find("CONTACT s"), std::string::npos) << table;
  EXPECT_NE(table.find("OBJ. VIOL."), std::string::npos) << table;
  EXPECT_NE(table.find("2.2 -> 0.8"), std::string::npos) << table;
  EXPECT_NE(table.find("12 -> 6"), std::string::npos) << table;
  const nlohmann::json j = nlohmann::json::parse(ComparisonJson(*c));
  EXPECT_EQ(j.at("all").at("pairs"), 3);
  EXPECT_EQ(j.at("all").at("missions_with_collision").at("study"), 1);
  EXPECT_DOUBLE_EQ(j.at("all").at("collision_s").at("baseline").get<double>(),
                   2.25);
  EXPECT_EQ(j.at("all").at("object_distance_violations").at("study"), 6);
  EXPECT_EQ(j.at("groups")[0].at("object_distance_violations").at("baseline"),
            11);  // AD pairs: 7 + 4
  EXPECT_DOUBLE_EQ(j.at("all").at("time_ratio").at("median").get<double>(),
                   0.8);
  EXPECT_EQ(j.at("groups").size(), 2u);
}

TEST(CompareTest, AmbiguousOrUnrelatedStudiesAreRefused) {
  const std::vector<MissionSummary> base = {
      M(1, Variant::kAD, 2, 11, true, 1000)};
  // Two missions of one cell and seed: which is the twin?
  absl::StatusOr<Comparison> twice =
      Compare("off", base, "on",
              {M(10, Variant::kAD, 2, 11, true, 900),
               M(11, Variant::kAD, 2, 11, true, 950)});
  EXPECT_EQ(twice.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(twice.status().message().find("missions 10 and 11"),
            std::string::npos)
      << twice.status();
  // Other seeds: nothing pairs up.
  absl::StatusOr<Comparison> none =
      Compare("off", base, "on", {M(10, Variant::kAD, 2, 99, true, 900)});
  EXPECT_EQ(none.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(none.status().message().find("--seeds-of off"), std::string::npos);
  // A completed pair with no ratio when the baseline did not complete.
  absl::StatusOr<Comparison> c =
      Compare("off", {M(1, Variant::kAD, 2, 11, false, 2400)}, "on",
              {M(10, Variant::kAD, 2, 11, true, 900)});
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->all.both_completed, 0);
  const nlohmann::json j = nlohmann::json::parse(ComparisonJson(*c));
  EXPECT_TRUE(j.at("all").at("time_ratio").is_null());
}

}  // namespace
}  // namespace simcov::study
