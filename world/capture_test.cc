#include "world/capture.h"

#include <gtest/gtest.h>

#include "world/scenario.h"

namespace simcov::world {
namespace {

// The west wall of a 10 x 40 x 20 m box is the plane x = 25 (wall index 3),
// facing -x. A k = 2 constellation at distance y_hat = 10 m with baseline
// 4 m sees 11.55 m x 6.5 m each; they share y in [-3.77, 3.77] and z in
// [6.75, 13.25], so the partition below is inside both images with 65 %
// overlap, at delta = f / y_hat = 166.3 px/m.
class CaptureTest : public ::testing::Test {
 protected:
  void Build(bool with_pole) {
    spec_.source = "test";
    spec_.objects.clear();
    spec_.obstacles.clear();
    ObjectSpec box;
    box.id = "box";
    box.footprint = geo::BoxFootprint({30, 0}, {10, 40}, 0);
    box.height_m = 20;
    spec_.objects.push_back(box);
    if (with_pole) {
      ObjectSpec pole;
      pole.footprint = geo::BoxFootprint({20, -1.5}, {1, 1}, 0);
      pole.height_m = 20;
      spec_.obstacles.push_back(pole);
    }
    scene_ = std::make_unique<SceneModel>(spec_);
    caster_ = std::make_unique<RayCaster>(scene_.get());
    coverage_ = std::make_unique<CoverageMap>(*scene_, config_.cell_size_m);
    validator_ = std::make_unique<CaptureValidator>(caster_.get(),
                                                    coverage_.get(), config_);
  }
  void SetUp() override { Build(false); }

  static CaptureRequest Request(double half_width = 3.5, double delta = 160) {
    CaptureRequest r;
    r.group_id = "box/wall-3/p0";
    r.partition = {geo::Vec3(25, half_width, 7), geo::Vec3(25, -half_width, 7),
                   geo::Vec3(25, -half_width, 13),
                   geo::Vec3(25, half_width, 13)};
    r.delta_px_per_m = delta;
    r.k = 2;
    return r;
  }
  static std::vector<CaptureMember> Pair(double distance, double baseline,
                                         const CaptureRequest& r) {
    return {{1, CameraPose{{25 - distance, -baseline / 2, 10}, 0, 0}, r},
            {2, CameraPose{{25 - distance, baseline / 2, 10}, 0, 0}, r}};
  }
  double Covered() const { return coverage_->OverallFraction(); }

  WorldConfig config_;
  ScenarioSpec spec_;
  std::unique_ptr<SceneModel> scene_;
  std::unique_ptr<RayCaster> caster_;
  std::unique_ptr<CoverageMap> coverage_;
  std::unique_ptr<CaptureValidator> validator_;
};

TEST_F(CaptureTest, AcceptsAStereoPairInFrontOfAWall) {
  const GroupResult r = validator_->Evaluate(Pair(10, 4, Request()), 5);
  ASSERT_EQ(r.outcome, CaptureOutcome::kValid) << r.reason;
  EXPECT_EQ(r.tick, 5);
  EXPECT_EQ(r.drone_ids, (std::vector<int>{1, 2}));
  EXPECT_NEAR(r.achieved_delta_px_per_m, 1662.8 / 10, 1e-6);
  EXPECT_NEAR(r.min_overlap_fraction, (11.547 - 4) / 11.547, 0.01);
  // The 7 m x 6 m partition, in 0.5 m cells: 42 m^2 plus at most a cell row
  // and column where it is not aligned with the grid.
  EXPECT_GE(r.newly_covered_m2, 42 - 1e-9);
  EXPECT_LE(r.newly_covered_m2, 8 * 7 * 1.0);
  const SurfaceGrid* west = nullptr;
  for (const SurfaceGrid& g : coverage_->surfaces()) {
    if (!g.roof && g.wall == 3) west = &g;
    if (g.roof || g.wall != 3) {
      EXPECT_EQ(g.covered_cells, 0);
    }
  }
  ASSERT_NE(west, nullptr);
  EXPECT_NEAR(west->CoveredFraction(), r.newly_covered_m2 / (40 * 20), 1e-9);
  // The same group again covers nothing new.
  EXPECT_EQ(validator_->Evaluate(Pair(10, 4, Request()), 6).newly_covered_m2,
            0);
}

TEST_F(CaptureTest, RejectsTooClose) {
  const GroupResult r = validator_->Evaluate(Pair(2.5, 1, Request(0.5)), 1);
  EXPECT_EQ(r.outcome, CaptureOutcome::kTooClose) << r.reason;
  EXPECT_EQ(Covered(), 0);
}

TEST_F(CaptureTest, RejectsOccluded) {
  Build(/*with_pole=*/true);
  const GroupResult r = validator_->Evaluate(Pair(10, 4, Request()), 1);
  EXPECT_EQ(r.outcome, CaptureOutcome::kOccluded) << r.reason;
  EXPECT_NE(r.reason.find("drone 1"), std::string::npos) << r.reason;
  EXPECT_EQ(Covered(), 0);
}

TEST_F(CaptureTest, RejectsOffTarget) {
  // A partition wider than what both cameras share.
  GroupResult r = validator_->Evaluate(Pair(10, 4, Request(6)), 1);
  EXPECT_EQ(r.outcome, CaptureOutcome::kOffTarget) << r.reason;
  // Cameras turned away from the partition.
  std::vector<CaptureMember> turned = Pair(10, 4, Request());
  turned[1].pose.yaw = 0.8;
  r = validator_->Evaluate(turned, 1);
  EXPECT_EQ(r.outcome, CaptureOutcome::kOffTarget) << r.reason;
  EXPECT_EQ(Covered(), 0);
}

TEST_F(CaptureTest, RejectsTooLittleOverlap) {
  // Baseline 8 m: each footprint 11.55 m wide, 31 % shared.
  const GroupResult r = validator_->Evaluate(Pair(10, 8, Request(1.5)), 1);
  EXPECT_EQ(r.outcome, CaptureOutcome::kLowOverlap) << r.reason;
  EXPECT_NEAR(r.min_overlap_fraction, (11.547 - 8) / 11.547, 0.01);
  // Refused before any sample was cast, it still names its object.
  EXPECT_EQ(r.object_index, 0);
  EXPECT_EQ(Covered(), 0);
}

TEST_F(CaptureTest, ThreeViewsNeedOverlapOnlyBetweenNeighbours) {
  // k = 3 at 10 m, cameras 5 m apart: neighbours share 57 %, the outer two
  // only 13 %. Eq. 3 asks for overlap between neighbouring images, so the
  // group is valid (listed out of order on purpose).
  CaptureRequest r = Request(0.7);
  r.k = 3;
  std::vector<CaptureMember> three = {{2, CameraPose{{15, 0, 10}, 0, 0}, r},
                                      {1, CameraPose{{15, -5, 10}, 0, 0}, r},
                                      {3, CameraPose{{15, 5, 10}, 0, 0}, r}};
  GroupResult g = validator_->Evaluate(three, 1);
  ASSERT_EQ(g.outcome, CaptureOutcome::kValid) << g.reason;
  EXPECT_NEAR(g.min_overlap_fraction, (11.547 - 5) / 11.547, 0.01);
  // A neighbouring pair 6 m apart shares 48 %: refused, naming that pair.
  r.partition = {geo::Vec3(25, -0.5, 9), geo::Vec3(25, -2.5, 9),
                 geo::Vec3(25, -2.5, 11), geo::Vec3(25, -0.5, 11)};
  three = {{1, CameraPose{{15, -6, 10}, 0, 0}, r},
           {2, CameraPose{{15, 0, 10}, 0, 0}, r},
           {3, CameraPose{{15, 3, 10}, 0, 0}, r}};
  g = validator_->Evaluate(three, 2);
  EXPECT_EQ(g.outcome, CaptureOutcome::kLowOverlap) << g.reason;
  EXPECT_NE(g.reason.find("drones 1 and 2"), std::string::npos) << g.reason;
  EXPECT_NEAR(g.min_overlap_fraction, (11.547 - 6) / 11.547, 0.01);
}

TEST_F(CaptureTest, RejectsLowResolution) {
  const GroupResult r = validator_->Evaluate(Pair(10, 4, Request(3.5, 200)), 1);
  EXPECT_EQ(r.outcome, CaptureOutcome::kLowResolution) << r.reason;
  EXPECT_EQ(Covered(), 0);
}

TEST_F(CaptureTest, RejectsIncompleteAndInconsistentGroups) {
  std::vector<CaptureMember> one = Pair(10, 4, Request());
  one.pop_back();
  GroupResult r = validator_->Evaluate(one, 3);
  EXPECT_EQ(r.outcome, CaptureOutcome::kIncompleteGroup);
  EXPECT_EQ(r.reason, "got 1 of k = 2 captures at tick 3");
  std::vector<CaptureMember> disagree = Pair(10, 4, Request());
  disagree[1].request.delta_px_per_m = 150;
  r = validator_->Evaluate(disagree, 3);
  EXPECT_EQ(r.outcome, CaptureOutcome::kInconsistent);
  EXPECT_EQ(Covered(), 0);
}

TEST_F(CaptureTest, RejectsPartitionInFrontOfNothing) {
  CaptureRequest r = Request();
  for (geo::Vec3& c : r.partition) c.y() += 60;  // beside the box: no wall
  std::vector<CaptureMember> m = Pair(10, 4, r);
  for (CaptureMember& c : m) c.pose.position.y() += 60;
  EXPECT_EQ(validator_->Evaluate(m, 1).outcome, CaptureOutcome::kNoSurface);
}

TEST(CaptureRequestTest, ValidationNamesTheField) {
  CaptureRequest r;
  r.group_id = "g";
  r.k = 2;
  r.delta_px_per_m = 100;
  r.partition = {geo::Vec3(0, 0, 0), geo::Vec3(1, 0, 0), geo::Vec3(1, 0, 1),
                 geo::Vec3(0, 0, 1)};
  EXPECT_TRUE(ValidateCaptureRequest(r, 2).ok());
  EXPECT_EQ(ValidateCaptureRequest(r, 1).message(),
            "capture.k must be in [1, 1], got 2");
  CaptureRequest bad = r;
  bad.group_id.clear();
  EXPECT_EQ(ValidateCaptureRequest(bad, 2).message(),
            "capture.group_id must not be empty");
  bad = r;
  bad.delta_px_per_m = std::nan("");
  EXPECT_FALSE(ValidateCaptureRequest(bad, 2).ok());
  bad = r;
  bad.partition[2] = geo::Vec3(5, 5, 5);
  EXPECT_FALSE(ValidateCaptureRequest(bad, 2).ok());
}

}  // namespace
}  // namespace simcov::world
