#include "agents/core/navigation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace simcov::agent {
namespace {

geo::Polygon Square(const geo::Vec2& lo, const geo::Vec2& hi) {
  return {lo, {hi.x(), lo.y()}, hi, {lo.x(), hi.y()}};
}

// Smallest distance from the polyline start -> path to the polygon.
double Clearance(const geo::Vec2& start, const std::vector<geo::Vec2>& path,
                 const geo::Polygon& poly) {
  double best = 1e18;
  geo::Vec2 a = start;
  for (const auto& b : path) {
    for (int s = 0; s <= 200; ++s) {
      const geo::Vec2 p = a + (b - a) * (s / 200.0);
      const double d =
          geo::PointInPolygon(poly, p) ? 0.0 : geo::DistanceToBoundary(poly, p);
      best = std::min(best, d);
    }
    a = b;
  }
  return best;
}

TEST(ConvexHullTest, DropsInnerPointsAndIsCounterClockwise) {
  const geo::Polygon hull =
      ConvexHull({{0, 0}, {4, 0}, {4, 4}, {0, 4}, {2, 2}, {1, 3}});
  ASSERT_EQ(hull.size(), 4u);
  EXPECT_GT(geo::SignedArea(hull), 0);
  EXPECT_NEAR(geo::SignedArea(hull), 16, 1e-9);
}

TEST(InflateConvexTest, OffsetsEveryEdgeByTheDistance) {
  const geo::Polygon sq = Square({0, 0}, {10, 10});
  const geo::Polygon big = InflateConvex(sq, 2);
  ASSERT_EQ(big.size(), 4u);
  EXPECT_NEAR(big[0].x(), -2, 1e-9);
  EXPECT_NEAR(big[0].y(), -2, 1e-9);
  EXPECT_NEAR(big[2].x(), 12, 1e-9);
  EXPECT_NEAR(geo::DistanceToBoundary(big, {5, 5}), 7, 1e-9);
}

TEST(SegmentCrossesConvexTest, CrossingTouchingAndMissing) {
  const geo::Polygon sq = Square({0, 0}, {10, 10});
  EXPECT_TRUE(SegmentCrossesConvex({-5, 5}, {15, 5}, sq));
  EXPECT_TRUE(SegmentCrossesConvex({5, 5}, {6, 6}, sq));  // inside
  EXPECT_FALSE(SegmentCrossesConvex({-5, -1}, {15, -1}, sq));
  EXPECT_FALSE(SegmentCrossesConvex({-5, 0}, {15, 0}, sq));  // along edge
  EXPECT_FALSE(SegmentCrossesConvex({-5, -5}, {0, 0}, sq));  // touches corner
}

TEST(PlanPathTest, StraightWhenClear) {
  const auto path = PlanPath({0, 0}, {10, 0}, {Square({0, 5}, {10, 10})}, 3, 1);
  ASSERT_EQ(path.size(), 1u);
  EXPECT_NEAR(path[0].x(), 10, 1e-12);
}

TEST(PlanPathTest, GoesAroundABuildingAtTheClearance) {
  const geo::Polygon building = Square({-35, -30}, {-20, -18});
  const double clearance = 3;
  const geo::Vec2 start(-16.5, -22.1), goal(-22, -38);
  const auto path = PlanPath(start, goal, {building}, clearance, 1);
  ASSERT_GE(path.size(), 2u);
  EXPECT_EQ(path.back(), goal);
  EXPECT_GE(Clearance(start, path, building), clearance - 1e-6);
  // Not a wide detour: the corner route is short.
  double len = 0;
  geo::Vec2 a = start;
  for (const auto& b : path) {
    len += (b - a).norm();
    a = b;
  }
  EXPECT_LT(len, 1.3 * (goal - start).norm() + 8);
}

TEST(PlanPathTest, ShortestSideAroundTwoObstacles) {
  const std::vector<geo::Polygon> obstacles = {Square({-5, -20}, {5, 2}),
                                               Square({20, -5}, {25, 5})};
  const geo::Vec2 start(-20, 0), goal(40, 0);
  const auto path = PlanPath(start, goal, obstacles, 3, 1);
  ASSERT_GE(path.size(), 3u);
  // The first obstacle reaches far south: pass it to the north.
  EXPECT_GT(path.front().y(), 2);
  EXPECT_GE(Clearance(start, path, Square({-5, -20}, {5, 2})), 3 - 1e-6);
  EXPECT_GE(Clearance(start, path, Square({20, -5}, {25, 5})), 3 - 1e-6);
}

TEST(PlanPathTest, StartTooNearAWallStillGoesAround) {
  // Pushed to 1.5 m from the wall: the wall keeps 1.4 m, not nothing.
  const geo::Polygon building = Square({-35, -30}, {-20, -18});
  const geo::Vec2 start(-18.5, -22), goal(-22, -38);
  const auto path = PlanPath(start, goal, {building}, 3, 1);
  ASSERT_GE(path.size(), 2u);
  EXPECT_GE(Clearance(start, path, building), 1.4 - 1e-6);
}

TEST(ObstacleMapTest, MergesNearPointsAndVersionsChanges) {
  ObstacleMap map;
  const int v0 = map.version();
  map.AddPoint({0, 0}, 2);
  map.AddPoint({1, 0}, 2);  // merged
  map.AddPoint({10, 0}, 2);
  EXPECT_EQ(map.Convex().size(), 2u);
  map.SetFootprint(7, Square({20, 20}, {30, 30}));
  map.AddPoint({25, 25}, 2);  // inside a known footprint
  EXPECT_EQ(map.Convex().size(), 3u);
  EXPECT_GT(map.version(), v0);
  // The octagon circumscribes the point's radius.
  const geo::Polygon oct = map.Convex()[1];
  EXPECT_GE(geo::DistanceToBoundary(oct, {10, 0}), 2 - 1e-9);
}

TEST(ObstacleMapTest, DirectionsToNearFootprintsAndPoints) {
  ObstacleMap map;
  map.SetFootprint(1, Square({5, -10}, {15, 10}), 12);    // wall x = 5
  map.SetFootprint(2, Square({-20, -10}, {-10, 10}), 4);  // low, to the west
  map.AddPoint({0, 6}, 2);                                // 4 m north, r 2
  const std::vector<geo::Vec2> near = map.DirectionsToNear({1, 0}, 5, 6);
  ASSERT_EQ(near.size(), 2u);
  EXPECT_NEAR((near[0] - geo::Vec2(1, 0)).norm(), 0, 1e-12);  // the wall
  EXPECT_NEAR((near[1] - geo::Vec2(-1, 6).normalized()).norm(), 0, 1e-12);
  // The low building counts for a drone below its roof only.
  EXPECT_EQ(map.DirectionsToNear({-6, 0}, 5, 6).size(), 0u);
  EXPECT_EQ(map.DirectionsToNear({-6, 0}, 5, 2).size(), 1u);
  // Farther than the radius, or inside the footprint: none.
  EXPECT_EQ(map.DirectionsToNear({-2, -8}, 3, 0).size(), 0u);
  EXPECT_EQ(map.DirectionsToNear({10, -8}, 5, 0).size(), 0u);
}

TEST(SurfaceMapTest, KeepsTheHighestPointPerCellAndAnswersIn3D) {
  SurfaceMap map(1.0);
  EXPECT_EQ(map.NearestAbove({0, 0}, 0, 5),
            std::numeric_limits<double>::infinity());
  EXPECT_FALSE(map.HighestWithin({0, 0}, 5).has_value());
  map.Add({0.2, 0.3, 4});
  map.Add({0.7, 0.6, 10});  // same cell, higher: replaces
  map.Add({0.9, 0.1, 6});   // same cell, lower: dropped
  map.Add({-3.5, 0, 2});    // a low roof to the west
  map.Add({0, 0, std::numeric_limits<double>::quiet_NaN()});  // ignored
  EXPECT_EQ(map.size(), 2u);
  // The kept point is where it was seen, not the cell's centre.
  EXPECT_NEAR(map.NearestAbove({0.7, 0.6}, 0, 1), 0, 1e-12);
  EXPECT_NEAR(map.NearestAbove({0, 0}, 9, 3), geo::Vec2(0.7, 0.6).norm(),
              1e-12);
  // Only points at least min_z high count, and only within the radius.
  EXPECT_NEAR(map.NearestAbove({-3, 0}, 0, 3), 0.5, 1e-12);
  EXPECT_NEAR(map.NearestAbove({-3, 0}, 3, 5), geo::Vec2(3.7, 0.6).norm(),
              1e-12);
  EXPECT_EQ(map.NearestAbove({-3, 0}, 11, 5),
            std::numeric_limits<double>::infinity());
  EXPECT_EQ(map.NearestAbove({-3, 0}, 3, 2),
            std::numeric_limits<double>::infinity());
  EXPECT_EQ(map.HighestWithin({-3, 0}, 1), 2);
  EXPECT_EQ(map.HighestWithin({-3, 0}, 5), 10);
  // Negative coordinates far out land in their own cells.
  map.Add({-100.5, -200.5, 7});
  EXPECT_NEAR(map.NearestAbove({-100, -200}, 7, 1), geo::Vec2(0.5, 0.5).norm(),
              1e-12);
  // Nearest first, ties by position; a radius larger than the map scans
  // every point.
  const std::vector<geo::Vec2> near = map.PointsNearAbove({0, 0}, 0, 1000, 10);
  ASSERT_EQ(near.size(), 3u);
  EXPECT_EQ(near[0], geo::Vec2(0.7, 0.6));
  EXPECT_EQ(near[1], geo::Vec2(-3.5, 0));
  EXPECT_EQ(map.PointsNearAbove({0, 0}, 5, 1000, 10).size(), 2u);
  EXPECT_EQ(map.PointsNearAbove({0, 0}, 0, 1000, 1).size(), 1u);
}

TEST(ObstacleMapTest, HeightAlongIsTheTallestFootprintTheSegmentEnters) {
  ObstacleMap map;
  EXPECT_FALSE(map.HeightAlong({-20, 0}, {20, 0}, 1.5).has_value());
  map.SetFootprint(1, geo::BoxFootprint({0, 0}, {10, 10}, 0), 10);
  map.SetFootprint(2, geo::BoxFootprint({0, 20}, {4, 4}, 0), 25);
  EXPECT_DOUBLE_EQ(*map.HeightAlong({-20, 0}, {20, 0}, 1.5), 10);  // across
  EXPECT_DOUBLE_EQ(*map.HeightAlong({-20, 0}, {0, 0}, 1.5), 10);   // into
  EXPECT_DOUBLE_EQ(*map.HeightAlong({-20, 6}, {20, 6}, 1.5), 10);  // margin
  EXPECT_FALSE(map.HeightAlong({-20, 7}, {20, 7}, 1.5).has_value());
  EXPECT_DOUBLE_EQ(*map.HeightAlong({0, -20}, {0, 30}, 1.5), 25);  // both
}

TEST(ObstacleMapTest, HeightUnderFollowsAConcaveFootprint) {
  ObstacleMap map;
  // An L: its inner corner is inside the hull but beside the building.
  map.SetFootprint(1, {{0, 0}, {30, 0}, {30, 15}, {15, 15}, {15, 35}, {0, 35}},
                   24);
  EXPECT_DOUBLE_EQ(*map.HeightUnder({5, 5}, 1.5), 24);
  EXPECT_DOUBLE_EQ(*map.HeightUnder({16, 16}, 1.5), 24);  // 1 m off the wall
  EXPECT_FALSE(map.HeightUnder({22, 22}, 1.5).has_value());
}

TEST(ObstacleMapTest, HeightUnderIsTheTallestFootprintNearby) {
  ObstacleMap map;
  EXPECT_FALSE(map.HeightUnder({0, 0}, 1.5).has_value());
  map.SetFootprint(1, geo::BoxFootprint({0, 0}, {10, 10}, 0), 10);
  map.SetFootprint(2, geo::BoxFootprint({8, 0}, {4, 4}, 0), 25);
  map.SetFootprint(3, geo::BoxFootprint({-30, 0}, {4, 4}, 0));  // unknown
  EXPECT_DOUBLE_EQ(*map.HeightUnder({-2, 0}, 1.5), 10);
  EXPECT_DOUBLE_EQ(*map.HeightUnder({-5.5, 3}, 1.5), 10);  // 0.5 m outside
  EXPECT_DOUBLE_EQ(*map.HeightUnder({7, 0}, 1.5), 25);     // both: tallest
  EXPECT_FALSE(map.HeightUnder({0, 8}, 1.5).has_value());
  EXPECT_TRUE(std::isinf(*map.HeightUnder({-30, 0}, 1.5)));
  EXPECT_TRUE(map.HasFootprint(3));
  EXPECT_FALSE(map.HasFootprint(4));
  // Replacing a footprint replaces its height.
  map.SetFootprint(1, geo::BoxFootprint({0, 0}, {10, 10}, 0), 12);
  EXPECT_DOUBLE_EQ(*map.HeightUnder({-2, 0}, 1.5), 12);
}

TEST(SeparateVelocityTest, NeverApproachesAPeerInsideTheKeepDistance) {
  // Flying straight at a peer 2 m ahead: the approach is removed and the
  // drone is pushed back.
  const geo::Vec2 v = SeparateVelocity({5, 0}, {0, 0}, {{2, 0}, {10, 0}}, 4, 5);
  EXPECT_LT(v.x(), 0);
  EXPECT_NEAR(v.y(), 0, 1e-12);
  EXPECT_NEAR(v.norm(), 5 * 0.5, 1e-9);
  // Passing beside a peer: the sideways part stays.
  const geo::Vec2 side = SeparateVelocity({0, 3}, {0, 0}, {{3, 0}}, 4, 5);
  EXPECT_NEAR(side.y(), 3, 1e-9);
  EXPECT_LT(side.x(), 0);
  // Outside the keep distance nothing changes.
  EXPECT_EQ(SeparateVelocity({1, 2}, {0, 0}, {{5, 0}}, 4, 5), geo::Vec2(1, 2));
}

}  // namespace
}  // namespace simcov::agent
