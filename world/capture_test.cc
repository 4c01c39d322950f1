#include "world/capture.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "world/scenario.h"

namespace simcov::world {
namespace {

constexpr double kF = 1662.8;  // focal length, pixels

// The west wall of a 10 x 40 x 20 m box is the plane x = 25 (wall index 3),
// facing -x. A k = 2 constellation at distance y_hat = 10 m with baseline
// 4 m sees 11.55 m x 6.5 m each; they share y in [-3.77, 3.77] and z in
// [6.75, 13.25], so the partition below is inside both images with 65 %
// overlap, at delta = f / y_hat = 166.3 px/m.
class CaptureTest : public ::testing::Test {
 protected:
  // `obstacle`: footprint centre and edge of a 20 m tall square obstacle.
  void Build(std::optional<std::pair<geo::Vec2, double>> obstacle = {}) {
    spec_.source = "test";
    spec_.objects.clear();
    spec_.obstacles.clear();
    ObjectSpec box;
    box.id = "box";
    box.footprint = geo::BoxFootprint({30, 0}, {10, 40}, 0);
    box.height_m = 20;
    spec_.objects.push_back(box);
    if (obstacle) {
      ObjectSpec pole;
      pole.footprint = geo::BoxFootprint(
          obstacle->first, {obstacle->second, obstacle->second}, 0);
      pole.height_m = 20;
      spec_.obstacles.push_back(pole);
    }
    scene_ = std::make_unique<SceneModel>(spec_);
    caster_ = std::make_unique<RayCaster>(scene_.get());
    coverage_ = std::make_unique<CoverageMap>(*scene_, config_.cell_size_m);
    validator_ = std::make_unique<CaptureValidator>(caster_.get(),
                                                    coverage_.get(), config_);
  }
  void SetUp() override { Build(); }

  // A partition on the plane x = `x` (the wall is x = 25).
  static CaptureRequest Request(double half_width = 3.5, double delta = 160,
                                double x = 25) {
    CaptureRequest r;
    r.group_id = "box/wall-3/p0";
    r.partition = {geo::Vec3(x, half_width, 7), geo::Vec3(x, -half_width, 7),
                   geo::Vec3(x, -half_width, 13), geo::Vec3(x, half_width, 13)};
    r.delta_px_per_m = delta;
    r.k = 2;
    return r;
  }
  static std::vector<CaptureMember> Pair(double distance, double baseline,
                                         const CaptureRequest& r) {
    return {{1, CameraPose{{25 - distance, -baseline / 2, 10}, 0, 0}, r},
            {2, CameraPose{{25 - distance, baseline / 2, 10}, 0, 0}, r}};
  }
  // The members' own bodies, as the simulation passes them.
  static std::vector<Sphere> Bodies(const std::vector<CaptureMember>& m) {
    std::vector<Sphere> out;
    for (const CaptureMember& c : m) {
      out.push_back({c.pose.position, 0.5, c.drone_id});
    }
    return out;
  }
  GroupResult Evaluate(const std::vector<CaptureMember>& members,
                       int64_t tick = 1, std::vector<Sphere> extra = {}) {
    std::vector<Sphere> drones = Bodies(members);
    drones.insert(drones.end(), extra.begin(), extra.end());
    return validator_->Evaluate(members, members[0].request.k, drones, tick);
  }
  // Whether the cell of the west wall under (25, y, z) is covered.
  bool WestCovered(double y, double z) const {
    RayHit h;
    h.t = 1;
    h.shape = 0;
    h.wall = 3;
    return coverage_->IsCovered(h, geo::Vec3(25, y, z));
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
  const GroupResult r = Evaluate(Pair(10, 4, Request()), 5);
  ASSERT_EQ(r.outcome, CaptureOutcome::kValid) << r.reason;
  EXPECT_EQ(r.tick, 5);
  EXPECT_EQ(r.drone_ids, (std::vector<int>{1, 2}));
  // A fronto-parallel wall: f / y_hat at every point.
  EXPECT_NEAR(r.achieved_delta_px_per_m, kF / 10, 1e-6);
  EXPECT_EQ(r.planned_delta_px_per_m, 160);
  // Measured on the true wall with a 96-column ray grid.
  EXPECT_NEAR(r.min_overlap_fraction, (11.547 - 4) / 11.547, 0.02);
  // The 7 m x 6 m partition, in 0.5 m cells: 42 m^2 plus at most a cell row
  // and column where it is not aligned with the grid.
  EXPECT_GE(r.newly_covered_m2, 42 - 1e-9);
  EXPECT_LE(r.newly_covered_m2, 8 * 7 * 1.0);
  EXPECT_EQ(r.covered_m2, r.newly_covered_m2);
  const SurfaceGrid* west = nullptr;
  for (const SurfaceGrid& g : coverage_->surfaces()) {
    if (!g.roof && g.wall == 3) west = &g;
    if (g.roof || g.wall != 3) {
      EXPECT_EQ(g.covered_cells, 0);
    }
  }
  ASSERT_NE(west, nullptr);
  EXPECT_NEAR(west->CoveredFraction(), r.newly_covered_m2 / (40 * 20), 1e-9);
  EXPECT_NEAR(coverage_->CoveredAreaM2(), r.newly_covered_m2, 1e-9);
  EXPECT_NEAR(coverage_->MeanDeltaPxPerM(), kF / 10, 1e-3);
  // The same group again covers nothing new, and is still valid.
  const GroupResult again = Evaluate(Pair(10, 4, Request()), 6);
  EXPECT_EQ(again.outcome, CaptureOutcome::kValid);
  EXPECT_EQ(again.newly_covered_m2, 0);
  EXPECT_NEAR(again.covered_m2, r.covered_m2, 1e-9);
}

TEST_F(CaptureTest, AFloatingPartitionMarksNothing) {
  // The pair 15 m from the wall, the partition 5 m in front of it: the
  // rays through it meet the wall 5 m behind, beyond the 1 m tolerance.
  std::vector<CaptureMember> floating = Pair(15, 4, Request(3.5, 100, 20));
  GroupResult r = Evaluate(floating);
  EXPECT_EQ(r.outcome, CaptureOutcome::kNoSurface) << r.reason;
  EXPECT_NE(r.reason.find("within 1.00 m of the partition"), std::string::npos)
      << r.reason;
  EXPECT_EQ(r.achieved_delta_px_per_m, 0);
  EXPECT_EQ(r.covered_m2, 0);
  EXPECT_EQ(Covered(), 0);
  EXPECT_EQ(coverage_->MeanDeltaPxPerM(), 0);
  // 1.5 m in front: still beyond the tolerance.
  r = Evaluate(Pair(15, 4, Request(3.5, 100, 23.5)));
  EXPECT_EQ(r.outcome, CaptureOutcome::kNoSurface) << r.reason;
  EXPECT_EQ(Covered(), 0);
  // 0.8 m in front (an observation error within the tolerance) counts.
  r = Evaluate(Pair(15, 4, Request(3.5, 100, 24.2)));
  EXPECT_EQ(r.outcome, CaptureOutcome::kValid) << r.reason;
  EXPECT_GT(Covered(), 0);
  // The same group with its partition on the wall covers it, at f / 15.
  r = Evaluate(Pair(15, 4, Request(3.5, 100, 25)));
  ASSERT_EQ(r.outcome, CaptureOutcome::kValid) << r.reason;
  EXPECT_GE(r.covered_m2, 42 - 1e-9);
  EXPECT_NEAR(r.achieved_delta_px_per_m, kF / 15, 1e-6);
  EXPECT_NEAR(coverage_->MeanDeltaPxPerM(), kF / 15, 1e-3);
}

TEST_F(CaptureTest, RejectsTooClose) {
  const GroupResult r = Evaluate(Pair(2.5, 1, Request(0.5)));
  EXPECT_EQ(r.outcome, CaptureOutcome::kTooClose) << r.reason;
  EXPECT_NE(r.reason.find("drone 1 is 2.5"), std::string::npos) << r.reason;
  EXPECT_EQ(Covered(), 0);
}

TEST_F(CaptureTest, PointsHiddenByAnObstacleAreNotCovered) {
  // A 0.5 m pole at (22, -1.5) stands between drone 1 and the wall.
  Build(std::pair{geo::Vec2(22, -1.5), 0.5});
  const GroupResult r = Evaluate(Pair(10, 4, Request()));
  ASSERT_EQ(r.outcome, CaptureOutcome::kValid) << r.reason;
  EXPECT_LT(r.covered_m2, 42 - 2);
  // Drone 1 at (15, -2, 10) sees the wall at (25, -1.3, 10) through the
  // pole; both see (25, 0.5, 10) and (25, 3, 10) beside it.
  EXPECT_FALSE(WestCovered(-1.3, 10));
  EXPECT_TRUE(WestCovered(0.5, 10));
  EXPECT_TRUE(WestCovered(3, 10));
}

TEST_F(CaptureTest, RejectsAGroupWhoseLeadSeesNothing) {
  // A box right in front of drone 1 hides the whole partition from it.
  Build(std::pair{geo::Vec2(16.5, -1.7), 1.5});
  const GroupResult r = Evaluate(Pair(10, 4, Request()));
  EXPECT_EQ(r.outcome, CaptureOutcome::kOccluded) << r.reason;
  EXPECT_NE(r.reason.find("hidden (first from drone 1)"), std::string::npos)
      << r.reason;
  EXPECT_EQ(Covered(), 0);
}

TEST_F(CaptureTest, DronesOccludeEveryCamera) {
  // Drone 3's body between drone 1 (the lead) and the wall, drone 4's
  // between drone 2 and the wall.
  const std::vector<Sphere> others = {{{20, -1.5, 10}, 0.5, 3},
                                      {{20, 1.5, 11}, 0.5, 4}};
  const GroupResult r = Evaluate(Pair(10, 4, Request()), 1, others);
  ASSERT_EQ(r.outcome, CaptureOutcome::kValid) << r.reason;
  // Behind drone 3 as seen from drone 1: the lead's own rays.
  EXPECT_FALSE(WestCovered(-1, 10));
  // Behind drone 4 as seen from drone 2.
  EXPECT_FALSE(WestCovered(1, 12));
  EXPECT_TRUE(WestCovered(-3, 8));
  EXPECT_TRUE(WestCovered(3, 8));
  // The members' own bodies hide nothing from themselves.
  Build();
  EXPECT_GE(Evaluate(Pair(10, 4, Request())).covered_m2, 42 - 1e-9);
}

TEST_F(CaptureTest, PointsOutsideAnImageAreNotCovered) {
  // A partition wider than what both cameras share: what they share counts.
  GroupResult r = Evaluate(Pair(10, 4, Request(6)));
  ASSERT_EQ(r.outcome, CaptureOutcome::kValid) << r.reason;
  EXPECT_TRUE(WestCovered(0, 10));
  EXPECT_TRUE(WestCovered(-3.5, 10));
  EXPECT_FALSE(WestCovered(5, 10));
  EXPECT_FALSE(WestCovered(-5, 10));
  // A single camera turned away from its partition.
  Build();
  CaptureRequest one = Request();
  one.k = 1;
  r = Evaluate({{1, CameraPose{{15, 0, 10}, 1.2, 0}, one}});
  EXPECT_EQ(r.outcome, CaptureOutcome::kOffTarget) << r.reason;
  EXPECT_EQ(r.reason,
            "none of the 672 true points of the partition lies in drone 1's "
            "image");
  // One of a pair turned away.
  std::vector<CaptureMember> turned = Pair(10, 4, Request());
  turned[1].pose.yaw = 0.8;
  r = Evaluate(turned);
  EXPECT_EQ(r.outcome, CaptureOutcome::kOffTarget) << r.reason;
  EXPECT_NE(r.reason.find("drone 2's image"), std::string::npos) << r.reason;
  EXPECT_EQ(Covered(), 0);
}

TEST_F(CaptureTest, RejectsTooLittleOverlap) {
  // Baseline 8 m: each footprint 11.55 m wide, 31 % shared.
  const GroupResult r = Evaluate(Pair(10, 8, Request(1.5)));
  EXPECT_EQ(r.outcome, CaptureOutcome::kLowOverlap) << r.reason;
  EXPECT_NEAR(r.min_overlap_fraction, (11.547 - 8) / 11.547, 0.02);
  EXPECT_EQ(r.object_index, 0);
  EXPECT_EQ(Covered(), 0);
}

TEST_F(CaptureTest, OverlapIsMeasuredOnTheTrueSurface) {
  // The pair 10 m from the wall, with its partition planned as if the wall
  // were at 8 m: on the planned plane the footprints (9.24 m, 4 m apart)
  // share 57 %, on the true wall 65 %.
  const std::vector<CaptureMember> pair = Pair(10, 4, Request(3.5, 100, 24.5));
  const double ov = validator_->TrueOverlap(pair[0], pair[1], 0, Bodies(pair));
  EXPECT_NEAR(ov, (11.547 - 4) / 11.547, 0.02);
  // At the end of the wall (y = 20): drone 1 sees 9.77 m of it, drone 2
  // 5.77 m, all of which drone 1 sees too.
  std::vector<CaptureMember> edge = Pair(10, 4, Request());
  for (CaptureMember& m : edge) m.pose.position.y() += 20 - 2;
  EXPECT_NEAR(validator_->TrueOverlap(edge[0], edge[1], 0, Bodies(edge)),
              5.774 / 9.774, 0.02);
}

// The overlap of a group's images is measured on the faces it captures:
// at the inner corner of an L-shaped block, the cameras of a pair facing
// the inner wall also see the other wing's wall, in different parts; what
// they share of it is not what they share of the wall they capture.
TEST(CaptureOverlapTest, OnlyTheCapturedFacesCount) {
  ScenarioSpec spec;
  spec.source = "test";
  ObjectSpec l;
  l.id = "l";
  l.footprint = {{0, 0}, {30, 0}, {30, 15}, {15, 15}, {15, 35}, {0, 35}};
  l.height_m = 20;
  spec.objects.push_back(l);
  SceneModel scene(spec);
  RayCaster caster(&scene);
  WorldConfig config;
  CoverageMap coverage(scene, config.cell_size_m);
  CaptureValidator validator(&caster, &coverage, config);
  CaptureRequest r;
  r.group_id = "l/inner";
  r.partition = {geo::Vec3(15, 22, 7), geo::Vec3(15, 16, 7),
                 geo::Vec3(15, 16, 13), geo::Vec3(15, 22, 13)};
  r.delta_px_per_m = 130;
  r.k = 2;
  // Facing -x, 12 m from the inner wall (edge 3, x = 15), 4 m apart:
  // drone 1, 2 m from the other wing's wall (edge 2, y = 15), sees most of
  // that wall; drone 2 only its far end.
  const std::vector<CaptureMember> pair = {
      {1, CameraPose{{27, 17, 10}, M_PI, 0}, r},
      {2, CameraPose{{27, 21, 10}, M_PI, 0}, r}};
  const std::vector<Sphere> bodies = {{pair[0].pose.position, 0.5, 1},
                                      {pair[1].pose.position, 0.5, 2}};
  const std::set<CaptureValidator::Face> inner = {{3, false}};
  const double object_wide = validator.TrueOverlap(pair[0], pair[1], 0, bodies);
  const double on_face =
      validator.TrueOverlap(pair[0], pair[1], 0, bodies, &inner);
  // On the inner wall drone 1 sees y in [15, 23.93] (the wall ends at the
  // wing), drone 2 [15, 27.93]: they share 8.93 of 12.93 m.
  EXPECT_NEAR(on_face, 8.928 / 12.928, 0.02);
  EXPECT_NE(on_face, object_wide);
  // On the wing's wall drone 2 sees only the far end of what drone 1 sees.
  const std::set<CaptureValidator::Face> wing = {{2, false}};
  EXPECT_LT(validator.TrueOverlap(pair[0], pair[1], 0, bodies, &wing), 0.4);
  const std::set<CaptureValidator::Face> none;
  EXPECT_EQ(validator.TrueOverlap(pair[0], pair[1], 0, bodies, &none), 0);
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
  GroupResult g = Evaluate(three);
  ASSERT_EQ(g.outcome, CaptureOutcome::kValid) << g.reason;
  EXPECT_NEAR(g.min_overlap_fraction, (11.547 - 5) / 11.547, 0.02);
  // A neighbouring pair 6 m apart shares 48 %: refused, naming that pair.
  r.partition = {geo::Vec3(25, -0.5, 9), geo::Vec3(25, -2.5, 9),
                 geo::Vec3(25, -2.5, 11), geo::Vec3(25, -0.5, 11)};
  three = {{1, CameraPose{{15, -6, 10}, 0, 0}, r},
           {2, CameraPose{{15, 0, 10}, 0, 0}, r},
           {3, CameraPose{{15, 3, 10}, 0, 0}, r}};
  g = Evaluate(three, 2);
  EXPECT_EQ(g.outcome, CaptureOutcome::kLowOverlap) << g.reason;
  EXPECT_NE(g.reason.find("drones 1 and 2"), std::string::npos) << g.reason;
  EXPECT_NEAR(g.min_overlap_fraction, (11.547 - 6) / 11.547, 0.02);
}

TEST_F(CaptureTest, RejectsLowResolution) {
  const GroupResult r = Evaluate(Pair(10, 4, Request(3.5, 200)));
  EXPECT_EQ(r.outcome, CaptureOutcome::kLowResolution) << r.reason;
  EXPECT_NE(r.reason.find("below the planned 200.0 px/m"), std::string::npos)
      << r.reason;
  EXPECT_EQ(Covered(), 0);
}

TEST_F(CaptureTest, RejectsIncompleteAndInconsistentGroups) {
  // k - 1 = 1 drone of a k = 2 group.
  std::vector<CaptureMember> one = Pair(10, 4, Request());
  one.pop_back();
  GroupResult r = Evaluate(one, 3);
  EXPECT_EQ(r.outcome, CaptureOutcome::kIncompleteGroup);
  EXPECT_EQ(r.reason, "got 1 of k = 2 captures at tick 3");
  std::vector<CaptureMember> disagree = Pair(10, 4, Request());
  disagree[1].request.delta_px_per_m = 150;
  r = Evaluate(disagree, 3);
  EXPECT_EQ(r.outcome, CaptureOutcome::kInconsistent);
  // A group of the mission's k = 2 that claims k = 1, with one member.
  CaptureRequest single = Request();
  single.k = 1;
  r = validator_->Evaluate({{1, CameraPose{{15, 0, 10}, 0, 0}, single}}, 2, {},
                           4);
  EXPECT_EQ(r.outcome, CaptureOutcome::kInconsistent);
  EXPECT_EQ(r.reason, "capture.k = 1 but the mission's k is 2");
  // Three captures for k = 2.
  std::vector<CaptureMember> three = Pair(10, 4, Request());
  three.push_back({3, CameraPose{{15, 0, 10}, 0, 0}, Request()});
  EXPECT_EQ(Evaluate(three).outcome, CaptureOutcome::kInconsistent);
  EXPECT_EQ(Covered(), 0);
}

TEST_F(CaptureTest, RejectsPartitionInFrontOfNothing) {
  CaptureRequest r = Request();
  for (geo::Vec3& c : r.partition) c.y() += 60;  // beside the box: no wall
  std::vector<CaptureMember> m = Pair(10, 4, r);
  for (CaptureMember& c : m) c.pose.position.y() += 60;
  EXPECT_EQ(Evaluate(m).outcome, CaptureOutcome::kNoSurface);
}

TEST_F(CaptureTest, DeltaOnTheTruthAccountsForIncidence) {
  // One camera 10 m in front of the wall, looking straight at it: f / d.
  CaptureRequest r;
  r.group_id = "straight";
  r.k = 1;
  r.delta_px_per_m = 100;
  r.partition = {geo::Vec3(25, 0.25, 9.75), geo::Vec3(25, -0.25, 9.75),
                 geo::Vec3(25, -0.25, 10.25), geo::Vec3(25, 0.25, 10.25)};
  GroupResult g = Evaluate({{1, CameraPose{{15, 0, 10}, 0, 0}, r}});
  ASSERT_EQ(g.outcome, CaptureOutcome::kValid) << g.reason;
  EXPECT_NEAR(g.achieved_delta_px_per_m, kF / 10, 0.002 * kF / 10);
  // The same distance along the axis at 45 degrees incidence:
  // f / d sqrt(cos 45).
  Build();
  r.group_id = "oblique";
  r.partition = {geo::Vec3(25, 5.25, 9.75), geo::Vec3(25, 4.75, 9.75),
                 geo::Vec3(25, 4.75, 10.25), geo::Vec3(25, 5.25, 10.25)};
  const double d = 10;
  const geo::Vec3 eye(25 - d * std::cos(M_PI / 4), 5 - d * std::sin(M_PI / 4),
                      10);
  g = Evaluate({{1, CameraPose{eye, M_PI / 4, 0}, r}});
  ASSERT_EQ(g.outcome, CaptureOutcome::kValid) << g.reason;
  const double expected = kF / d * std::sqrt(std::cos(M_PI / 4));
  EXPECT_NEAR(g.achieved_delta_px_per_m, expected, 0.01 * expected);
  EXPECT_LT(g.achieved_delta_px_per_m, 0.85 * kF / d);
  EXPECT_NEAR(coverage_->MeanDeltaPxPerM(), g.achieved_delta_px_per_m, 1e-3);
}

TEST(TrueDensityTest, FrontoParallelAndOblique) {
  const CameraPose straight{{0, 0, 0}, 0, 0};
  const geo::Vec3 wall_normal(-1, 0, 0);
  // f / z on the axis and anywhere else on a fronto-parallel wall.
  EXPECT_NEAR(TrueDensityPxPerM(straight, kF, {8, 0, 0}, wall_normal), kF / 8,
              1e-9);
  EXPECT_NEAR(TrueDensityPxPerM(straight, kF, {8, 3, -2}, wall_normal), kF / 8,
              1e-9);
  // 45 degrees between the ray and the normal, on the axis.
  const geo::Vec3 tilted(-std::sqrt(0.5), -std::sqrt(0.5), 0);
  EXPECT_NEAR(TrueDensityPxPerM(straight, kF, {8, 0, 0}, tilted),
              kF / 8 * std::sqrt(std::sqrt(0.5)), 1e-9);
  // Edge-on and behind the camera: nothing.
  EXPECT_NEAR(TrueDensityPxPerM(straight, kF, {8, 0, 0}, {0, 1, 0}), 0, 1e-9);
  EXPECT_EQ(TrueDensityPxPerM(straight, kF, {-8, 0, 0}, wall_normal), 0);
}

TEST_F(CaptureTest, ThresholdOnTheSurfaceDensityIsStricterWhenOblique) {
  // At 45 degrees a plan of 150 px/m passes on f / z (166) but not on the
  // surface density (140).
  CaptureRequest r;
  r.group_id = "oblique";
  r.k = 1;
  r.delta_px_per_m = 150;
  r.partition = {geo::Vec3(25, 5.25, 9.75), geo::Vec3(25, 4.75, 9.75),
                 geo::Vec3(25, 4.75, 10.25), geo::Vec3(25, 5.25, 10.25)};
  const geo::Vec3 eye(25 - 10 * std::cos(M_PI / 4), 5 - 10 * std::sin(M_PI / 4),
                      10);
  const std::vector<CaptureMember> one = {{1, CameraPose{eye, M_PI / 4, 0}, r}};
  EXPECT_EQ(Evaluate(one).outcome, CaptureOutcome::kValid);
  config_.delta_check = DeltaCheck::kSurfaceDensity;
  Build();
  EXPECT_EQ(Evaluate(one).outcome, CaptureOutcome::kLowResolution);
}

TEST_F(CaptureTest, ACornerPartitionCoversBothWallsAtTheCorner) {
  // The south-west corner (25, -20): wall 3 ends there, wall 0 starts. The
  // chord runs from 4 m up wall 3 to 4 m along wall 0; one camera 10 m out
  // on the bisector.
  CaptureRequest r;
  r.group_id = "corner";
  r.k = 1;
  r.delta_px_per_m = 100;
  r.partition = {geo::Vec3(25, -16, 8), geo::Vec3(29, -20, 8),
                 geo::Vec3(29, -20, 12), geo::Vec3(25, -16, 12)};
  r.corner_vertex = geo::Vec3(25, -20, 10);
  const double d = 10 / std::sqrt(2.0);
  const std::vector<CaptureMember> one = {
      {1, CameraPose{{25 - d, -20 - d, 10}, M_PI / 4, 0}, r}};
  GroupResult g = Evaluate(one);
  ASSERT_EQ(g.outcome, CaptureOutcome::kValid) << g.reason;
  // Two 4 m x 4 m faces.
  EXPECT_GE(g.covered_m2, 0.95 * 32);
  EXPECT_LE(g.covered_m2, 32 + 2 * 4 * 1.0);
  RayHit south;
  south.t = 1;
  south.shape = 0;
  south.wall = 0;
  EXPECT_TRUE(WestCovered(-18, 10));
  EXPECT_TRUE(coverage_->IsCovered(south, {27, -20, 10}));
  // At 45 degrees incidence on both walls.
  EXPECT_LT(g.achieved_delta_px_per_m, 0.9 * kF / 10);
  // The chord alone (no vertex) lies inside the building: only the true
  // points within 1 m of it, near its side edges, count.
  Build();
  r.corner_vertex.reset();
  g = Evaluate({{1, one[0].pose, r}});
  EXPECT_LT(g.covered_m2, 0.5 * 32);
  EXPECT_FALSE(WestCovered(-19, 10));
}

TEST(PartitionSurfaceTest, DistanceToARectangleAndAFold) {
  CaptureRequest r;
  r.partition = {geo::Vec3(0, 0, 0), geo::Vec3(4, 0, 0), geo::Vec3(4, 0, 2),
                 geo::Vec3(0, 0, 2)};
  const PartitionSurface flat(r);
  EXPECT_FALSE(flat.folded());
  EXPECT_NEAR(flat.Distance({2, 3, 1}), 3, 1e-12);
  EXPECT_NEAR(flat.Distance({6, 0, 1}), 2, 1e-12);
  EXPECT_EQ(flat.Samples(0.25).size(), 16u * 8u);
  r.corner_vertex = geo::Vec3(2, -2, 1);  // folds away from +y
  const PartitionSurface fold(r);
  EXPECT_TRUE(fold.folded());
  EXPECT_NEAR(fold.Distance({1, -1, 1}), 0, 1e-12);
  EXPECT_NEAR(fold.Distance({3, -1, 0.5}), 0, 1e-12);
  EXPECT_NEAR(fold.Distance({2, 0, 1}), std::sqrt(2.0), 1e-12);
  for (const geo::Vec3& s : fold.Samples(0.25)) {
    EXPECT_NEAR(fold.Distance(s), 0, 1e-9);
  }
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
  bad = r;
  bad.corner_vertex = geo::Vec3(0, std::nan(""), 0);
  EXPECT_EQ(ValidateCaptureRequest(bad, 2).message(),
            "capture.corner_vertex must be finite");
}

}  // namespace
}  // namespace simcov::world
