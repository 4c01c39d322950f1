#include "services/perception/core/testing/synthetic_scene.h"

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <random>

namespace simcov::perception::testing {
namespace {

double Cross(const Vec2& a, const Vec2& b) {
  return a.x() * b.y() - a.y() * b.x();
}

// Nearest hit distance along unit ray `dir` from `origin` with `prism`, or
// infinity.
double HitPrism(const Prism& prism, const Vec3& origin, const Vec3& dir) {
  double best = std::numeric_limits<double>::infinity();
  const Vec2 o = origin.head<2>();
  const Vec2 d = dir.head<2>();
  const size_t n = prism.footprint.size();
  for (size_t i = 0; i < n; ++i) {
    const Vec2& a = prism.footprint[i];
    const Vec2 e = prism.footprint[(i + 1) % n] - a;
    const double denom = Cross(d, e);
    if (std::abs(denom) < 1e-12) continue;
    const double t = Cross(a - o, e) / denom;
    const double s = Cross(a - o, d) / denom;
    if (t <= 0 || s < 0 || s > 1) continue;
    const double z = origin.z() + t * dir.z();
    if (z < 0 || z > prism.height_m) continue;
    best = std::min(best, t);
  }
  if (std::abs(dir.z()) > 1e-12) {
    const double t = (prism.height_m - origin.z()) / dir.z();
    if (t > 0 && t < best) {
      const Vec3 p = origin + t * dir;
      if (geo::PointInPolygon(prism.footprint, p.head<2>())) best = t;
    }
  }
  return best;
}

}  // namespace

Intrinsics MakeIntrinsics(const RenderOptions& options) {
  Intrinsics k;
  k.width_px = options.width_px;
  k.height_px = options.height_px;
  k.focal_px = (options.width_px / 2.0) / std::tan(options.hfov_rad / 2);
  k.cx_px = options.width_px / 2.0;
  k.cy_px = options.height_px / 2.0;
  return k;
}

DepthFrame Render(const Scene& scene, const CameraPose& pose,
                  const RenderOptions& options) {
  DepthFrame frame;
  frame.pose = pose;
  frame.intrinsics = MakeIntrinsics(options);
  frame.depth_kind = options.depth_kind;
  frame.max_range_m = options.max_range_m;
  const int w = options.width_px;
  const int h = options.height_px;
  frame.depth_m.assign(static_cast<size_t>(w) * h, 0.0f);
  frame.pixel_class.assign(static_cast<size_t>(w) * h, PixelClass::kSky);
  const double cy = std::cos(pose.yaw_rad), sy = std::sin(pose.yaw_rad);
  const double cp = std::cos(pose.pitch_rad), sp = std::sin(pose.pitch_rad);
  const Vec3 forward(cp * cy, cp * sy, sp);
  const Vec3 right(sy, -cy, 0);
  const Vec3 up = right.cross(forward);
  std::mt19937_64 rng(options.seed);
  std::normal_distribution<double> noise(0, 1);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const Vec3 ray =
          forward +
          (u + 0.5 - frame.intrinsics.cx_px) / frame.intrinsics.focal_px *
              right -
          (v + 0.5 - frame.intrinsics.cy_px) / frame.intrinsics.focal_px * up;
      const Vec3 dir = ray.normalized();
      double best = std::numeric_limits<double>::infinity();
      PixelClass cls = PixelClass::kSky;
      if (scene.ground && dir.z() < 0) {
        best = -pose.position_m.z() / dir.z();
        cls = PixelClass::kGround;
      }
      for (const Prism& prism : scene.prisms) {
        const double t = HitPrism(prism, pose.position_m, dir);
        if (t < best) {
          best = t;
          cls = prism.pixel_class;
        }
      }
      const size_t i = static_cast<size_t>(v) * w + u;
      frame.pixel_class[i] = cls;
      if (!std::isfinite(best) || best >= options.max_range_m) {
        frame.depth_m[i] = 0.0f;  // no return, as the world renders it
        frame.pixel_class[i] = PixelClass::kSky;
        continue;
      }
      double depth = best;
      if (options.depth_kind == DepthKind::kPlanar) depth = best / ray.norm();
      if (options.noise_sigma_m > 0)
        depth += options.noise_sigma_m * noise(rng);
      frame.depth_m[i] = static_cast<float>(depth);
    }
  }
  return frame;
}

std::vector<Vec3> SampleWalls(const Prism& prism,
                              const WallSampling& sampling) {
  std::vector<Vec3> points;
  std::mt19937_64 rng(sampling.seed);
  std::normal_distribution<double> noise(0, 1);
  const size_t n = prism.footprint.size();
  const int rows =
      std::max(1, static_cast<int>(prism.height_m / sampling.spacing_m));
  int index = 0;
  for (size_t i = 0; i < n; ++i) {
    const Vec2& a = prism.footprint[i];
    const Vec2& b = prism.footprint[(i + 1) % n];
    const double length = (b - a).norm();
    const Vec2 dir = (b - a) / length;
    const int columns =
        std::max(1, static_cast<int>(length / sampling.spacing_m));
    for (int c = 0; c <= columns; ++c) {
      const Vec2 base = a + dir * (length * c / columns);
      for (int r = 0; r <= rows; ++r) {
        const double z = prism.height_m * r / rows;
        // The wall's position at this sample's time: a sinusoid over the
        // sampling order, as a wall seen over several sway periods.
        const double sway = sampling.sway_amplitude_m * (z / prism.height_m) *
                            std::sin(0.37 * index++);
        const Vec2 shift = sway * Vec2(std::cos(sampling.sway_direction_rad),
                                       std::sin(sampling.sway_direction_rad));
        Vec3 p(base.x() + shift.x(), base.y() + shift.y(), z);
        if (sampling.noise_sigma_m > 0) {
          p +=
              sampling.noise_sigma_m * Vec3(noise(rng), noise(rng), noise(rng));
        }
        points.push_back(p);
      }
    }
  }
  return points;
}

std::vector<Vec3> LoopViewpoints(const Prism& prism, double standoff_m,
                                 double altitude_m, double step_m,
                                 std::vector<double>* yaws_rad) {
  std::vector<Vec3> viewpoints;
  const size_t n = prism.footprint.size();
  for (size_t i = 0; i < n; ++i) {
    const Vec2& a = prism.footprint[i];
    const Vec2& b = prism.footprint[(i + 1) % n];
    const double length = (b - a).norm();
    const Vec2 dir = (b - a) / length;
    const Vec2 normal(dir.y(), -dir.x());
    const int steps = std::max(1, static_cast<int>(length / step_m));
    for (int s = 0; s < steps; ++s) {
      const Vec2 p =
          a + dir * (length * (s + 0.5) / steps) + standoff_m * normal;
      viewpoints.emplace_back(p.x(), p.y(), altitude_m);
      if (yaws_rad) yaws_rad->push_back(std::atan2(-normal.y(), -normal.x()));
    }
  }
  // Back at the start: the loop is closed.
  viewpoints.push_back(viewpoints.front());
  if (yaws_rad) yaws_rad->push_back(yaws_rad->front());
  return viewpoints;
}

}  // namespace simcov::perception::testing
