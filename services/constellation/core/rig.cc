#include "services/constellation/core/rig.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/container/inlined_vector.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace simcov::constellation {
namespace {

using geo::Vec2;
using geo::Vec3;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMinDepthM = 1e-3;
constexpr double kPenalty = 1e6;

double Cross(const Vec2& a, const Vec2& b) {
  return a.x() * b.y() - a.y() * b.x();
}

// Largest e >= 0 with alpha + beta e <= 0 for every (alpha, beta) given;
// 0 when already violated at e = 0.
struct MaxExpansion {
  double value = kInf;
  void Add(double alpha, double beta) {
    if (alpha > 0) {
      value = 0;
    } else if (beta > 0) {
      value = std::min(value, -alpha / beta);
    }
  }
};

}  // namespace

double DistanceToPrism(const Prism& prism, const Vec3& p) {
  const Vec2 xy(p.x(), p.y());
  double dxy;
  bool inside = false;
  if (prism.footprint.size() == 2) {
    dxy = geo::DistanceToSegment(prism.footprint[0], prism.footprint[1], xy);
  } else {
    inside = geo::PointInPolygon(prism.footprint, xy);
    dxy = inside ? 0 : geo::DistanceToBoundary(prism.footprint, xy);
  }
  const double dz =
      std::max({0.0, p.z() - prism.z_max_m, prism.z_min_m - p.z()});
  if (inside && dz == 0) return 0;
  return std::hypot(dxy, dz);
}

bool SegmentHitsPrism(const Prism& prism, const Vec3& a, const Vec3& b) {
  const Vec2 a2(a.x(), a.y()), d2(b.x() - a.x(), b.y() - a.y());
  auto z_at = [&](double t) { return a.z() + t * (b.z() - a.z()); };
  const size_t n = prism.footprint.size();
  absl::InlinedVector<double, 16> ts = {0.0, 1.0};
  const size_t edges = n == 2 ? 1 : n;
  for (size_t i = 0; i < edges; ++i) {
    const Vec2 c = prism.footprint[i], e = prism.footprint[(i + 1) % n] - c;
    const double den = Cross(d2, e);
    if (std::abs(den) < 1e-15) continue;
    const double t = Cross(c - a2, e) / den;
    const double s = Cross(c - a2, d2) / den;
    if (t < 0 || t > 1 || s < 0 || s > 1) continue;
    if (n == 2) {
      const double z = z_at(t);
      if (z >= prism.z_min_m && z <= prism.z_max_m) return true;
    }
    ts.push_back(t);
  }
  if (n == 2) return false;
  std::sort(ts.begin(), ts.end());
  for (size_t i = 0; i + 1 < ts.size(); ++i) {
    const double t0 = ts[i], t1 = ts[i + 1];
    if (t1 - t0 < 1e-12) continue;
    const double tm = (t0 + t1) / 2;
    if (!geo::PointInPolygon(prism.footprint, a2 + tm * d2)) continue;
    const double z_lo = std::min(z_at(t0), z_at(t1));
    const double z_hi = std::max(z_at(t0), z_at(t1));
    if (z_lo < prism.z_max_m && z_hi > prism.z_min_m) return true;
  }
  return false;
}

Scene MakeScene(const geo::ObjectModel& object,
                const std::vector<geo::Wall>& walls,
                const Surroundings& surroundings) {
  Scene scene;
  if (object.footprint.size() >= 3 && object.height_m > 0) {
    const geo::Polygon fp = geo::MakeCounterClockwise(object.footprint);
    bool convex = true;
    for (size_t i = 0; i < fp.size(); ++i) {
      const Vec2 a = fp[(i + 1) % fp.size()] - fp[i];
      const Vec2 b = fp[(i + 2) % fp.size()] - fp[(i + 1) % fp.size()];
      if (Cross(a, b) < 0) convex = false;
    }
    // Explicit walls may differ from the footprint; test them all then.
    if (convex && object.walls.empty()) scene.convex_object = 0;
    scene.solids.push_back({fp, 0.0, object.height_m});
  }
  if (!object.walls.empty()) {
    for (const geo::Wall& w : walls) {
      scene.solids.push_back(
          {{w.start, w.end}, w.base_z_m, w.base_z_m + w.height_m});
    }
  }
  for (const Obstacle& o : surroundings.others) {
    scene.solids.push_back({o.footprint, 0.0, o.height_m});
  }
  scene.has_bounds = surroundings.has_bounds;
  scene.bounds_min = surroundings.bounds_min;
  scene.bounds_max = surroundings.bounds_max;
  return scene;
}

std::string ViolationReason(Violation v, const Options& options,
                            double delta_px_per_m) {
  switch (v) {
    case kViewViolation:
      return absl::StrFormat(
          "the partition does not fit into every image at delta = %.6g px/m",
          delta_px_per_m);
    case kOverlapViolation:
      return "neighbouring images cannot overlap by 50 %";
    case kSeparationViolation:
      return absl::StrFormat(
          "baselines of at least the drone separation %.6g m do not fit with "
          "50 %% overlap at delta = %.6g px/m",
          options.drone_separation_m, delta_px_per_m);
    case kSafeDistanceViolation:
      return absl::StrFormat(
          "no room for the safe distance of %.6g m between the surface and "
          "the object or a neighbouring building or obstacle",
          options.safe_distance_m);
    case kBoundsViolation:
      return "the viewpoints would leave the area bounds";
    case kOcclusionViolation:
      return "a known building or obstacle occludes the partition";
    case kViolationCount:
      break;
  }
  return "infeasible";
}

double CameraPose::YawRad() const { return std::atan2(axis.y(), axis.x()); }
double CameraPose::PitchRad() const {
  return std::asin(std::clamp(axis.z(), -1.0, 1.0)) + 0.0;  // no -0
}

Vec3 Project(const geo::Camera& camera, const CameraPose& pose, const Vec3& p) {
  const Vec3 q = p - pose.position;
  const double z = q.dot(pose.axis);
  return Vec3(camera.focal_px * q.dot(pose.right) / z,
              camera.focal_px * q.dot(pose.up) / z, z);
}

double Evaluation::TotalViolation() const {
  double sum = 0;
  for (double v : violation) sum += v;
  return sum;
}

Violation Evaluation::Dominant() const {
  return static_cast<Violation>(
      std::max_element(violation.begin(), violation.end()) - violation.begin());
}

RigProblem::RigProblem(const PartitionGeom& partition, const Options& options,
                       const Layout& layout, const Scene* scene)
    : partition_(partition),
      options_(options),
      scene_(scene),
      k_(options.k),
      nominal_m_(layout.distance_m) {
  const geo::Camera& cam = options.camera;
  width_m_ = cam.FootprintWidthM(nominal_m_);
  image_area_m2_ = width_m_ * cam.FootprintHeightM(nominal_m_);
  de_ref_m_ = nominal_m_ * nominal_m_ * options.epsilon_d_px /
              (layout.width_m * cam.focal_px);
  const bool relaxed = options.Relaxed();
  gap_vars_ = k_ >= 2 ? (relaxed ? k_ - 1 : 1) : 0;
  const double closest = nominal_m_ * (1 - options.relax_distance_fraction);
  distance_vars_ = relaxed && options.relax_distance_fraction > 0 ? k_ : 0;
  lower_.push_back(-width_m_ / 2);
  upper_.push_back(width_m_ / 2);
  for (int i = 0; i < gap_vars_; ++i) {
    lower_.push_back(0.01 * width_m_);
    upper_.push_back(width_m_);
  }
  for (int i = 0; i < distance_vars_; ++i) {
    lower_.push_back(closest);
    upper_.push_back(nominal_m_);
  }
  for (const Piece& piece : partition.pieces) {
    samples_.push_back(piece.At(0, 0));
    samples_.push_back(piece.At(piece.len_u_m, 0));
    samples_.push_back(piece.At(piece.len_u_m, piece.len_v_m));
    samples_.push_back(piece.At(0, piece.len_v_m));
    samples_.push_back(piece.At(piece.len_u_m / 2, piece.len_v_m / 2));
    sample_normals_.resize(samples_.size(), piece.u.cross(piece.v));
  }
}

void RigProblem::Decode(const std::vector<double>& x, Values* offsets_m,
                        Values* distances_m) const {
  offsets_m->assign(k_, 0.0);
  distances_m->assign(k_, nominal_m_);
  Values gaps(std::max(0, k_ - 1), 0.0);
  for (int i = 0; i + 1 < k_; ++i) {
    gaps[i] = x[1 + (gap_vars_ == 1 ? 0 : i)];
  }
  double span = 0;
  for (double g : gaps) span += g;
  (*offsets_m)[0] = x[0] - span / 2;
  for (int i = 1; i < k_; ++i) {
    (*offsets_m)[i] = (*offsets_m)[i - 1] + gaps[i - 1];
  }
  for (int i = 0; i < distance_vars_; ++i) {
    (*distances_m)[i] = x[1 + gap_vars_ + i];
  }
}

std::vector<double> RigProblem::Symmetrised(
    const std::vector<double>& x) const {
  std::vector<double> y = x;
  if (gap_vars_ > 1) {
    for (int i = 1; i < gap_vars_; ++i) y[1 + i] = y[1];
  }
  for (int i = 1; i < distance_vars_; ++i) {
    y[1 + gap_vars_ + i] = y[1 + gap_vars_];
  }
  return y;
}

std::vector<double> RigProblem::SymmetricStart(
    const std::vector<double>& x) const {
  std::vector<double> y = x;
  if (gap_vars_ > 1) {
    double mean = 0;
    for (int i = 0; i < gap_vars_; ++i) mean += x[1 + i];
    y[1] = mean / gap_vars_;
  }
  if (distance_vars_ > 0) {
    double far = 0;
    for (int i = 0; i < distance_vars_; ++i) {
      far = std::max(far, x[1 + gap_vars_ + i]);
    }
    y[1 + gap_vars_] = far;
  }
  return Symmetrised(y);
}

absl::InlinedVector<CameraPose, kMaxK> RigProblem::Poses(
    const std::vector<double>& x) const {
  Values offsets, distances;
  Decode(x, &offsets, &distances);
  absl::InlinedVector<CameraPose, kMaxK> poses(k_);
  for (int i = 0; i < k_; ++i) {
    CameraPose& p = poses[i];
    p.axis = partition_.axis;
    p.right = partition_.right;
    p.up = partition_.Up();
    p.distance_m = distances[i];
    p.position = partition_.target + offsets[i] * partition_.right -
                 distances[i] * partition_.axis;
  }
  return poses;
}

Evaluation RigProblem::Evaluate(const std::vector<double>& x) const {
  const geo::Camera& cam = options_.camera;
  const double half_w = cam.width_px / 2, half_h = cam.height_px / 2;
  const double f = cam.focal_px;
  Values offsets, distances;
  Decode(x, &offsets, &distances);
  const absl::InlinedVector<CameraPose, kMaxK> poses = Poses(x);
  Evaluation ev;

  // Eq. (3): every partition point inside every image.
  for (const CameraPose& pose : poses) {
    for (const Vec3& s : samples_) {
      const Vec3 q = s - pose.position;
      const double z = q.dot(pose.axis);
      if (z < kMinDepthM) {
        ev.violation[kViewViolation] += 1 + (kMinDepthM - z) / width_m_;
        continue;
      }
      ev.violation[kViewViolation] +=
          std::max(0.0, std::abs(f * q.dot(pose.right) / z) - half_w) /
              cam.width_px +
          std::max(0.0, std::abs(f * q.dot(pose.up) / z) - half_h) /
              cam.height_px;
    }
  }

  // J_as: the symmetric margins by which every piece can grow along its u
  // (eps_u) and v (eps_v) axes and stay inside every image.
  MaxExpansion eps_u, eps_v;
  for (const CameraPose& pose : poses) {
    for (const Piece& piece : partition_.pieces) {
      for (int axis = 0; axis < 2; ++axis) {
        MaxExpansion& m = axis == 0 ? eps_u : eps_v;
        const Vec3 dir = axis == 0 ? piece.u : piece.v;
        for (int end = 0; end < 2; ++end) {
          for (int other = 0; other < 2; ++other) {
            const double a =
                axis == 0 ? end * piece.len_u_m : other * piece.len_u_m;
            const double b =
                axis == 0 ? other * piece.len_v_m : end * piece.len_v_m;
            const Vec3 q = piece.At(a, b) - pose.position;
            const Vec3 e = end == 0 ? -dir : dir;
            const double x0 = q.dot(pose.right), xe = e.dot(pose.right);
            const double y0 = q.dot(pose.up), ye = e.dot(pose.up);
            const double z0 = q.dot(pose.axis), ze = e.dot(pose.axis);
            m.Add(f * x0 - half_w * z0, f * xe - half_w * ze);
            m.Add(-f * x0 - half_w * z0, -f * xe - half_w * ze);
            m.Add(f * y0 - half_h * z0, f * ye - half_h * ze);
            m.Add(-f * y0 - half_h * z0, -f * ye - half_h * ze);
            m.Add(kMinDepthM - z0, -ze);
          }
        }
      }
    }
  }
  const double eu = std::min(eps_u.value, width_m_);
  const double evv = std::min(eps_v.value, width_m_);
  for (const Piece& piece : partition_.pieces) {
    ev.additional_area_m2 +=
        (piece.len_u_m + 2 * eu) * (piece.len_v_m + 2 * evv) - piece.AreaM2();
  }

  // Neighbouring pairs: J_de, J_me, overlap; every pair: separation.
  for (int i = 0; i + 1 < k_; ++i) {
    const int j = i + 1;
    const double b = std::max(offsets[j] - offsets[i], 1e-9);
    ev.baselines_m.push_back((poses[j].position - poses[i].position).norm());
    const double y = (distances[i] + distances[j]) / 2;
    ev.depth_error_m += y * y * options_.epsilon_d_px / (b * f);
    const Vec3 ri = (partition_.target - poses[i].position).normalized();
    const Vec3 rj = (partition_.target - poses[j].position).normalized();
    const double gamma = std::acos(std::clamp(ri.dot(rj), -1.0, 1.0));
    ev.matching_error +=
        (1 - std::exp(-options_.match_b_per_rad * gamma)) / options_.match_a;
    const double wi = cam.FootprintWidthM(distances[i]);
    const double wj = cam.FootprintWidthM(distances[j]);
    const double overlap = std::min(offsets[i] + wi / 2, offsets[j] + wj / 2) -
                           std::max(offsets[i] - wi / 2, offsets[j] - wj / 2);
    ev.violation[kOverlapViolation] +=
        std::max(0.0,
                 options_.min_overlap_fraction * std::max(wi, wj) - overlap) /
        width_m_;
  }
  if (k_ >= 2) {
    ev.depth_error_m /= (k_ - 1);
    ev.matching_error /= (k_ - 1);
  }
  if (options_.drone_separation_m > 0) {
    for (int i = 0; i < k_; ++i) {
      for (int j = i + 1; j < k_; ++j) {
        const double d = (poses[j].position - poses[i].position).norm();
        ev.violation[kSeparationViolation] +=
            std::max(0.0, options_.drone_separation_m - d) /
            options_.drone_separation_m;
      }
    }
  }

  // Surroundings: safe distance, bounds, occlusion.
  const double safe = options_.safe_distance_m;
  for (const CameraPose& pose : poses) {
    // A surface seen from behind is hidden by the solid it bounds.
    for (size_t i = 0; i < samples_.size(); ++i) {
      if ((pose.position - samples_[i]).dot(sample_normals_[i]) <= 0) {
        ev.violation[kOcclusionViolation] += 1.0 / samples_.size();
      }
    }
    for (size_t si = 0; si < scene_->solids.size(); ++si) {
      const Prism& solid = scene_->solids[si];
      const double d = DistanceToPrism(solid, pose.position);
      // Inside a solid weighs more than any occlusion it also causes.
      ev.violation[kSafeDistanceViolation] +=
          std::max(0.0, safe - d) / safe + (d == 0 ? 2.0 : 0.0);
      if (static_cast<int>(si) == scene_->convex_object) continue;
      for (const Vec3& s : samples_) {
        // Stop just short of the surface the point lies on.
        const Vec3 end = s + 0.01 * (pose.position - s).normalized();
        if (SegmentHitsPrism(solid, pose.position, end)) {
          ev.violation[kOcclusionViolation] += 1.0 / samples_.size();
        }
      }
    }
    if (scene_->has_bounds) {
      for (int c = 0; c < 2; ++c) {
        ev.violation[kBoundsViolation] +=
            (std::max(0.0, scene_->bounds_min[c] - pose.position[c]) +
             std::max(0.0, pose.position[c] - scene_->bounds_max[c])) /
            width_m_;
      }
    }
  }

  ev.de_norm = k_ >= 2 ? ev.depth_error_m / de_ref_m_ : 0;
  ev.me_norm = ev.matching_error;
  ev.as_norm = ev.additional_area_m2 / image_area_m2_;
  // Eq. (4).
  ev.j_co = options_.lambda_de * ev.de_norm + options_.lambda_me * ev.me_norm -
            options_.lambda_as * ev.as_norm;
  return ev;
}

std::array<double, 3> RigProblem::Fitness(const std::vector<double>& x) const {
  const Evaluation ev = Evaluate(x);
  const double v = ev.TotalViolation();
  if (v > 0) {
    const double p = kPenalty * (1 + v);
    return {p, p, p};
  }
  return {ev.de_norm, ev.me_norm, -ev.as_norm};
}

double RigProblem::PenalisedJco(const std::vector<double>& x) const {
  const Evaluation ev = Evaluate(x);
  const double v = ev.TotalViolation();
  return v > 0 ? kPenalty * (1 + v) : ev.j_co;
}

}  // namespace simcov::constellation
