#include "services/constellation/core/planner.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <set>

#include "services/constellation/core/test_util.h"

namespace simcov::constellation {
namespace {

using geo::Vec2;
using geo::Vec3;

Plan MustPlan(const Request& r) {
  auto plan = ComputePlan(r);
  EXPECT_TRUE(plan.ok()) << plan.status();
  return plan.ok() ? *std::move(plan) : Plan{};
}

// Eq. (3) checked by projection, not by its inequalities: points of every
// piece lie in every image, and neighbouring images overlap by >= 50 %.
void ExpectConstellationsSeePartitions(const Request& r, const Plan& plan) {
  const geo::Camera& cam = r.options.camera;
  ASSERT_FALSE(plan.partitions.empty());
  for (const PartitionPlan& p : plan.partitions) {
    ASSERT_EQ(p.status, PartitionStatus::kFeasible)
        << p.geom.Id() << ": " << p.reason;
    ASSERT_EQ(p.viewpoints.size(), static_cast<size_t>(r.options.k));
    for (const Viewpoint& v : p.viewpoints) {
      for (const Piece& piece : p.geom.pieces) {
        for (int i = 0; i <= 6; ++i) {
          for (int j = 0; j <= 6; ++j) {
            const Vec3 q =
                piece.At(piece.len_u_m * i / 6, piece.len_v_m * j / 6);
            const Vec3 px = Project(cam, v.pose, q);
            EXPECT_GT(px.z(), 0) << p.geom.Id();
            EXPECT_LE(std::abs(px.x()), cam.width_px / 2 + 1e-6) << p.geom.Id();
            EXPECT_LE(std::abs(px.y()), cam.height_px / 2 + 1e-6)
                << p.geom.Id();
          }
        }
      }
    }
    // Overlap on the plane through the target, perpendicular to the axis.
    for (size_t c = 0; c + 1 < p.viewpoints.size(); ++c) {
      const CameraPose& a = p.viewpoints[c].pose;
      const CameraPose& b = p.viewpoints[c + 1].pose;
      const double span = 4 * cam.FootprintWidthM(plan.distance_m);
      int in_a = 0, in_b = 0, both = 0;
      for (int s = -2000; s <= 2000; ++s) {
        const Vec3 q = p.geom.target + span * s / 4000.0 * p.geom.right;
        const bool ia = std::abs(Project(cam, a, q).x()) <= cam.width_px / 2;
        const bool ib = std::abs(Project(cam, b, q).x()) <= cam.width_px / 2;
        in_a += ia;
        in_b += ib;
        both += ia && ib;
      }
      EXPECT_GE(both, r.options.min_overlap_fraction * std::max(in_a, in_b) - 2)
          << p.geom.Id();
    }
  }
}

TEST(PlannerTest, BoxConstellationsSatisfyEq3ForK1To3) {
  for (int k : {1, 2, 3}) {
    SCOPED_TRACE(k);
    const Request r = testing::BoxRequest({3, -2}, {20, 12}, 18, k);
    const Plan plan = MustPlan(r);
    EXPECT_EQ(plan.infeasible, 0);
    ExpectConstellationsSeePartitions(r, plan);
  }
}

TEST(PlannerTest, LargerRequiredOverlapIsMet) {
  for (int k : {2, 3}) {
    SCOPED_TRACE(k);
    Request r = testing::BoxRequest({3, -2}, {20, 12}, 18, k);
    r.options.min_overlap_fraction = 0.55;
    const Plan plan = MustPlan(r);
    EXPECT_EQ(plan.infeasible, 0);
    ExpectConstellationsSeePartitions(r, plan);
  }
}

TEST(PlannerTest, FixedDeltaLShapeSatisfiesEq3) {
  Request r;
  r.object.footprint = testing::LShape();
  r.object.height_m = 12;
  r.options.k = 2;
  r.options.delta_mode = DeltaMode::kFixed;
  r.options.fixed_delta_px_per_m = 90;
  const Plan plan = MustPlan(r);
  EXPECT_NEAR(plan.delta.delta_px_per_m, 90, 1e-12);
  ExpectConstellationsSeePartitions(r, plan);
}

TEST(PlannerTest, ViewpointsKeepSafeDistanceAndSeparation) {
  for (int k : {2, 3, 4}) {
    Request r;
    r.object.footprint = testing::LShape();
    r.object.height_m = 10;
    r.options.k = k;
    r.options.delta_mode = DeltaMode::kFixed;
    r.options.fixed_delta_px_per_m = 60;
    const Plan plan = MustPlan(r);
    const Prism solid{r.object.footprint, 0, r.object.height_m};
    for (const PartitionPlan& p : plan.partitions) {
      ASSERT_EQ(p.status, PartitionStatus::kFeasible) << p.reason;
      for (size_t i = 0; i < p.viewpoints.size(); ++i) {
        EXPECT_GE(DistanceToPrism(solid, p.viewpoints[i].pose.position),
                  3.0 - 1e-9);
        for (size_t j = i + 1; j < p.viewpoints.size(); ++j) {
          EXPECT_GE(
              (p.viewpoints[i].pose.position - p.viewpoints[j].pose.position)
                  .norm(),
              3.0 - 1e-9);
        }
      }
    }
  }
}

TEST(PlannerTest, ViewpointOrientationFollowsTheSurface) {
  const Request r = testing::BoxRequest({0, 0}, {20, 12}, 18, 2);
  const Plan plan = MustPlan(r);
  const std::vector<geo::Wall> walls = ResolveWalls(r.object);
  for (const PartitionPlan& p : plan.partitions) {
    for (const Viewpoint& v : p.viewpoints) {
      if (p.geom.kind == PartitionKind::kWall) {
        const Vec2 n = walls[p.geom.surface].OutwardNormal();
        EXPECT_NEAR(v.pose.YawRad(), std::atan2(-n.y(), -n.x()), 1e-9);
        EXPECT_NEAR(v.pose.PitchRad(), 0, 1e-12);
      } else if (p.geom.kind == PartitionKind::kRoof) {
        EXPECT_LT(v.pose.PitchRad(), -0.1);  // looking down at the roof
        EXPECT_GT(v.pose.position.z(), r.object.height_m + 3);
      }
    }
  }
}

TEST(PlannerTest, RelaxationsGiveUnequalBaselinesAndDistancesWhenTheyHelp) {
  Request r = testing::BoxRequest({0, 0}, {60, 60}, 30, 3);
  r.options.delta_mode = DeltaMode::kFixed;
  r.options.fixed_delta_px_per_m = 60;
  r.options.wall_indices = {0};
  r.options.relaxation = RelaxationMode::kOff;
  const Plan off = MustPlan(r);
  r.options.relaxation = RelaxationMode::kDefault;  // on for k = 3
  const Plan on = MustPlan(r);
  ASSERT_EQ(off.partitions.size(), on.partitions.size());
  int unequal = 0;
  for (size_t i = 0; i < on.partitions.size(); ++i) {
    const PartitionPlan& a = off.partitions[i];
    const PartitionPlan& b = on.partitions[i];
    ASSERT_EQ(a.status, PartitionStatus::kFeasible);
    ASSERT_EQ(b.status, PartitionStatus::kFeasible);
    // Without relaxations: equal baselines, one distance.
    EXPECT_NEAR(a.evaluation.baselines_m[0], a.evaluation.baselines_m[1], 1e-9);
    for (const Viewpoint& v : a.viewpoints) {
      EXPECT_NEAR(v.pose.distance_m, off.distance_m, 1e-9);
    }
    // They help here, so the relaxed optimum is better and uses them.
    EXPECT_LT(b.evaluation.j_co, a.evaluation.j_co - 1e-3) << b.geom.Id();
    const double b0 = b.evaluation.baselines_m[0];
    const double b1 = b.evaluation.baselines_m[1];
    double dmin = 1e9, dmax = 0;
    for (const Viewpoint& v : b.viewpoints) {
      dmin = std::min(dmin, v.pose.distance_m);
      dmax = std::max(dmax, v.pose.distance_m);
    }
    if (std::abs(b0 - b1) > 0.05 * std::max(b0, b1) ||
        dmax - dmin > 0.02 * on.distance_m) {
      ++unequal;
    }
  }
  EXPECT_EQ(unequal, static_cast<int>(on.partitions.size()));
}

// a = 0.2 and b = 2 / rad are chosen (docs/constellation.md) so that a
// full-size wall partition gets a base-to-distance ratio in the 0.2-0.4
// range stereo photogrammetry recommends; a flatter matching curve (smaller
// b) lengthens the baseline.
TEST(PlannerTest, DefaultMatchingParametersGiveModerateBaseToDistanceRatio) {
  Request r = testing::BoxRequest({0, 0}, {60, 60}, 30, 2);
  r.options.delta_mode = DeltaMode::kFixed;
  r.options.fixed_delta_px_per_m = 60;
  r.options.wall_indices = {0};
  const Plan plan = MustPlan(r);
  const PartitionPlan& p = plan.partitions[0];
  ASSERT_EQ(p.status, PartitionStatus::kFeasible);
  const double ratio = p.evaluation.baselines_m[0] / plan.distance_m;
  EXPECT_GT(ratio, 0.2);
  EXPECT_LT(ratio, 0.4);
  r.options.match_b_per_rad = 1;
  const Plan flat = MustPlan(r);
  EXPECT_GT(flat.partitions[0].evaluation.baselines_m[0],
            1.1 * p.evaluation.baselines_m[0]);
}

// Dense grid over the same decision variables as the optimiser: a coarse
// pass over the whole box, then a finer one around its best cell.
double BruteForceMinimum(const RigProblem& problem) {
  const size_t n = problem.dimension();
  EXPECT_LE(n, 2u);
  std::vector<double> lo = problem.lower(), hi = problem.upper();
  std::vector<double> best_x(n);
  double best = std::numeric_limits<double>::infinity();
  for (int pass = 0; pass < 2; ++pass) {
    const int steps = n == 1 ? 4000 : (pass == 0 ? 150 : 80);
    std::vector<double> x(n);
    const int jmax = n == 1 ? 0 : steps;
    for (int i = 0; i <= steps; ++i) {
      for (int j = 0; j <= jmax; ++j) {
        x[0] = lo[0] + (hi[0] - lo[0]) * i / steps;
        if (n == 2) x[1] = lo[1] + (hi[1] - lo[1]) * j / steps;
        const double v = problem.PenalisedJco(x);
        if (v < best) {
          best = v;
          best_x = x;
        }
      }
    }
    for (size_t d = 0; d < n; ++d) {  // zoom: +-2 coarse cells
      const double cell = (hi[d] - lo[d]) / steps;
      lo[d] = std::max(problem.lower()[d], best_x[d] - 2 * cell);
      hi[d] = std::min(problem.upper()[d], best_x[d] + 2 * cell);
    }
  }
  return best;
}

TEST(PlannerTest, OptimiserIsWithinOnePercentOfBruteForce) {
  struct Case {
    int k;
    double delta;
    Vec2 size;
  };
  for (const Case& c : {Case{1, 80, {20, 12}}, Case{2, 60, {60, 60}},
                        Case{2, 0, {20, 12}}, Case{3, 45, {40, 25}}}) {
    Request r = testing::BoxRequest({0, 0}, c.size, 18, c.k);
    r.options.relaxation = RelaxationMode::kOff;  // two variables
    if (c.delta > 0) {
      r.options.delta_mode = DeltaMode::kFixed;
      r.options.fixed_delta_px_per_m = c.delta;
    }
    const Plan plan = MustPlan(r);
    const std::vector<geo::Wall> walls = ResolveWalls(r.object);
    const Scene scene = MakeScene(r.object, walls, r.surroundings);
    Layout layout;
    layout.distance_m = plan.distance_m;
    layout.width_m = plan.width_m;
    layout.height_m = plan.height_m;
    int checked = 0;
    std::set<std::string> seen;
    for (const PartitionPlan& p : plan.partitions) {
      if (!seen.insert(p.geom.GeometryKey()).second) continue;
      const RigProblem problem(p.geom, r.options, layout, &scene);
      const double grid = BruteForceMinimum(problem);
      ASSERT_LT(grid, 1e5) << "grid found no feasible rig for " << p.geom.Id();
      EXPECT_LE(p.evaluation.j_co, grid + 0.01 * std::abs(grid))
          << "k=" << c.k << " " << p.geom.Id();
      ++checked;
    }
    EXPECT_GE(checked, 3);
  }
}

TEST(PlannerTest, SameSeedSameResultOtherSeedStillValid) {
  Request r = testing::BoxRequest({0, 0}, {20, 12}, 18, 3);
  const Plan a = MustPlan(r);
  const Plan b = MustPlan(r);
  ASSERT_EQ(a.partitions.size(), b.partitions.size());
  for (size_t i = 0; i < a.partitions.size(); ++i) {
    EXPECT_EQ(a.partitions[i].decision, b.partitions[i].decision);
  }
  r.options.seed = 12345;
  const Plan c = MustPlan(r);
  EXPECT_EQ(c.infeasible, 0);
  ExpectConstellationsSeePartitions(r, c);
  for (size_t i = 0; i < a.partitions.size(); ++i) {
    EXPECT_NEAR(c.partitions[i].evaluation.j_co,
                a.partitions[i].evaluation.j_co,
                0.02 * std::abs(a.partitions[i].evaluation.j_co) + 1e-3);
  }
}

TEST(PlannerTest, SharedGeometryIsOptimisedOnce) {
  Request r = testing::BoxRequest({0, 0}, {40, 40}, 18, 2);
  r.options.delta_mode = DeltaMode::kFixed;
  r.options.fixed_delta_px_per_m = 100;
  const Plan plan = MustPlan(r);
  EXPECT_GT(plan.partitions.size(), 40u);
  // Walls, roof strips and corners: one geometry each for a square box.
  EXPECT_LE(plan.optimisations, 4 * 3);
  EXPECT_EQ(plan.infeasible, 0);
}

TEST(PlannerTest, NeighbourTooCloseMakesWallInfeasibleWithReason) {
  Request r = testing::BoxRequest({0, 0}, {20, 12}, 10, 2);
  r.options.delta_mode = DeltaMode::kFixed;
  r.options.fixed_delta_px_per_m = 150;  // 11 m distance
  // A 30 m tall block 4 m south of the southern wall (y = -6).
  r.surroundings.others.push_back(
      {geo::BoxFootprint({0, -20}, {40, 20}, 0), 30});
  const Plan plan = MustPlan(r);
  const std::vector<geo::Wall> walls = ResolveWalls(r.object);
  int south_infeasible = 0, other_feasible = 0;
  for (const PartitionPlan& p : plan.partitions) {
    const bool south = p.geom.kind == PartitionKind::kWall &&
                       walls[p.geom.surface].OutwardNormal().y() < -0.5;
    if (south) {
      EXPECT_EQ(p.status, PartitionStatus::kInfeasible);
      EXPECT_NE(p.reason.find("safe distance"), std::string::npos) << p.reason;
      EXPECT_TRUE(p.viewpoints.empty());
      ++south_infeasible;
    } else if (p.status == PartitionStatus::kFeasible) {
      ++other_feasible;
    }
  }
  EXPECT_GT(south_infeasible, 0);
  EXPECT_GT(other_feasible, 0);
  EXPECT_EQ(plan.feasible + plan.infeasible,
            static_cast<int>(plan.partitions.size()));
}

TEST(PlannerTest, ObstacleBetweenWallAndViewpointsIsAvoided) {
  Request r = testing::BoxRequest({0, 0}, {20, 12}, 10, 2);
  r.options.delta_mode = DeltaMode::kFixed;
  r.options.fixed_delta_px_per_m = 100;  // 16.6 m distance
  r.options.wall_indices = {0};
  // A 2 m wide mast 8 m in front of the southern wall.
  r.surroundings.others.push_back(
      {geo::BoxFootprint({-4, -14}, {2, 2}, 0), 40});
  const Plan plan = MustPlan(r);
  const Prism mast{r.surroundings.others[0].footprint, 0, 40};
  for (const PartitionPlan& p : plan.partitions) {
    if (p.status != PartitionStatus::kFeasible) continue;
    for (const Viewpoint& v : p.viewpoints) {
      for (const Piece& piece : p.geom.pieces) {
        const Vec3 q = piece.At(piece.len_u_m / 2, piece.len_v_m / 2);
        EXPECT_FALSE(SegmentHitsPrism(mast, v.pose.position, q)) << p.geom.Id();
      }
      EXPECT_GE(DistanceToPrism(mast, v.pose.position), 3 - 1e-9);
    }
  }
  EXPECT_GT(plan.feasible, 0);
}

TEST(PlannerTest, AreaBoundsAreRespected) {
  Request r = testing::BoxRequest({0, 0}, {20, 12}, 10, 2);
  r.surroundings.has_bounds = true;
  r.surroundings.bounds_min = {-40, -40};
  r.surroundings.bounds_max = {40, 40};
  r.options.delta_mode = DeltaMode::kFixed;
  r.options.fixed_delta_px_per_m = 80;  // 20.8 m: fits inside
  Plan plan = MustPlan(r);
  EXPECT_EQ(plan.infeasible, 0);
  for (const PartitionPlan& p : plan.partitions) {
    for (const Viewpoint& v : p.viewpoints) {
      EXPECT_LE(std::abs(v.pose.position.x()), 40 + 1e-9);
      EXPECT_LE(std::abs(v.pose.position.y()), 40 + 1e-9);
    }
  }
  r.surroundings.bounds_min = {-12, -8};  // no room in front of any wall
  r.surroundings.bounds_max = {12, 8};
  plan = MustPlan(r);
  EXPECT_EQ(plan.feasible, 0);
  EXPECT_NE(plan.partitions[0].reason.find("area bounds"), std::string::npos)
      << plan.partitions[0].reason;
}

TEST(PlannerTest, ExplicitWallWithoutFootprint) {
  Request r;
  geo::Wall w;
  w.start = {0, 0};
  w.end = {30, 0};
  w.height_m = 8;
  r.object.walls = {w};
  r.options.k = 2;
  const Plan plan = MustPlan(r);
  ASSERT_FALSE(plan.partitions.empty());
  for (const PartitionPlan& p : plan.partitions) {
    EXPECT_EQ(p.geom.kind, PartitionKind::kWall);  // no roof, no corner
    EXPECT_EQ(p.status, PartitionStatus::kFeasible) << p.reason;
    for (const Viewpoint& v : p.viewpoints) {
      EXPECT_LT(v.pose.position.y(), -3);  // outward normal is -y
    }
  }
}

TEST(PlannerTest, ParallelTeamsAndWallSubset) {
  Request r = testing::BoxRequest({0, 0}, {40, 30}, 20, 2);
  r.options.wall_indices = {0, 1};
  const Plan one = MustPlan(r);
  r.options.parallel_teams = 3;
  const Plan three = MustPlan(r);
  EXPECT_GT(three.delta.delta_px_per_m, one.delta.delta_px_per_m * 1.3);
  for (const PartitionPlan& p : three.partitions) {
    EXPECT_TRUE(p.geom.surface == 0 || p.geom.surface == 1);
  }
}

struct BadCase {
  std::function<void(Request&)> mutate;
  std::string field;
};

TEST(PlannerTest, BadInputNamesTheField) {
  const std::vector<BadCase> cases = {
      {[](Request& r) { r.options.k = 0; }, "k must"},
      {[](Request& r) { r.options.k = 9; }, "k must"},
      {[](Request& r) { r.options.lambda = 1.5; }, "lambda must"},
      {[](Request& r) { r.options.lambda_as = 0.5; }, "lambda_as"},
      {[](Request& r) { r.options.lambda_de = std::nan(""); }, "lambda_de"},
      {[](Request& r) { r.object.height_m = -1; }, "object.height"},
      {[](Request& r) { r.object.footprint[1].x() = INFINITY; },
       "object.footprint[1].x"},
      {[](Request& r) {
         r.object.footprint = {{0, 0}, {10, 10}, {10, 0}, {0, 10}};
       },
       "not a simple polygon"},
      {[](Request& r) { r.options.camera.focal_px = 1500; }, "camera"},
      {[](Request& r) { r.options.population = 1024; }, "budget.population"},
      {[](Request& r) { r.options.generations = 0; }, "budget.generations"},
      {[](Request& r) { r.options.min_overlap_fraction = 0.4; },
       "min_overlap_fraction"},
      {[](Request& r) { r.options.min_overlap_fraction = std::nan(""); },
       "min_overlap_fraction"},
      {[](Request& r) { r.options.wall_indices = {7}; }, "wall_indices[0]"},
      {[](Request& r) {
         r.options.delta_mode = DeltaMode::kFixed;
         r.options.fixed_delta_px_per_m = 600;
       },
       "delta_px_per_m"},
      {[](Request& r) {
         r.surroundings.others.push_back({{{0, 0}, {1, 1}}, 5});
       },
       "surroundings.others[0].footprint"},
  };
  for (const BadCase& c : cases) {
    Request r = testing::BoxRequest({0, 0}, {20, 12}, 18, 2);
    c.mutate(r);
    const auto plan = ComputePlan(r);
    ASSERT_FALSE(plan.ok()) << c.field;
    EXPECT_EQ(plan.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(plan.status().message().find(c.field), std::string::npos)
        << plan.status().message();
  }
}

}  // namespace
}  // namespace simcov::constellation
