// Depth frames of the frontal camera: the paper's pinhole camera (Sec. 5.1,
// f = 1662.8 px, 1920 x 1080 px, alpha_H = 60 deg) sampled at a lower
// resolution by ray casting, with a per-pixel segmentation class and
// optional seeded Gaussian depth noise.
#ifndef SIMCOV_WORLD_DEPTH_CAMERA_H_
#define SIMCOV_WORLD_DEPTH_CAMERA_H_

#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <vector>

#include "world/config.h"
#include "world/geometry.h"
#include "world/ray_caster.h"

namespace simcov::world {

struct CameraPose {
  geo::Vec3 position = geo::Vec3::Zero();  // metres
  double yaw = 0;                          // radians from +x
  double pitch = 0;                        // radians, positive = up

  geo::Vec3 Forward() const;
  geo::Vec3 Right() const;
  geo::Vec3 Down() const;
};

struct DepthFrame {
  int drone_id = 0;
  int64_t tick = 0;
  double sim_time_s = 0;  // seconds
  CameraPose pose;
  int width = 0;               // sampled columns
  int height = 0;              // sampled rows
  double focal_px = 0;         // focal length at the sampled resolution, px
  std::vector<float> depth_m;  // planar depth, row-major; 0 for sky
  std::vector<uint8_t> pixel_class;  // PixelClass per pixel, row-major
  double max_range_m = 0;            // metres
  double noise_stddev_m = 0;         // metres
};

// Called for every pixel with the noise-free hit and its world point.
using PixelVisitor = std::function<void(const RayHit&, const geo::Vec3&)>;

class DepthCamera {
 public:
  // `caster` must outlive the camera.
  DepthCamera(const RayCaster* caster, const WorldConfig& config);

  // Renders a frame from `pose`. `spheres` are other drones (the rendering
  // drone must not be among them). `noise_seed` selects the noise stream.
  void Render(const CameraPose& pose, const std::vector<Sphere>& spheres,
              uint64_t noise_seed, DepthFrame* out,
              const PixelVisitor& visit = nullptr) const;

  // Camera-frame ray (right, down, forward = 1) of sampled pixel (u, v).
  geo::Vec3 PixelRay(int u, int v) const;

 private:
  const RayCaster* caster_;
  int width_;
  int height_;
  double focal_px_;
  double max_range_m_;
  double noise_stddev_m_;
};

// Deterministic 64-bit mixing (SplitMix64) for seeding per drone and tick.
uint64_t MixSeed(uint64_t a, uint64_t b);

}  // namespace simcov::world

#endif  // SIMCOV_WORLD_DEPTH_CAMERA_H_
