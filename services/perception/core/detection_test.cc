#include "services/perception/core/detection.h"

#include <gtest/gtest.h>

#include <cmath>

#include "services/perception/core/testing/synthetic_scene.h"

namespace simcov::perception {
namespace {

using testing::Prism;
using testing::Render;
using testing::RenderOptions;
using testing::Scene;

Prism Box(Vec2 center, Vec2 size, double height, double yaw = 0,
          PixelClass cls = PixelClass::kObject) {
  return Prism{geo::BoxFootprint(center, size, yaw), height, cls};
}

CameraPose At(double x, double y, double z, double yaw = 0, double pitch = 0) {
  return CameraPose{Vec3(x, y, z), yaw, pitch};
}

DetectionResult MustDetect(const DepthFrame& frame,
                           const DetectionConfig& config = {}) {
  absl::StatusOr<DetectionResult> r = Detect(frame, config);
  EXPECT_TRUE(r.ok()) << r.status();
  return r.ok() ? *r : DetectionResult{};
}

// Angle of one pixel at the default frame size, radians.
double PixelAngle(const DepthFrame& frame) {
  return 1.0 / frame.intrinsics.focal_px;
}

TEST(Detection, BoxAheadIsOneObjectWithItsFace) {
  Scene scene{{Box({20, 0}, {4, 6}, 10)}};
  for (double noise : {0.0, 0.05}) {
    RenderOptions options;
    options.noise_sigma_m = noise;
    const DepthFrame frame = Render(scene, At(0, 0, 2), options);
    const DetectionResult r = MustDetect(frame);
    ASSERT_EQ(r.detections.size(), 1u) << "noise " << noise;
    const Detection& d = r.detections[0];
    EXPECT_EQ(d.detection_class, DetectionClass::kObject);
    // The front face is the plane x = 18.
    EXPECT_NEAR(d.face_position_m.x(), 18, 0.1);
    EXPECT_NEAR(d.face_position_m.y(), 0, 0.2);
    EXPECT_NEAR(d.bearing_rad, 0, 0.01);
    EXPECT_NEAR(d.min_distance_m, 18, 0.2);
    EXPECT_GT(d.distance_m, 18);
    EXPECT_LT(d.distance_m, 19.5);
    // 6 m wide at 18 m: 2 atan(3 / 18), to within a pixel at each side.
    EXPECT_NEAR(d.angular_width_rad, 2 * std::atan(3.0 / 18),
                2.5 * PixelAngle(frame));
    EXPECT_GT(d.elevation_rad, 0);  // face centre above the 2 m camera
    EXPECT_GT(d.pixel_count, 500);
    EXPECT_GT(r.ground_px, 0);
    EXPECT_GE(d.min_z_m, DetectionConfig{}.ground_clearance_m);
    EXPECT_FALSE(d.clipped_left || d.clipped_right);
    EXPECT_FALSE(d.clipped_bottom);
  }
}

TEST(Detection, GroundIsNeverDetected) {
  Scene scene;  // ground only
  for (double pitch : {0.0, -0.3, -0.8}) {
    for (double noise : {0.0, 0.1}) {
      RenderOptions options;
      options.noise_sigma_m = noise;
      options.seed = 7;
      const DepthFrame frame = Render(scene, At(5, 5, 3, 1.0, pitch), options);
      const DetectionResult r = MustDetect(frame);
      EXPECT_TRUE(r.detections.empty()) << "pitch " << pitch;
      EXPECT_GT(r.ground_px, 0);
      EXPECT_TRUE(r.corridor_clear);
    }
  }
}

TEST(Detection, GroundWithoutClassChannelIsRemovedByHeight) {
  Scene scene{{Box({15, 0}, {4, 4}, 6)}};
  DepthFrame frame = Render(scene, At(0, 0, 2, 0, -0.2), RenderOptions{});
  frame.pixel_class.clear();
  const DetectionResult r = MustDetect(frame);
  ASSERT_EQ(r.detections.size(), 1u);
  // Without segmentation the box counts as an obstacle, not as ground.
  EXPECT_EQ(r.detections[0].detection_class, DetectionClass::kObstacle);
  EXPECT_NEAR(r.detections[0].face_position_m.x(), 13, 0.1);
  EXPECT_GT(r.ground_px, 1000);
}

TEST(Detection, ObstaclesAreLabelledAndBearingsSigned) {
  Scene scene{{Box({25, 8}, {4, 4}, 8, 0, PixelClass::kObstacle),
               Box({25, -8}, {4, 4}, 8, 0, PixelClass::kObject)}};
  const DetectionResult r = MustDetect(Render(scene, At(0, 0, 2), {}));
  ASSERT_EQ(r.detections.size(), 2u);
  int obstacles = 0, objects = 0;
  for (const Detection& d : r.detections) {
    if (d.detection_class == DetectionClass::kObstacle) {
      ++obstacles;
      EXPECT_GT(d.bearing_rad, 0.2);  // left of the heading (+y)
      EXPECT_NEAR(d.face_position_m.y(), 8, 0.6);
    } else {
      ++objects;
      EXPECT_EQ(d.detection_class, DetectionClass::kObject);
      EXPECT_LT(d.bearing_rad, -0.2);
      EXPECT_NEAR(d.face_position_m.y(), -8, 0.6);
    }
  }
  EXPECT_EQ(obstacles, 1);
  EXPECT_EQ(objects, 1);
}

TEST(Detection, DepthJumpsSeparateClustersOfOneClass) {
  // A low object in front of a tall one of the same class.
  Scene scene{{Box({12, 0}, {2, 4}, 3), Box({30, 0}, {4, 16}, 15)}};
  const DetectionResult r = MustDetect(Render(scene, At(0, 0, 2), {}));
  ASSERT_EQ(r.detections.size(), 2u);
  EXPECT_NEAR(r.detections[0].face_position_m.x(), 11, 0.1);
  EXPECT_NEAR(r.detections[1].face_position_m.x(), 28, 0.2);
  EXPECT_LT(r.detections[0].distance_m, r.detections[1].distance_m);
}

TEST(Detection, SmallClustersAreIgnored) {
  Scene scene{{Box({60, 0}, {0.6, 0.6}, 2.5, 0, PixelClass::kObstacle)}};
  const DepthFrame frame = Render(scene, At(0, 0, 2), {});
  const DetectionResult r = MustDetect(frame);
  EXPECT_TRUE(r.detections.empty());
  EXPECT_GT(r.small_cluster_px, 0);
  DetectionConfig all;
  all.min_cluster_px = 1;
  const DetectionResult r1 = MustDetect(frame, all);
  ASSERT_EQ(r1.detections.size(), 1u);
  EXPECT_EQ(r1.detections[0].pixel_count, r.small_cluster_px);
}

TEST(Detection, FreeDistanceAheadSeesOnlyTheCorridor) {
  // Obstacle straight ahead at 10 m.
  Scene ahead{{Box({11, 0}, {2, 2}, 5, 0, PixelClass::kObstacle)}};
  DetectionResult r = MustDetect(Render(ahead, At(0, 0, 2), {}));
  EXPECT_FALSE(r.corridor_clear);
  EXPECT_NEAR(r.free_distance_ahead_m, 10, 0.05);
  // The same obstacle 6 m to the side: visible, but not in the corridor.
  Scene aside{{Box({11, 6}, {2, 2}, 5, 0, PixelClass::kObstacle)}};
  r = MustDetect(Render(aside, At(0, 0, 2), {}));
  EXPECT_EQ(r.detections.size(), 1u);
  EXPECT_TRUE(r.corridor_clear);
  EXPECT_DOUBLE_EQ(r.free_distance_ahead_m, 100);
  // The ground never blocks, even looking down.
  r = MustDetect(Render(Scene{}, At(0, 0, 1, 0, -0.4), {}));
  EXPECT_TRUE(r.corridor_clear);
}

TEST(Detection, HeadingAndRangeDepthGiveTheSameFace) {
  Scene scene{{Box({0, 20}, {6, 4}, 10, 0.3)}};
  RenderOptions planar;
  RenderOptions range;
  range.depth_kind = DepthKind::kRange;
  const CameraPose pose = At(0, 0, 2, M_PI / 2);
  const DetectionResult a = MustDetect(Render(scene, pose, planar));
  const DetectionResult b = MustDetect(Render(scene, pose, range));
  ASSERT_EQ(a.detections.size(), 1u);
  ASSERT_EQ(b.detections.size(), 1u);
  EXPECT_NEAR(a.detections[0].bearing_rad, 0, 0.05);
  EXPECT_NEAR(
      (a.detections[0].face_position_m - b.detections[0].face_position_m)
          .norm(),
      0, 1e-3);
  EXPECT_NEAR(a.detections[0].distance_m, b.detections[0].distance_m, 1e-3);
}

TEST(Detection, TallObjectNearbyIsClippedAtTheTop) {
  Scene scene{{Box({8, 0}, {4, 30}, 40)}};
  const DetectionResult r = MustDetect(Render(scene, At(0, 0, 2), {}));
  ASSERT_EQ(r.detections.size(), 1u);
  EXPECT_TRUE(r.detections[0].clipped_top);
  EXPECT_TRUE(r.detections[0].clipped_left);
  EXPECT_TRUE(r.detections[0].clipped_right);
}

TEST(Detection, NonFiniteDepthIsNoReturn) {
  Scene scene{{Box({20, 0}, {4, 6}, 10)}};
  DepthFrame frame = Render(scene, At(0, 0, 2), {});
  const DetectionResult clean = MustDetect(frame);
  for (size_t i = 0; i < frame.depth_m.size(); i += 7) {
    frame.depth_m[i] = std::nanf("");
  }
  const DetectionResult r = MustDetect(frame);
  ASSERT_EQ(r.detections.size(), 1u);
  EXPECT_GT(r.no_return_px, clean.no_return_px);
  EXPECT_NEAR(r.detections[0].face_position_m.x(), 18, 0.1);
}

TEST(Detection, MalformedFramesAreRejected) {
  DepthFrame frame = Render(Scene{}, At(0, 0, 2), {});
  frame.depth_m.pop_back();
  absl::StatusOr<DetectionResult> r = Detect(frame, {});
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("depth_m"), std::string::npos);

  frame = Render(Scene{}, At(0, 0, 2), {});
  frame.intrinsics.focal_px = -1;
  r = Detect(frame, {});
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("focal_px"), std::string::npos);

  frame = Render(Scene{}, At(0, 0, 2), {});
  frame.pixel_class.resize(3);
  EXPECT_EQ(Detect(frame, {}).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(Detection, ConfigValidation) {
  EXPECT_TRUE(DetectionConfig{}.Validate().ok());
  DetectionConfig c;
  c.min_cluster_px = 0;
  EXPECT_NE(c.Validate().message().find("min_cluster_px"), std::string::npos);
  c = {};
  c.corridor_half_width_m = std::nan("");
  EXPECT_FALSE(c.Validate().ok());
  c = {};
  c.depth_jump_rel = -1;
  EXPECT_FALSE(c.Validate().ok());
}

}  // namespace
}  // namespace simcov::perception
