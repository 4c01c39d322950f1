#include "agents/core/nav/height_map.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "agents/core/nav/testing/synthetic_frames.h"

namespace simcov::agent::nav {
namespace {

using testing::Box;
using testing::Prism;
using testing::Render;

constexpr double kInf = std::numeric_limits<double>::infinity();

// 120 m x 120 m in 1 m columns around the origin.
HeightMap SmallMap() {
  HeightMap::Options o;
  o.min_m = geo::Vec2(-60, -60);
  o.max_m = geo::Vec2(60, 60);
  return HeightMap(o);
}

double TopAt(const HeightMap& map, double x, double y) {
  return map.TopAt(geo::Vec2(x, y));
}
bool OccupiedAt(const HeightMap& map, double x, double y) {
  return map.Occupied(map.CellX(x), map.CellY(y));
}

TEST(HeightMapTest, GridGeometry) {
  const HeightMap map = SmallMap();
  EXPECT_EQ(map.width(), 120);
  EXPECT_EQ(map.height(), 120);
  EXPECT_EQ(map.CellX(-60), 0);
  EXPECT_EQ(map.CellX(0.5), 60);
  EXPECT_EQ(map.CellY(59.99), 119);
  EXPECT_FALSE(map.Contains(map.CellX(60.5), 0));
  EXPECT_FALSE(map.Contains(map.CellX(-61), 0));
  EXPECT_EQ(map.CellCenter(60, 0), geo::Vec2(0.5, -59.5));
  // Nothing seen yet: every column unknown, inside the grid or not.
  EXPECT_EQ(map.Top(10, 10), kInf);
  EXPECT_EQ(map.Top(-1, 10), kInf);
  EXPECT_EQ(map.Lower(10, 10), -kInf);
  EXPECT_FALSE(map.Known(10, 10));
  EXPECT_EQ(map.version(), 0);
}

TEST(HeightMapTest, OptionsValidateNamesTheFieldAndValue) {
  HeightMap::Options o;
  EXPECT_TRUE(o.Validate().ok());

  o.cell_m = 0;
  absl::Status s = o.Validate();
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("cell_m must be > 0, got 0"), std::string::npos)
      << s;

  o = HeightMap::Options{};
  o.max_m.x() = -200;
  s = o.Validate();
  EXPECT_NE(s.message().find("max_m.x"), std::string::npos) << s;
  EXPECT_NE(s.message().find("-200"), std::string::npos) << s;

  o = HeightMap::Options{};
  o.min_m.y() = std::nan("");
  EXPECT_NE(o.Validate().message().find("min_m.y must be finite"),
            std::string::npos);

  o = HeightMap::Options{};
  o.cell_m = 0.05;  // 6400 x 6400 columns
  s = o.Validate();
  EXPECT_NE(s.message().find("cell_m = 0.05"), std::string::npos) << s;
  EXPECT_NE(s.message().find("6400 x 6400"), std::string::npos) << s;

  o = HeightMap::Options{};
  o.ground_m = kInf;
  EXPECT_NE(o.Validate().message().find("ground_m"), std::string::npos);
}

// A wall 2.6 m thick, 20 m long and 8 m tall across the x axis; its faces
// are off the column edges (x = -1.3 and 1.3).
std::vector<Prism> Wall() { return {Box(-1.3, -10, 1.3, 10, 8)}; }

TEST(HeightMapTest, WallSeenFromTwoSides) {
  HeightMap map = SmallMap();
  // From the west, level at 4 m, 11 m off: the rays reach 4 + 11 tan(18°)
  // = 7.6 m on the face, below its top.
  map.Insert(Render(Wall(), {{-12.3, 0.2, 4}, 0, 0}));
  EXPECT_TRUE(OccupiedAt(map, -1.5, 0.5));  // the west face's column
  EXPECT_GT(map.Lower(map.CellX(-1.5), map.CellY(0.5)), 7.0);
  EXPECT_FALSE(OccupiedAt(map, 1.5, 0.5));  // the east face, not seen
  // The top is not seen over: the face's columns stay unknown.
  EXPECT_EQ(TopAt(map, -1.5, 0.5), kInf);
  // Behind the wall nothing is known.
  for (double x : {1.5, 3.5, 6.5, 12.5}) {
    EXPECT_EQ(TopAt(map, x, 0.5), kInf) << x;
  }
  // In front of it the rays proved the space free below them.
  EXPECT_LT(TopAt(map, -6.5, 0.5), 4.0);

  // From the east: the other face and the columns between it and the drone.
  map.Insert(Render(Wall(), {{12.3, 0.2, 4}, M_PI, 0}));
  EXPECT_TRUE(OccupiedAt(map, 1.5, 0.5));
  EXPECT_TRUE(OccupiedAt(map, -1.5, 0.5));
  for (double x : {3.5, 6.5}) {
    EXPECT_TRUE(map.Known(map.CellX(x), map.CellY(0.5))) << x;
    EXPECT_LT(TopAt(map, x, 0.5), 4.0) << x;
  }
  EXPECT_EQ(TopAt(map, 1.5, 0.5), kInf);

  // From above and behind: rays pass over the top and land beyond. The
  // face columns' tops become known, right at the wall's height.
  map.Insert(Render(Wall(), {{-14.3, 0.2, 14}, 0, -0.45}));
  for (double x : {-1.5, -0.5, 0.5, 1.5}) {
    const int ix = map.CellX(x), iy = map.CellY(0.5);
    EXPECT_TRUE(map.Known(ix, iy)) << x;
    EXPECT_GE(map.Top(ix, iy), 8.0) << x;
    EXPECT_LT(map.Top(ix, iy), 8.6) << x;
  }
}

TEST(HeightMapTest, GroundReturnsAndMissesCarveFreeSpace) {
  HeightMap map = SmallMap();
  // Level at 6 m over bare ground, facing +x: rows below the horizon land
  // between 6 / tan(18°) = 18.5 m and the range; the rest are misses.
  const MapFrame frame = Render({}, {{0.2, 0.2, 6}, 0, 0});
  ASSERT_GT(frame.ground_m.size(), 1000u);
  ASSERT_GT(frame.misses_m.size(), 5000u);
  EXPECT_TRUE(frame.hits_m.empty());
  map.Insert(frame);
  // Ground returns: bare ground.
  for (double x : {20.5, 23.5, 26.5}) {
    EXPECT_LE(TopAt(map, x, 0.5), map.options().ground_m) << x;
  }
  // Under the lowest ray, where it leaves the column [9, 10): 9.8 m from
  // the camera, 6 - 9.8 tan(17.8°) = 2.85 m.
  EXPECT_GT(TopAt(map, 9.5, 0.5), 2.6);
  EXPECT_LT(TopAt(map, 9.5, 0.5), 3.1);
  EXPECT_FALSE(OccupiedAt(map, 9.5, 0.5));

  // Misses alone: pitched up 30°, the lowest ray climbs at 12°; over the
  // column [10, 11) it is lowest where it enters, 9.8 m from the camera:
  // 6 + 9.8 tan(12.2°) = 8.1 m.
  HeightMap sky = SmallMap();
  const MapFrame up = Render({}, {{0.2, 0.2, 6}, 0, 0.5236});
  EXPECT_TRUE(up.ground_m.empty());
  sky.Insert(up);
  EXPECT_GT(TopAt(sky, 10.5, 0.5), 8.0);
  EXPECT_LT(TopAt(sky, 10.5, 0.5), 8.6);
  // Beyond the rays' horizontal reach (30 cos 12.2° = 29.3 m): unknown.
  EXPECT_EQ(TopAt(sky, 30.5, 0.5), kInf);
}

TEST(HeightMapTest, ColumnsNoRayCrossedStayUnknown) {
  HeightMap map = SmallMap();
  map.Insert(Render({}, {{0.2, 0.2, 6}, 0, 0}));
  EXPECT_EQ(TopAt(map, -10.5, 0.5), kInf);  // behind the camera
  EXPECT_EQ(TopAt(map, 20.5, 20.5), kInf);  // 45°: outside the 60° view
  EXPECT_EQ(TopAt(map, 35.5, 0.5), kInf);   // beyond the range
  EXPECT_EQ(TopAt(map, 80.5, 0.5), kInf);   // outside the grid
  // About the view's sector of the range disc is known, nothing else:
  // pi 30^2 / 6 = 471 m^2.
  int known = 0;
  for (int iy = 0; iy < map.height(); ++iy) {
    for (int ix = 0; ix < map.width(); ++ix) known += map.Known(ix, iy);
  }
  EXPECT_GT(known, 430);
  EXPECT_LT(known, 580);
}

// Hand-made frames: one ray each.
MapFrame OneRay(const geo::Vec3& origin, const geo::Vec3& end, char kind) {
  MapFrame f;
  f.origin_m = origin;
  if (kind == 'h') f.hits_m.push_back(end);
  if (kind == 'g') f.ground_m.push_back(end);
  if (kind == 'm') f.misses_m.push_back(end);
  return f;
}

TEST(HeightMapTest, GrazingRayBesideAHitDoesNotClearIt) {
  HeightMap map = SmallMap();
  // A return at 4 m in column (5.x, 0.x): a wall runs through that cell.
  map.Insert(OneRay({0, 0.3, 4}, {5.2, 0.3, 4}, 'h'));
  const int ix = map.CellX(5.2), iy = map.CellY(0.3);
  EXPECT_TRUE(map.Occupied(ix, iy));
  EXPECT_EQ(map.Top(ix, iy), kInf);
  // A ray at 3 m through the free part of the cell (x from 5.5 on) says
  // nothing of its top.
  map.Insert(OneRay({0, 0.8, 3}, {20, 0.8, 3}, 'm'));
  EXPECT_EQ(map.Top(ix, iy), kInf);
  EXPECT_LT(TopAt(map, 10.5, 0.8), 3.01);  // ... but clears the rest
  // In one frame, a hit and a ray grazing its cell below it: hits first.
  HeightMap one = SmallMap();
  MapFrame f = OneRay({0, 0.3, 4}, {5.2, 0.3, 4}, 'h');
  f.misses_m.push_back({20, 0.8, 3});
  one.Insert(f);
  EXPECT_EQ(one.Top(ix, iy), kInf);
  // A ray above every return there does bound the top.
  map.Insert(OneRay({0, 0.8, 6}, {20, 0.8, 6}, 'm'));
  EXPECT_NEAR(map.Top(ix, iy), 6, 1e-5);
  // A return higher than that bound: the bound came through the free part
  // of the cell, the top is unknown again.
  map.Insert(OneRay({0, 0.3, 7}, {5.2, 0.3, 7}, 'h'));
  EXPECT_EQ(map.Top(ix, iy), kInf);
  EXPECT_NEAR(map.Lower(ix, iy), 7, 1e-5);
}

TEST(HeightMapTest, RayEndingOnAReturnBoundsOtherReturnsOnlyAboveIt) {
  HeightMap map = SmallMap();
  // A face seen up to 4 m in column (5.x, 0.x).
  map.Insert(OneRay({0, 0.3, 4}, {5.2, 0.3, 4}, 'h'));
  const int ix = map.CellX(5.2), iy = map.CellY(0.3);
  // Rising through the free part of that column at 4.5 m towards the same
  // wall further on, hit at 6 m: it says nothing of the column's top.
  map.Insert(OneRay({0, 0.8, 4.0}, {12, 0.8, 6.0}, 'h'));
  EXPECT_EQ(map.Top(ix, iy), kInf);
  EXPECT_LT(TopAt(map, 3.5, 0.8), 4.6);  // columns without returns: bounded
  // Descending over it onto a roof beyond (hit at 5 m): a bound.
  map.Insert(OneRay({0, 0.8, 8.0}, {12, 0.8, 5.0}, 'h'));
  EXPECT_GT(map.Top(ix, iy), 6.4);
  EXPECT_LT(map.Top(ix, iy), 6.8);  // 8 - 6 * 0.25, where it leaves x = 6
}

TEST(HeightMapTest, RayHeightIsTheLowestInEachColumn) {
  HeightMap map = SmallMap();
  // Descending 1 m per metre from (0.5, 0.5, 10) to the ground at x = 10.5.
  map.Insert(OneRay({0.5, 0.5, 10}, {10.5, 0.5, 0}, 'g'));
  // Column [3, 4): the ray leaves it at x = 4, height 6.5.
  EXPECT_NEAR(TopAt(map, 3.5, 0.5), 6.5, 1e-5);
  EXPECT_LE(TopAt(map, 10.5, 0.5), map.options().ground_m);
  // A hit's own column is not passed by its ray.
  HeightMap hit = SmallMap();
  hit.Insert(OneRay({0.5, 0.5, 10}, {10.5, 0.5, 0.5}, 'h'));
  EXPECT_EQ(TopAt(hit, 10.5, 0.5), kInf);
  EXPECT_NEAR(TopAt(hit, 9.5, 0.5), 0.975, 1e-3);  // leaving it at x = 10
  // A ray leaving the grid is clipped, not dropped.
  HeightMap out = SmallMap();
  out.Insert(OneRay({50.5, 0.5, 6}, {80.5, 0.5, 6}, 'm'));
  EXPECT_NEAR(TopAt(out, 59.5, 0.5), 6, 1e-5);
  EXPECT_EQ(out.version(), 1);
}

TEST(HeightMapTest, CarveBodyClearsTheDronesColumn) {
  HeightMap map = SmallMap();
  map.CarveBody({3.5, 4.5, 6}, 0.5);
  EXPECT_NEAR(TopAt(map, 3.5, 4.5), 5.5, 1e-6);
  EXPECT_EQ(TopAt(map, 4.5, 4.5), kInf);  // only its own column
  EXPECT_EQ(map.version(), 1);
  map.CarveBody({3.5, 4.5, 8}, 0.5);  // higher says nothing new
  EXPECT_NEAR(TopAt(map, 3.5, 4.5), 5.5, 1e-6);
  EXPECT_EQ(map.version(), 1);
  // Beside a return above its bottom (a wall in the same cell): no change.
  map.Insert(OneRay({0, 8.5, 7}, {3.2, 8.5, 7}, 'h'));
  map.CarveBody({3.5, 8.5, 6}, 0.5);
  EXPECT_EQ(TopAt(map, 3.5, 8.5), kInf);
}

TEST(HeightMapTest, VersionAndChangedSince) {
  HeightMap map = SmallMap();
  EXPECT_TRUE(map.ChangedSince(0).empty());
  map.Insert(OneRay({0.5, 0.5, 6}, {10.5, 0.5, 6}, 'm'));
  EXPECT_EQ(map.version(), 1);
  HeightMap::Box b = map.ChangedSince(0);
  EXPECT_EQ(b.x0, map.CellX(0.5));
  EXPECT_EQ(b.x1, map.CellX(10.5));
  EXPECT_EQ(b.y0, map.CellY(0.5));
  EXPECT_EQ(b.y1, map.CellY(0.5));
  EXPECT_TRUE(map.ChangedSince(1).empty());

  // The same frame again changes nothing: no new version.
  map.Insert(OneRay({0.5, 0.5, 6}, {10.5, 0.5, 6}, 'm'));
  EXPECT_EQ(map.version(), 1);
  // A lower ray elsewhere: only its columns since version 1.
  map.Insert(OneRay({0.5, 20.5, 4}, {-9.5, 20.5, 4}, 'm'));
  EXPECT_EQ(map.version(), 2);
  b = map.ChangedSince(1);
  EXPECT_EQ(b.x0, map.CellX(-9.5));
  EXPECT_EQ(b.x1, map.CellX(0.5));
  EXPECT_EQ(b.y0, map.CellY(20.5));
  EXPECT_EQ(b.y1, map.CellY(20.5));
  b = map.ChangedSince(0);  // the union of both
  EXPECT_EQ(b.x0, map.CellX(-9.5));
  EXPECT_EQ(b.x1, map.CellX(10.5));
  EXPECT_EQ(b.y0, map.CellY(0.5));
  EXPECT_EQ(b.y1, map.CellY(20.5));

  // Many updates later the oldest are forgotten: the whole grid.
  for (int i = 0; i < 100; ++i) {
    map.CarveBody({-30.5 + 0.5 * i, -30.5, 50.0 - 0.1 * i}, 0.5);
  }
  EXPECT_EQ(map.version(), 102);
  b = map.ChangedSince(1);
  EXPECT_EQ(b.x0, 0);
  EXPECT_EQ(b.y0, 0);
  EXPECT_EQ(b.x1, map.width() - 1);
  EXPECT_EQ(b.y1, map.height() - 1);
  b = map.ChangedSince(101);
  EXPECT_EQ(b.x0, b.x1);
  EXPECT_EQ(b.y0, map.CellY(-30.5));
}

TEST(HeightMapTest, SameFramesSameMap) {
  const std::vector<Prism> scene = {Box(-1.3, -10, 1.3, 10, 8),
                                    Box(10.4, 5.2, 18.3, 12.9, 20)};
  HeightMap a = SmallMap(), b = SmallMap();
  for (int i = 0; i < 8; ++i) {
    const MapFrame f =
        Render(scene, {{-20.0 + 2 * i, -15.0 + i, 6}, 0.3 * i, -0.1});
    a.Insert(f);
    b.Insert(f);
  }
  EXPECT_GT(a.version(), 0);
  EXPECT_EQ(a.version(), b.version());
  for (int iy = 0; iy < a.height(); ++iy) {
    for (int ix = 0; ix < a.width(); ++ix) {
      ASSERT_EQ(a.Top(ix, iy), b.Top(ix, iy));
      ASSERT_EQ(a.Lower(ix, iy), b.Lower(ix, iy));
    }
  }
}

TEST(HeightMapTest, OccupyIsUndoneByRestoreAndLeavesTheVersion) {
  HeightMap map(HeightMap::Options{});
  for (const MapFrame& f :
       testing::Survey({}, geo::Vec2(-10, -10), geo::Vec2(10, 10), 30)) {
    map.Insert(f);
  }
  const int ix = map.CellX(2), iy = map.CellY(3);
  const double top = map.Top(ix, iy), lower = map.Lower(ix, iy);
  const int64_t version = map.version();
  std::vector<HeightMap::Saved> saved;
  map.Occupy(ix, iy, 7, &saved);
  map.Occupy(ix, iy, 5, &saved);      // twice: the higher stays
  map.Occupy(-100000, 0, 7, &saved);  // outside: nothing
  EXPECT_TRUE(map.Occupied(ix, iy));
  EXPECT_EQ(map.Lower(ix, iy), 7);
  EXPECT_GE(map.Top(ix, iy), 7);
  EXPECT_EQ(map.version(), version);
  map.Restore(saved);
  EXPECT_EQ(map.Top(ix, iy), top);
  EXPECT_EQ(map.Lower(ix, iy), lower);
  EXPECT_EQ(map.version(), version);
}

}  // namespace
}  // namespace simcov::agent::nav
