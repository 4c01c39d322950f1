// Synthetic scenes with known answers for perception tests and benchmarks:
// extruded polygons on a ground plane, rendered into depth frames by exact
// ray casting, and point sets sampled on their walls.
#ifndef SIMCOV_SERVICES_PERCEPTION_CORE_TESTING_SYNTHETIC_SCENE_H_
#define SIMCOV_SERVICES_PERCEPTION_CORE_TESTING_SYNTHETIC_SCENE_H_

#include <cstdint>
#include <vector>

#include "services/perception/core/depth_frame.h"
#include "world/geometry.h"

namespace simcov::perception::testing {

// A vertical prism: counter-clockwise footprint extruded from z = 0.
struct Prism {
  geo::Polygon footprint;  // m
  double height_m = 0;
  PixelClass pixel_class = PixelClass::kObject;
};

struct Scene {
  std::vector<Prism> prisms;
  bool ground = true;  // render the ground plane z = 0
};

struct RenderOptions {
  int width_px = 160;  // the world's default frame size
  int height_px = 90;
  double hfov_rad = M_PI / 3;  // alpha_H, radians
  double max_range_m = 100;
  double noise_sigma_m = 0;  // Gaussian depth noise, m
  uint64_t seed = 1;
  DepthKind depth_kind = DepthKind::kPlanar;  // as the world renders
};

// Intrinsics of `options` (principal point at the image centre).
Intrinsics MakeIntrinsics(const RenderOptions& options);

// Renders `scene` from `pose`. Pixels without a hit within max_range_m
// (Euclidean) are kSky with depth 0.
DepthFrame Render(const Scene& scene, const CameraPose& pose,
                  const RenderOptions& options);

struct WallSampling {
  double spacing_m = 0.25;   // grid spacing along and up each wall, m
  double noise_sigma_m = 0;  // Gaussian noise on every coordinate, m
  // The prism shears like the world's swaying shapes: the top moves by up
  // to this along sway_direction_rad, linearly less towards the ground (a
  // sinusoid over the sampling order), m.
  double sway_amplitude_m = 0;
  double sway_direction_rad = 0.6;  // radians from +x
  uint64_t seed = 1;
};

// Points on every wall of `prism`, world frame, m.
std::vector<Vec3> SampleWalls(const Prism& prism, const WallSampling& sampling);

// One drone position per `step_m` of perimeter, `standoff_m` out along the
// wall normals at `altitude_m`, in counter-clockwise order and ending where
// it started; `yaws_rad` receives the heading looking at the wall.
std::vector<Vec3> LoopViewpoints(const Prism& prism, double standoff_m,
                                 double altitude_m, double step_m,
                                 std::vector<double>* yaws_rad);

}  // namespace simcov::perception::testing

#endif  // SIMCOV_SERVICES_PERCEPTION_CORE_TESTING_SYNTHETIC_SCENE_H_
