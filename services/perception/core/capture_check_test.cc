#include "services/perception/core/capture_check.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "services/perception/core/testing/synthetic_scene.h"

namespace simcov::perception {
namespace {

using testing::Prism;
using testing::Render;
using testing::RenderOptions;
using testing::Scene;

// A wall facing -x at x = 28, 40 m wide (y in [-20, 20]) and 20 m high.
const Prism kWall{geo::BoxFootprint({30, 0}, {4, 40}, 0), 20};
// The camera 20 m in front of it at 6 m, looking at it (+x): the image
// spans y within +-11.5 m and z in [-0.5, 12.5] on the wall.
const CameraPose kFacingWall{Vec3(8, 0, 6), 0, 0};

// A vertical rectangle in the plane x = `x`, y in [y0, y1], z in [z0, z1]:
// bottom-left, bottom-right, top-right, top-left as seen from -x.
std::vector<Vec3> Partition(double x, double y0, double y1, double z0,
                            double z1) {
  return {Vec3(x, y1, z0), Vec3(x, y0, z0), Vec3(x, y0, z1), Vec3(x, y1, z1)};
}

CaptureCheck MustCheck(const DepthFrame& frame,
                       const std::vector<Vec3>& partition,
                       const CaptureCheckOptions& options = {}) {
  absl::StatusOr<CaptureCheck> r =
      CheckCaptureInFrame(frame, partition, options);
  EXPECT_TRUE(r.ok()) << r.status();
  return r.ok() ? *r : CaptureCheck{};
}

void ExpectNamed(const DepthFrame& frame, const std::vector<Vec3>& partition,
                 const CaptureCheckOptions& options, const std::string& field) {
  absl::StatusOr<CaptureCheck> r =
      CheckCaptureInFrame(frame, partition, options);
  ASSERT_FALSE(r.ok()) << field;
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find(field), std::string::npos)
      << r.status().message();
  EXPECT_EQ(ValidateCaptureCheck(partition, options).code(),
            field.rfind("frame.", 0) == 0 ? absl::StatusCode::kOk
                                          : absl::StatusCode::kInvalidArgument);
}

TEST(FrameGeometry, ProjectInvertsPoint) {
  // Yawed and pitched down, planar and range depth.
  for (DepthKind kind : {DepthKind::kPlanar, DepthKind::kRange}) {
    RenderOptions options;
    options.depth_kind = kind;
    const DepthFrame frame =
        Render(Scene{{kWall}}, {Vec3(5, -7, 14), 0.3, -0.35}, options);
    const FrameGeometry geometry(frame);
    int checked = 0;
    for (int v = 0; v < frame.intrinsics.height_px; v += 7) {
      for (int u = 0; u < frame.intrinsics.width_px; u += 9) {
        if (!geometry.HasReturn(frame.Index(u, v))) continue;
        const ImagePoint p = geometry.Project(geometry.Point(u, v));
        ASSERT_TRUE(p.in_front);
        EXPECT_TRUE(geometry.InImage(p));
        EXPECT_NEAR(p.u_px, u + 0.5, 1e-6);
        EXPECT_NEAR(p.v_px, v + 0.5, 1e-6);
        EXPECT_NEAR(p.depth_m, geometry.PlanarDepth(u, v), 1e-6);
        ++checked;
      }
    }
    EXPECT_GT(checked, 100);
  }
  const DepthFrame frame = Render(Scene{{kWall}}, kFacingWall, {});
  const FrameGeometry geometry(frame);
  EXPECT_FALSE(geometry.Project(Vec3(0, 0, 6)).in_front);  // behind
  EXPECT_FALSE(geometry.InImage(geometry.Project(Vec3(28, 15, 6))));
  EXPECT_TRUE(geometry.InImage(geometry.Project(Vec3(28, 0, 6))));
}

TEST(CaptureCheck, PartitionOnTheWallPasses) {
  const std::vector<Vec3> partition = Partition(28, -5, 5, 3, 9);
  for (double noise : {0.0, 0.05}) {
    RenderOptions options;
    options.noise_sigma_m = noise;
    const DepthFrame frame = Render(Scene{{kWall}}, kFacingWall, options);
    const CaptureCheck c = MustCheck(frame, partition);
    EXPECT_TRUE(c.ok) << "noise " << noise;
    EXPECT_GT(c.samples, 300);
    EXPECT_LE(c.samples, 400);
    EXPECT_EQ(c.in_image, c.samples);
    EXPECT_EQ(c.with_return, c.samples);
    EXPECT_EQ(c.matched, c.samples);
    EXPECT_DOUBLE_EQ(c.in_image_fraction, 1);
    EXPECT_DOUBLE_EQ(c.matched_fraction, 1);
    EXPECT_NEAR(c.median_depth_error_m, 0, 0.02 + noise);
    EXPECT_NEAR(c.mean_distance_m, 20, 1e-9);
  }
}

TEST(CaptureCheck, ObliqueViewOfTheWallPasses) {
  // From the side, above and pitched down: depths vary across the partition.
  const std::vector<Vec3> partition = Partition(28, -5, 5, 3, 9);
  const Vec3 camera(12, -9, 11);
  const Vec3 to = Vec3(28, 0, 6) - camera;
  const CameraPose pose{camera, std::atan2(to.y(), to.x()),
                        std::atan2(to.z(), to.head<2>().norm())};
  RenderOptions options;
  options.noise_sigma_m = 0.05;
  const CaptureCheck c =
      MustCheck(Render(Scene{{kWall}}, pose, options), partition);
  EXPECT_TRUE(c.ok);
  EXPECT_EQ(c.in_image, c.samples);
  EXPECT_GE(c.matched_fraction, 0.99);
  EXPECT_NEAR(c.median_depth_error_m, 0, 0.05);
  EXPECT_NEAR(c.mean_distance_m, to.norm(), 1e-6);  // depth is linear
}

TEST(CaptureCheck, FloatingPartitionFailsWithItsOffset) {
  // The same partition 5 m in front of the wall: in view, nothing there.
  const DepthFrame frame = Render(Scene{{kWall}}, kFacingWall, {});
  const CaptureCheck c = MustCheck(frame, Partition(23, -5, 5, 3, 9));
  EXPECT_FALSE(c.ok);
  EXPECT_DOUBLE_EQ(c.in_image_fraction, 1);
  EXPECT_DOUBLE_EQ(c.matched_fraction, 0);
  EXPECT_NEAR(c.median_depth_error_m, 5, 0.01);
  EXPECT_NEAR(c.mean_distance_m, 15, 1e-9);

  // Behind the wall: the surface seen is nearer than planned.
  const CaptureCheck behind = MustCheck(frame, Partition(31, -5, 5, 3, 9));
  EXPECT_FALSE(behind.ok);
  EXPECT_NEAR(behind.median_depth_error_m, -3, 0.01);

  // Against the sky (no wall): in view, no return at all.
  const CaptureCheck sky = MustCheck(Render(Scene{{}, false}, kFacingWall, {}),
                                     Partition(28, -5, 5, 3, 9));
  EXPECT_FALSE(sky.ok);
  EXPECT_EQ(sky.with_return, 0);
  EXPECT_DOUBLE_EQ(sky.median_depth_error_m, 0);
}

TEST(CaptureCheck, DepthToleranceDecides) {
  const DepthFrame frame = Render(Scene{{kWall}}, kFacingWall, {});
  const std::vector<Vec3> off = Partition(27.4, -5, 5, 3, 9);  // 0.6 m short
  EXPECT_TRUE(MustCheck(frame, off).ok);                       // default 1 m
  CaptureCheckOptions tight;
  tight.depth_tolerance_m = 0.5;
  const CaptureCheck c = MustCheck(frame, off, tight);
  EXPECT_FALSE(c.ok);
  EXPECT_EQ(c.matched, 0);
  EXPECT_NEAR(c.median_depth_error_m, 0.6, 0.01);
}

TEST(CaptureCheck, PartitionPartlyOutsideTheImageFails) {
  // y in [4, 14]: the image ends at y = 11.55 m on the wall.
  const DepthFrame frame = Render(Scene{{kWall}}, kFacingWall, {});
  const CaptureCheck c = MustCheck(frame, Partition(28, 4, 14, 3, 9));
  EXPECT_FALSE(c.ok);
  const double inside = (20 * std::tan(M_PI / 6) - 4) / 10;  // 0.755
  EXPECT_NEAR(c.in_image_fraction, inside, 0.02);
  // What is in view is the wall.
  EXPECT_EQ(c.matched, c.in_image);
  EXPECT_NEAR(c.median_depth_error_m, 0, 0.02);

  // Wholly behind the camera: nothing in the image.
  const CaptureCheck back = MustCheck(frame, Partition(2, -5, 5, 3, 9));
  EXPECT_FALSE(back.ok);
  EXPECT_EQ(back.in_image, 0);
  EXPECT_LT(back.mean_distance_m, 0);
  // A lower threshold accepts the partly visible one.
  CaptureCheckOptions lenient;
  lenient.min_fraction = 0.7;
  EXPECT_TRUE(MustCheck(frame, Partition(28, 4, 14, 3, 9), lenient).ok);
}

TEST(CaptureCheck, OccluderInFrontFailsOnMatchedFraction) {
  // Columns standing 9 m from the camera (11 m before the wall) in front of
  // the partition's middle; a column w wide hides w * 20 / 9 of the
  // partition's 10 m width, all of its height.
  const std::vector<Vec3> partition = Partition(28, -5, 5, 3, 9);
  const Prism wide{geo::BoxFootprint({17.5, 0}, {1, 3}, 0), 12,
                   PixelClass::kObstacle};
  const CaptureCheck c =
      MustCheck(Render(Scene{{kWall, wide}}, kFacingWall, {}), partition);
  EXPECT_FALSE(c.ok);
  EXPECT_DOUBLE_EQ(c.in_image_fraction, 1);
  EXPECT_NEAR(c.matched_fraction, 1 - 3 * 20 / 9.0 / 10, 0.05);  // 0.33
  EXPECT_NEAR(c.median_depth_error_m, -11, 0.05);

  // A drone's width (the synthetic scene has prisms only: a column of the
  // drone class).
  const Prism drone{geo::BoxFootprint({17.5, 0}, {1, 1}, 0), 12,
                    PixelClass::kDrone};
  const CaptureCheck d =
      MustCheck(Render(Scene{{kWall, drone}}, kFacingWall, {}), partition);
  EXPECT_FALSE(d.ok);
  EXPECT_NEAR(d.matched_fraction, 1 - 1 * 20 / 9.0 / 10, 0.05);
  EXPECT_NEAR(d.median_depth_error_m, 0, 0.02);

  const Prism pole{geo::BoxFootprint({17.5, 0}, {0.2, 0.2}, 0), 12,
                   PixelClass::kObstacle};
  const CaptureCheck p =
      MustCheck(Render(Scene{{kWall, pole}}, kFacingWall, {}), partition);
  EXPECT_TRUE(p.ok);  // 0.44 m of 10: within the 10 % allowed
  EXPECT_LT(p.matched_fraction, 0.97);
}

TEST(CaptureCheck, SamplesFollowThePixelFootprintAndAreCapped) {
  const DepthFrame frame = Render(Scene{{kWall}}, kFacingWall, {});
  const double footprint_m = 20 / frame.intrinsics.focal_px;  // 0.144 m
  // Small: one sample per pixel footprint.
  const CaptureCheck small = MustCheck(frame, Partition(28, -1, 1, 5, 7));
  const int per_side = static_cast<int>(std::ceil(2 / footprint_m));
  EXPECT_EQ(small.samples, per_side * per_side);
  EXPECT_NEAR(small.spacing_m, footprint_m, 0.01);
  // Large: capped at 400, both sides coarsened alike.
  const CaptureCheck large = MustCheck(frame, Partition(28, -10, 10, 1, 11));
  EXPECT_LE(large.samples, 400);
  EXPECT_GE(large.samples, 350);
  EXPECT_TRUE(large.ok);
  // Long and thin: the short side keeps one sample, the long one the rest.
  CaptureCheckOptions few;
  few.max_samples = 20;
  const CaptureCheck thin =
      MustCheck(frame, Partition(28, -11, 11, 5.9, 6.05), few);
  EXPECT_EQ(thin.samples, 20);
  EXPECT_EQ(MustCheck(frame, Partition(28, -1, 1, 5, 7), few).samples, 16);
  // Far (88 m, a pixel 0.64 m wide): no coarser than max_spacing_m.
  const DepthFrame distant =
      Render(Scene{{kWall}}, {Vec3(-60, 0, 6), 0, 0}, {});
  const CaptureCheck coarse = MustCheck(distant, Partition(28, -2, 2, 4, 8));
  EXPECT_NEAR(coarse.spacing_m, 0.5, 1e-9);
  EXPECT_EQ(coarse.samples, 64);
  EXPECT_TRUE(coarse.ok);
  // Deterministic.
  const CaptureCheck again = MustCheck(frame, Partition(28, -10, 10, 1, 11));
  EXPECT_EQ(again.samples, large.samples);
  EXPECT_EQ(again.matched, large.matched);
  EXPECT_EQ(again.median_depth_error_m, large.median_depth_error_m);
}

TEST(CaptureCheck, BadInputIsNamed) {
  const DepthFrame frame = Render(Scene{{kWall}}, kFacingWall, {});
  const std::vector<Vec3> good = Partition(28, -5, 5, 3, 9);
  const CaptureCheckOptions options;
  ExpectNamed(frame, {good[0], good[1], good[2]}, options,
              "partition must have 4 corners, got 3");
  std::vector<Vec3> bad = good;
  bad[2].y() = std::nan("");
  ExpectNamed(frame, bad, options, "partition[2] must be finite");
  ExpectNamed(frame, Partition(28, 0, 0.05, 3, 9), options,
              "partition sides must be >= 0.1 m");
  bad = good;
  bad[2].x() += 1;  // not planar
  ExpectNamed(frame, bad, options, "planar parallelogram");
  bad = good;
  std::swap(bad[1], bad[2]);  // not in order around it
  ExpectNamed(frame, bad, options, "planar parallelogram");
  bad = {Vec3(28, 0, 0), Vec3(28, 1, 0), Vec3(28, 2.1, 0.1),
         Vec3(28, 1.1, 0.1)};
  ExpectNamed(frame, bad, options, "nearly parallel");

  CaptureCheckOptions o;
  o.depth_tolerance_m = -1;
  ExpectNamed(frame, good, o, "depth_tolerance_m must be finite and >= 0");
  o.depth_tolerance_m = std::numeric_limits<double>::infinity();
  ExpectNamed(frame, good, o, "depth_tolerance_m");
  o = {};
  o.min_fraction = 1.5;
  ExpectNamed(frame, good, o, "min_fraction must be in [0, 1], got 1.5");
  o.min_fraction = std::nan("");
  ExpectNamed(frame, good, o, "min_fraction");
  o = {};
  o.max_samples = 0;
  ExpectNamed(frame, good, o, "max_samples");
  o = {};
  o.max_spacing_m = 0;
  ExpectNamed(frame, good, o, "max_spacing_m");

  DepthFrame broken = frame;
  broken.depth_m.pop_back();
  ExpectNamed(broken, good, options, "frame.depth_m");
}

// A corner partition: the chord across the south-west corner of a block,
// with the corner's vertex. The check samples the two walls the partition
// stands for and passes; the bare chord lies inside the block, behind the
// walls, and fails.
TEST(CaptureCheck, CornerPartitionIsCheckedOnItsTwoWalls) {
  const Prism block{geo::BoxFootprint({30, 0}, {10, 10}, 0), 12};
  const Vec3 vertex(25, -5, 6);
  const std::vector<Vec3> chord = {Vec3(25, -2, 3), Vec3(28, -5, 3),
                                   Vec3(28, -5, 9), Vec3(25, -2, 9)};
  const Vec3 camera = vertex + 14 * Vec3(-M_SQRT1_2, -M_SQRT1_2, 0);
  const CameraPose pose{camera, M_PI / 4, 0};
  const DepthFrame frame = Render(Scene{{block}}, pose, {});
  absl::StatusOr<CaptureCheck> folded =
      CheckCaptureInFrame(frame, chord, {}, vertex);
  ASSERT_TRUE(folded.ok()) << folded.status();
  EXPECT_TRUE(folded->ok);
  EXPECT_GE(folded->matched_fraction, 0.95);
  EXPECT_NEAR(folded->median_depth_error_m, 0, 0.05);
  const CaptureCheck bare = MustCheck(frame, chord);
  EXPECT_FALSE(bare.ok);
  EXPECT_LT(bare.median_depth_error_m, -0.5);  // the walls stand in front

  // The fold maps the chord's side edges to themselves and the vertex's
  // place along the chord to the vertex line.
  EXPECT_LT((FoldOntoCorner(chord, vertex, 0, 0) - chord[0]).norm(), 1e-9);
  EXPECT_LT((FoldOntoCorner(chord, vertex, 1, 1) - chord[2]).norm(), 1e-9);
  EXPECT_LT((FoldOntoCorner(chord, vertex, 0.5, 0.5) - vertex).norm(), 1e-9);

  EXPECT_FALSE(
      CheckCaptureInFrame(frame, chord, {}, Vec3(25, std::nan(""), 6)).ok());
}

}  // namespace
}  // namespace simcov::perception
