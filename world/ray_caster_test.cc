#include "world/ray_caster.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "world/collision_scene.h"
#include "world/config.h"
#include "world/depth_camera.h"
#include "world/scenario.h"

namespace simcov::world {
namespace {

// One 10 x 40 m box, 20 m high, whose west wall is the plane x = 25, and a
// 2 x 2 m obstacle pole at (-20, 0).
ScenarioSpec BoxScenario() {
  ScenarioSpec s;
  s.source = "test";
  ObjectSpec box;
  box.id = "box";
  box.footprint = geo::BoxFootprint({30, 0}, {10, 40}, 0);
  box.height_m = 20;
  s.objects.push_back(box);
  ObjectSpec pole;
  pole.footprint = geo::BoxFootprint({-20, 0}, {2, 2}, 0);
  pole.height_m = 30;
  s.obstacles.push_back(pole);
  return s;
}

TEST(RayCasterTest, AnalyticDepthAgainstAKnownBox) {
  const ScenarioSpec spec = BoxScenario();
  SceneModel scene(spec);
  RayCaster caster(&scene);
  // Straight at the west wall (x = 25) from x = 5.
  RayHit h = caster.Cast({5, 3, 10}, {1, 0, 0}, 100);
  ASSERT_TRUE(h.hit());
  EXPECT_NEAR(h.t, 20, 1e-12);
  EXPECT_EQ(h.cls, PixelClass::kObject);
  EXPECT_EQ(h.shape, 0);
  EXPECT_EQ(h.wall, 3);  // BoxFootprint edge 3 is the west side
  EXPECT_FALSE(h.roof);
  // Oblique in the ground plane: hits x = 25 at y = 3 + 10.
  h = caster.Cast({5, 3, 10}, {1, 0.5, 0}, 100);
  EXPECT_NEAR(h.t, 20, 1e-12);
  EXPECT_EQ(h.wall, 3);
  // Down onto the roof from above.
  h = caster.Cast({30, 5, 50}, {0, 0, -1}, 100);
  EXPECT_NEAR(h.t, 30, 1e-12);
  EXPECT_TRUE(h.roof);
  // Over the roof onto the ground behind: from (5, 0, 25) along (1, 0, -0.5)
  // the ray is at z = 22.5 at x = 10 ... passes above x in [25, 35]? At x=25
  // z = 15 < 20, so it hits the wall at t = 20.
  h = caster.Cast({5, 0, 25}, {1, 0, -0.5}, 100);
  EXPECT_NEAR(h.t, 20, 1e-12);
  EXPECT_EQ(h.wall, 3);
  // Ground in front of it.
  h = caster.Cast({0, 0, 10}, {1, 0, -1}, 100);
  EXPECT_NEAR(h.t, 10, 1e-12);
  EXPECT_EQ(h.cls, PixelClass::kGround);
  // Obstacle.
  h = caster.Cast({0, 0, 10}, {-1, 0, 0}, 100);
  EXPECT_NEAR(h.t, 19, 1e-12);
  EXPECT_EQ(h.cls, PixelClass::kObstacle);
  // Nothing within range.
  EXPECT_FALSE(caster.Cast({0, 0, 10}, {0, 1, 0.1}, 50).hit());
  // Drone sphere in front of the wall.
  h = caster.Cast({5, 3, 10}, {1, 0, 0}, 100, {{{15, 3, 10}, 0.5, 7}});
  EXPECT_NEAR(h.t, 9.5, 1e-12);
  EXPECT_EQ(h.cls, PixelClass::kDrone);
  EXPECT_EQ(h.drone_id, 7);
}

TEST(RayCasterTest, SwayShearsTheWalls) {
  ScenarioSpec spec = BoxScenario();
  spec.objects[0].sway = {1.0, 8.0, 180};  // top moves towards -x
  SceneModel scene(spec);
  scene.Update(2.0);  // quarter period: full amplitude
  RayCaster caster(&scene);
  // At z = 10 (half height) the west wall is displaced by 0.5 m towards -x.
  EXPECT_NEAR(caster.Cast({5, 0, 10}, {1, 0, 0}, 100).t, 19.5, 1e-9);
  EXPECT_NEAR(caster.Cast({5, 0, 0.001}, {1, 0, 0}, 100).t, 20, 1e-4);
  EXPECT_NEAR(caster.Cast({5, 0, 20}, {1, 0, 0}, 100).t, 19, 1e-9);
}

TEST(RayCasterTest, AppearingObjectIsAbsentBeforeItsTime) {
  ScenarioSpec spec = BoxScenario();
  spec.objects[0].appears_at_s = 10;
  SceneModel scene(spec);
  RayCaster caster(&scene);
  EXPECT_FALSE(caster.Cast({5, 0, 10}, {1, 0, 0}, 100).hit());
  scene.Update(10);
  EXPECT_NEAR(caster.Cast({5, 0, 10}, {1, 0, 0}, 100).t, 20, 1e-12);
}

TEST(RayCasterTest, DepthFrameCentreIsPlanarDistance) {
  const ScenarioSpec spec = BoxScenario();
  SceneModel scene(spec);
  RayCaster caster(&scene);
  WorldConfig config;
  DepthCamera camera(&caster, config);
  DepthFrame frame;
  camera.Render({{5, 0, 10}, 0, 0}, {}, 1, &frame);
  ASSERT_EQ(frame.width, 160);
  ASSERT_EQ(frame.height, 90);
  EXPECT_NEAR(frame.focal_px, 1662.8 * 160 / 1920, 1e-9);
  // Every pixel that sees the flat west wall has planar depth 20 m.
  int wall = 0;
  for (size_t i = 0; i < frame.depth_m.size(); ++i) {
    if (frame.pixel_class[i] == static_cast<uint8_t>(PixelClass::kObject)) {
      EXPECT_NEAR(frame.depth_m[i], 20.0, 1e-4);
      ++wall;
    }
  }
  // The wall spans +-20 m at 20 m: wider than the 60 degree view; its top
  // at z = 20 is 10 m above the camera, the image's top edge 20 * 0.325.
  EXPECT_GT(wall, 160 * 80);
  // Looking north, away from the box, the bottom rows see the ground: the
  // planar depth of row v is 10 / y(v).
  camera.Render({{5, 0, 10}, M_PI / 2, 0}, {}, 1, &frame);
  const int v = 89, u = 80;
  const geo::Vec3 ray = camera.PixelRay(u, v);
  EXPECT_EQ(frame.pixel_class[v * 160 + u],
            static_cast<uint8_t>(PixelClass::kGround));
  EXPECT_NEAR(frame.depth_m[v * 160 + u], 10 / ray.y(), 1e-3);
}

TEST(RayCasterTest, DepthNoiseIsSeeded) {
  const ScenarioSpec spec = BoxScenario();
  SceneModel scene(spec);
  RayCaster caster(&scene);
  WorldConfig config;
  config.depth_noise_stddev_m = 0.1;
  DepthCamera camera(&caster, config);
  DepthFrame a, b, c;
  camera.Render({{5, 0, 10}, 0, 0}, {}, 42, &a);
  camera.Render({{5, 0, 10}, 0, 0}, {}, 42, &b);
  camera.Render({{5, 0, 10}, 0, 0}, {}, 43, &c);
  EXPECT_EQ(a.depth_m, b.depth_m);
  EXPECT_NE(a.depth_m, c.depth_m);
  double sum = 0, sum2 = 0;
  int n = 0;
  for (size_t i = 0; i < a.depth_m.size(); ++i) {
    if (a.pixel_class[i] != static_cast<uint8_t>(PixelClass::kObject)) continue;
    const double e = a.depth_m[i] - 20.0;
    sum += e;
    sum2 += e * e;
    ++n;
  }
  EXPECT_NEAR(sum / n, 0, 0.01);
  EXPECT_NEAR(std::sqrt(sum2 / n), 0.1, 0.01);
}

TEST(RayCasterTest, PitchedCameraMatchesPerRayCasts) {
  absl::StatusOr<ScenarioSpec> spec =
      LoadScenarioFile(std::string(SIMCOV_SOURCE_DIR) + "/scenarios/b.yaml");
  ASSERT_TRUE(spec.ok()) << spec.status();
  SceneModel scene(*spec);
  RayCaster caster(&scene);
  WorldConfig config;
  DepthCamera camera(&caster, config);
  for (double pitch : {0.0, -0.3}) {
    DepthFrame f;
    const CameraPose pose{{10, -10, 15}, -0.6, pitch};
    camera.Render(pose, {}, 1, &f);
    int objects = 0;
    for (int v = 0; v < f.height; v += 7) {
      for (int u = 0; u < f.width; u += 5) {
        const geo::Vec3 c = camera.PixelRay(u, v);
        const geo::Vec3 dir =
            pose.Forward() + c.x() * pose.Right() + c.y() * pose.Down();
        const RayHit h =
            caster.Cast(pose.position, dir, config.max_range_m / dir.norm());
        const size_t i = static_cast<size_t>(v) * f.width + u;
        EXPECT_EQ(f.pixel_class[i], static_cast<uint8_t>(h.cls));
        if (h.hit()) {
          EXPECT_NEAR(f.depth_m[i], h.t, 1e-4);
        }
        objects += h.cls == PixelClass::kObject;
      }
    }
    EXPECT_GT(objects, 0) << "pitch " << pitch;
  }
}

TEST(RayCasterTest, AgreesWithBulletRayTestInScenarioB) {
  absl::StatusOr<ScenarioSpec> spec =
      LoadScenarioFile(std::string(SIMCOV_SOURCE_DIR) + "/scenarios/b.yaml");
  ASSERT_TRUE(spec.ok()) << spec.status();
  SceneModel scene(*spec);
  RayCaster caster(&scene);
  std::unique_ptr<CollisionScene> bullet = CollisionScene::Create(&scene);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> xy(-110, 110), z(1, 45), d(-1, 1);
  int hits = 0, far = 0;
  for (int i = 0; i < 2000; ++i) {
    const geo::Vec3 o(xy(rng), xy(rng), z(rng));
    bool inside = false;
    for (const Shape& s : scene.shapes()) {
      inside |=
          geo::PointInPolygon(s.footprint, o.head<2>()) && o.z() <= s.height_m;
    }
    if (inside) continue;
    const geo::Vec3 dir =
        geo::Vec3(d(rng), d(rng), d(rng) * 0.5).normalized() * 150;
    const RayHit h = caster.Cast(o, dir, 1.0);
    int shape = -2;
    const double frac = bullet->RayTest(o, o + dir, &shape);
    if (!h.hit()) {
      EXPECT_GT(frac, 1) << i;
      continue;
    }
    ++hits;
    // Bullet casts rays against convex hulls iteratively (GJK) with a 1 cm
    // margin in float precision: nearly all within 5 cm, grazing ones 30 cm.
    const double diff = std::abs(frac - h.t) * 150;
    EXPECT_LT(diff, 0.3) << i;
    far += diff > 0.05;
    EXPECT_EQ(shape, h.cls == PixelClass::kGround ? -1 : h.shape) << i;
  }
  EXPECT_GT(hits, 500);
  EXPECT_LT(far, hits / 50);
}

TEST(CollisionSceneTest, DistanceToGeometry) {
  const ScenarioSpec spec = BoxScenario();
  SceneModel scene(spec);
  std::unique_ptr<CollisionScene> bullet = CollisionScene::Create(&scene);
  int shape = -1;
  EXPECT_NEAR(bullet->NearestWithin({23, 0, 10}, 3, &shape), 2.0, 0.02);
  EXPECT_EQ(shape, 0);
  EXPECT_EQ(bullet->NearestWithin({20, 0, 10}, 3, nullptr),
            std::numeric_limits<double>::infinity());
  EXPECT_LT(bullet->NearestWithin({25.2, 0, 10}, 3, nullptr), 0.5);
}

}  // namespace
}  // namespace simcov::world
