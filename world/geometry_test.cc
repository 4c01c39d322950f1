#include "world/geometry.h"

#include <gtest/gtest.h>

#include <cmath>

namespace simcov::geo {
namespace {

TEST(Geometry, SignedAreaAndOrientation) {
  Polygon square = {{0, 0}, {2, 0}, {2, 2}, {0, 2}};
  EXPECT_DOUBLE_EQ(SignedArea(square), 4);
  Polygon cw(square.rbegin(), square.rend());
  EXPECT_DOUBLE_EQ(SignedArea(cw), -4);
  EXPECT_DOUBLE_EQ(SignedArea(MakeCounterClockwise(cw)), 4);
  EXPECT_DOUBLE_EQ(Perimeter(square), 8);
}

TEST(Geometry, SimplePolygonChecks) {
  EXPECT_TRUE(CheckSimple({{0, 0}, {2, 0}, {2, 2}, {0, 2}}).ok());
  // Bow tie: edges 0 and 2 cross.
  absl::Status bow = CheckSimple({{0, 0}, {2, 2}, {2, 0}, {0, 2}});
  EXPECT_FALSE(bow.ok());
  EXPECT_NE(bow.message().find("not simple"), std::string::npos);
  EXPECT_FALSE(CheckSimple({{0, 0}, {1, 0}}).ok());
  EXPECT_FALSE(CheckSimple({{0, 0}, {1, 0}, {1, 0}, {0, 1}}).ok());
  EXPECT_FALSE(CheckSimple({{0, 0}, {1, 0}, {2, 0}}).ok());  // zero area
}

TEST(Geometry, PointInPolygonAndDistance) {
  Polygon l_shape = {{0, 0}, {4, 0}, {4, 1}, {1, 1}, {1, 4}, {0, 4}};
  EXPECT_TRUE(PointInPolygon(l_shape, {0.5, 3}));
  EXPECT_FALSE(PointInPolygon(l_shape, {3, 3}));
  EXPECT_TRUE(PointInPolygon(l_shape, {4, 0.5}));              // on boundary
  EXPECT_NEAR(DistanceToBoundary(l_shape, {3, 3}), 2, 1e-12);  // to y = 1
}

TEST(Geometry, PolygonsIntersect) {
  Polygon a = BoxFootprint({0, 0}, {2, 2}, 0);
  EXPECT_TRUE(PolygonsIntersect(a, BoxFootprint({1.5, 0}, {2, 2}, 0.3)));
  EXPECT_TRUE(PolygonsIntersect(a, BoxFootprint({0, 0}, {0.5, 0.5}, 0)));
  EXPECT_FALSE(PolygonsIntersect(a, BoxFootprint({5, 0}, {2, 2}, 0)));
}

TEST(Geometry, BoxFootprintIsCounterClockwiseAndRotated) {
  Polygon box = BoxFootprint({10, 5}, {4, 2}, M_PI / 2);
  EXPECT_NEAR(SignedArea(box), 8, 1e-12);
  EXPECT_NEAR(box[0].x(), 11, 1e-12);  // (-2,-1) rotated by 90 deg -> (1,-2)
  EXPECT_NEAR(box[0].y(), 3, 1e-12);
}

TEST(Geometry, WallNormalsPointOutward) {
  Polygon square = {{0, 0}, {2, 0}, {2, 2}, {0, 2}};
  for (const Wall& wall : WallsFromFootprint(square, 5)) {
    const Vec2 mid = (wall.start + wall.end) / 2;
    EXPECT_FALSE(PointInPolygon(square, mid + 0.1 * wall.OutwardNormal()));
    EXPECT_DOUBLE_EQ(wall.LengthM(), 2);
    EXPECT_DOUBLE_EQ(wall.height_m, 5);
  }
}

TEST(Camera, PaperDefaultsAreConsistent) {
  Camera camera;
  EXPECT_TRUE(camera.Validate().ok());
  EXPECT_NEAR(camera.DeltaMaxPxPerM(3), 554.3, 0.05);
  EXPECT_NEAR(camera.ResolutionPxPerM(3), 554.27, 0.01);
  EXPECT_NEAR(camera.FootprintWidthM(10), 2 * 10 * std::tan(M_PI / 6), 1e-3);
  camera.focal_px = 1000;
  absl::Status bad = camera.Validate();
  EXPECT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("focal_px"), std::string::npos);
  camera = Camera{};
  camera.width_px = std::nan("");
  EXPECT_FALSE(camera.Validate().ok());
}

}  // namespace
}  // namespace simcov::geo
