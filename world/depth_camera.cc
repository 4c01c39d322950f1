#include "world/depth_camera.h"

#include <cmath>

namespace simcov::world {
namespace {

uint64_t SplitMix(uint64_t* state) {
  uint64_t z = (*state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// Standard normal deviates by Box-Muller on our own generator, so that the
// noise is the same on every standard library.
class Gaussian {
 public:
  explicit Gaussian(uint64_t seed) : state_(seed) {}
  double Next() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = (static_cast<double>(SplitMix(&state_) >> 11) + 1.0) *
                      (1.0 / 9007199254740993.0);
    const double u2 = static_cast<double>(SplitMix(&state_) >> 11) *
                      (1.0 / 9007199254740992.0);
    const double r = std::sqrt(-2 * std::log(u1));
    spare_ = r * std::sin(2 * M_PI * u2);
    has_spare_ = true;
    return r * std::cos(2 * M_PI * u2);
  }

 private:
  uint64_t state_;
  bool has_spare_ = false;
  double spare_ = 0;
};

}  // namespace

uint64_t MixSeed(uint64_t a, uint64_t b) {
  uint64_t s = a ^ (b * 0xD1B54A32D192ED03ull);
  return SplitMix(&s);
}

geo::Vec3 CameraPose::Forward() const {
  return geo::Vec3(std::cos(yaw) * std::cos(pitch),
                   std::sin(yaw) * std::cos(pitch), std::sin(pitch));
}
geo::Vec3 CameraPose::Right() const {
  return geo::Vec3(std::sin(yaw), -std::cos(yaw), 0);
}
geo::Vec3 CameraPose::Down() const { return -Right().cross(Forward()); }

DepthCamera::DepthCamera(const RayCaster* caster, const WorldConfig& config)
    : caster_(caster),
      width_(config.frame_width),
      height_(config.frame_height),
      focal_px_(config.SampledFocalPx()),
      max_range_m_(config.max_range_m),
      noise_stddev_m_(config.depth_noise_stddev_m) {}

geo::Vec3 DepthCamera::PixelRay(int u, int v) const {
  return geo::Vec3((u + 0.5 - width_ / 2.0) / focal_px_,
                   (v + 0.5 - height_ / 2.0) / focal_px_, 1.0);
}

void DepthCamera::Render(const CameraPose& pose,
                         const std::vector<Sphere>& spheres,
                         uint64_t noise_seed, DepthFrame* out,
                         const PixelVisitor& visit) const {
  out->pose = pose;
  out->width = width_;
  out->height = height_;
  out->focal_px = focal_px_;
  out->max_range_m = max_range_m_;
  out->noise_stddev_m = noise_stddev_m_;
  out->depth_m.assign(static_cast<size_t>(width_) * height_, 0.f);
  out->pixel_class.assign(static_cast<size_t>(width_) * height_,
                          static_cast<uint8_t>(PixelClass::kSky));
  const geo::Vec3 f = pose.Forward(), r = pose.Right(), dn = pose.Down();
  const geo::Vec2 origin_xy = pose.position.head<2>();
  // With a level camera every ray of a column has the same ground-plane
  // direction, so the pieces a column can hit are found once per column.
  const bool level = std::abs(pose.pitch) < 1e-12;
  std::vector<int> candidates;
  if (!level) {
    // Every piece within range in any direction.
    for (size_t i = 0; i < caster_->pieces().size(); ++i) {
      const auto& ref = caster_->pieces()[i];
      const Shape& s = caster_->scene().shapes()[ref.shape];
      if (!s.present) continue;
      const Piece& p = s.pieces[ref.piece];
      if ((p.center - origin_xy).norm() <=
          max_range_m_ + p.radius + s.sway.amplitude_m) {
        candidates.push_back(static_cast<int>(i));
      }
    }
  }
  // Drones within range; per column, those near the column's plane.
  std::vector<Sphere> near, column_spheres;
  for (const Sphere& sp : spheres) {
    if ((sp.center - pose.position).norm() <= max_range_m_ + sp.radius_m) {
      near.push_back(sp);
    }
  }
  const std::vector<Sphere>* spheres_here = &near;
  Gaussian noise(noise_seed);
  for (int u = 0; u < width_; ++u) {
    const double x = (u + 0.5 - width_ / 2.0) / focal_px_;
    const geo::Vec3 column = f + x * r;
    if (level) {
      caster_->Candidates(
          origin_xy, column.head<2>(),
          max_range_m_ * column.head<2>().norm() / column.norm(), &candidates);
      const geo::Vec2 dir = column.head<2>().normalized();
      column_spheres.clear();
      for (const Sphere& sp : near) {
        const geo::Vec2 rel = sp.center.head<2>() - origin_xy;
        if (rel.dot(dir) >= -sp.radius_m &&
            std::abs(rel.x() * dir.y() - rel.y() * dir.x()) <= sp.radius_m) {
          column_spheres.push_back(sp);
        }
      }
      spheres_here = &column_spheres;
    }
    for (int v = 0; v < height_; ++v) {
      const double y = (v + 0.5 - height_ / 2.0) / focal_px_;
      const geo::Vec3 dir = column + y * dn;
      const double max_t = max_range_m_ / dir.norm();
      const RayHit hit = caster_->CastSome(pose.position, dir, max_t,
                                           candidates, *spheres_here);
      const size_t idx = static_cast<size_t>(v) * width_ + u;
      if (!hit.hit()) {
        if (visit) visit(hit, pose.position);
        continue;
      }
      // dir has unit forward component, so t is the planar depth.
      double depth = hit.t;
      if (noise_stddev_m_ > 0) {
        depth = std::max(0.01, depth + noise_stddev_m_ * noise.Next());
      }
      out->depth_m[idx] = static_cast<float>(depth);
      out->pixel_class[idx] = static_cast<uint8_t>(hit.cls);
      if (visit) visit(hit, pose.position + hit.t * dir);
    }
  }
}

}  // namespace simcov::world
