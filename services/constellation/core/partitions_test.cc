#include "services/constellation/core/partitions.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "services/constellation/core/test_util.h"

namespace simcov::constellation {
namespace {

using geo::Vec2;
using geo::Vec3;

bool InPiece(const Piece& p, const Vec3& q, double tol = 1e-6) {
  const Vec3 d = q - p.origin;
  const double a = d.dot(p.u), b = d.dot(p.v);
  const double off = d.dot(p.u.cross(p.v));
  return std::abs(off) < tol && a >= -tol && a <= p.len_u_m + tol &&
         b >= -tol && b <= p.len_v_m + tol;
}

bool Covered(const Layout& layout, PartitionKind kind, const Vec3& q) {
  for (const PartitionGeom& g : layout.partitions) {
    if (g.kind != kind) continue;
    for (const Piece& piece : g.pieces) {
      if (InPiece(piece, q)) return true;
    }
  }
  return false;
}

void ExpectEverySurfacePointCovered(const Request& r, double delta) {
  const std::vector<geo::Wall> walls = ResolveWalls(r.object);
  auto layout = MakeLayout(r.object, walls, r.options, delta);
  ASSERT_TRUE(layout.ok()) << layout.status();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(0, 1);
  for (size_t i = 0; i < walls.size(); ++i) {
    for (int s = 0; s < 400; ++s) {
      const geo::Wall& w = walls[i];
      const Vec2 p = w.start + unit(rng) * (w.end - w.start);
      const Vec3 q(p.x(), p.y(), w.base_z_m + unit(rng) * w.height_m);
      EXPECT_TRUE(Covered(*layout, PartitionKind::kWall, q))
          << "wall " << i << " point " << q.transpose();
    }
  }
  const geo::Polygon fp = geo::MakeCounterClockwise(r.object.footprint);
  Vec2 lo = fp[0], hi = fp[0];
  for (const Vec2& p : fp) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  int tested = 0;
  while (tested < 2000) {
    const Vec2 p(lo.x() + unit(rng) * (hi.x() - lo.x()),
                 lo.y() + unit(rng) * (hi.y() - lo.y()));
    if (!geo::PointInPolygon(fp, p)) continue;
    ++tested;
    EXPECT_TRUE(Covered(*layout, PartitionKind::kRoof,
                        Vec3(p.x(), p.y(), r.object.height_m)))
        << "roof point " << p.transpose();
  }
}

TEST(PartitionsTest, EveryWallAndRoofPointOfABoxIsCovered) {
  Request r = testing::BoxRequest({5, -3}, {20, 12}, 18, 2);
  for (double delta : {33.0, 80.0, 150.0})
    ExpectEverySurfacePointCovered(r, delta);
}

TEST(PartitionsTest, EveryWallAndRoofPointOfAnLShapeIsCovered) {
  Request r;
  r.object.footprint = testing::LShape();
  r.object.height_m = 9;
  r.options.k = 2;
  for (double delta : {40.0, 120.0}) ExpectEverySurfacePointCovered(r, delta);
}

TEST(PartitionsTest, WallPartitionsTileWithTheNominalSize) {
  Request r = testing::BoxRequest({0, 0}, {20, 12}, 18, 2);
  const double delta = 100;
  auto layout = MakeLayout(r.object, ResolveWalls(r.object), r.options, delta);
  ASSERT_TRUE(layout.ok());
  // L_P = (f / delta) tan(30 deg) = w / (2 delta) (PAPER-NOTES item 2).
  EXPECT_NEAR(layout->width_m, 1920.0 / (2 * delta), 1e-2);
  EXPECT_NEAR(layout->height_m, 1080.0 / (1.5 * delta), 1e-9);
  std::set<std::string> ids;
  int walls = 0, corners = 0, roofs = 0;
  for (const PartitionGeom& g : layout->partitions) {
    EXPECT_TRUE(ids.insert(g.Id()).second) << "duplicate id " << g.Id();
    for (const Piece& p : g.pieces) {
      EXPECT_LE(p.len_u_m, layout->width_m + 1e-9);
      EXPECT_LE(p.len_v_m, layout->height_m + 1e-9);
    }
    walls += g.kind == PartitionKind::kWall;
    corners += g.kind == PartitionKind::kCorner;
    roofs += g.kind == PartitionKind::kRoof;
  }
  // 20 m walls: 3 columns of 6.67 m; 12 m walls: 2 of 6 m; 18 m: 3 rows.
  EXPECT_EQ(walls, (3 + 2 + 3 + 2) * 3);
  EXPECT_EQ(corners, 4 * 3);
  EXPECT_GT(roofs, 0);
}

TEST(PartitionsTest, SelectedWallsOnly) {
  Request r = testing::BoxRequest({0, 0}, {20, 12}, 18, 2);
  r.options.wall_indices = {1};
  auto layout = MakeLayout(r.object, ResolveWalls(r.object), r.options, 100);
  ASSERT_TRUE(layout.ok());
  for (const PartitionGeom& g : layout->partitions) EXPECT_EQ(g.surface, 1);
}

TEST(PartitionsTest, TooManyPartitionsIsRejected) {
  Request r = testing::BoxRequest({0, 0}, {50000, 50000}, 1000, 1);
  auto layout = MakeLayout(r.object, ResolveWalls(r.object), r.options, 500);
  EXPECT_EQ(layout.status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace simcov::constellation
