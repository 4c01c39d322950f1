#include "agents/core/explored_map.h"

#include <gtest/gtest.h>

namespace simcov::agent {
namespace {

// 240 m x 240 m in 10 m cells, as the paper's area.
ExploredMap PaperArea() {
  return ExploredMap(geo::Vec2(-120, -120), geo::Vec2(120, 120), 10);
}

int CellOf(double v) { return static_cast<int>((v + 120) / 10); }

TEST(ExploredMapTest, MarksTheGroundInTheCamerasView) {
  ExploredMap map = PaperArea();
  EXPECT_EQ(map.cols(), 24);
  EXPECT_EQ(map.rows(), 24);
  CameraView view;
  view.position_m = geo::Vec3(0, 0, 6);  // level, facing +x
  map.MarkView(view);
  // Ahead, between where the lowest ray meets the ground (6 m / tan 18°
  // = 18.5 m) and the range.
  EXPECT_TRUE(map.Seen(CellOf(45), CellOf(5)));
  EXPECT_TRUE(map.Seen(CellOf(105), CellOf(-5)));
  EXPECT_FALSE(map.Seen(CellOf(5), CellOf(5)));     // below the view
  EXPECT_FALSE(map.Seen(CellOf(-45), CellOf(5)));   // behind
  EXPECT_FALSE(map.Seen(CellOf(45), CellOf(65)));   // outside the 60° fov
  EXPECT_FALSE(map.Seen(CellOf(115), CellOf(95)));  // beyond the range
  EXPECT_GT(map.Fraction(), 0.03);
  EXPECT_LT(map.Fraction(), 0.2);

  // Pitched down 45° from 30 m: the cells under the drone's front.
  ExploredMap down = PaperArea();
  view.position_m = geo::Vec3(0, 0, 30);
  view.pitch_rad = -M_PI / 4;
  down.MarkView(view);
  EXPECT_TRUE(down.Seen(CellOf(30), CellOf(0)));
  EXPECT_FALSE(down.Seen(CellOf(110), CellOf(0)));  // above the view
}

TEST(ExploredMapTest, TurningAroundSeesMore) {
  ExploredMap map = PaperArea();
  CameraView view;
  view.position_m = geo::Vec3(0, 0, 6);
  double last = 0;
  for (int i = 0; i < 6; ++i) {
    view.yaw_rad = i * M_PI / 3;
    map.MarkView(view);
    EXPECT_GT(map.Fraction(), last);
    last = map.Fraction();
  }
  // All around within the range: about the disc of 120 m less the blind
  // disc below the view, over the square.
  EXPECT_NEAR(map.Fraction(), M_PI * (120 * 120 - 18.5 * 18.5) / (240 * 240),
              0.08);
}

TEST(ExploredMapTest, MergesPeersBitmapsOfTheSameGrid) {
  ExploredMap a = PaperArea(), b = PaperArea();
  CameraView view;
  view.position_m = geo::Vec3(0, 0, 6);
  a.MarkView(view);
  view.yaw_rad = M_PI;
  b.MarkView(view);
  const double alone = a.Fraction();
  EXPECT_TRUE(a.Merge(b.bits()));
  EXPECT_NEAR(a.Fraction(), alone + b.Fraction(), 1e-9);  // disjoint views
  const double merged = a.Fraction();
  EXPECT_TRUE(a.Merge(b.bits()));  // idempotent
  EXPECT_DOUBLE_EQ(a.Fraction(), merged);
  ExploredMap other(geo::Vec2(-50, -50), geo::Vec2(50, 50), 10);
  EXPECT_FALSE(a.Merge(other.bits()));
  EXPECT_FALSE(a.Merge(""));
  EXPECT_DOUBLE_EQ(a.Fraction(), merged);
}

// A view wholly outside the area (beyond its low corner) marks nothing.
TEST(ExploredMapTest, AViewOutsideTheAreaMarksNothing) {
  ExploredMap map = PaperArea();
  CameraView view;
  view.position_m = geo::Vec3(-300, -300, 6);
  view.yaw_rad = -3 * M_PI / 4;  // facing away from the area
  map.MarkView(view);
  EXPECT_EQ(map.Fraction(), 0);
}

}  // namespace
}  // namespace simcov::agent
