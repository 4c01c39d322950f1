#include "services/perception/core/capture_check.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "services/perception/core/robust.h"

namespace simcov::perception {

absl::Status CaptureCheckOptions::Validate() const {
  if (!std::isfinite(depth_tolerance_m) || depth_tolerance_m < 0) {
    return absl::InvalidArgumentError(absl::StrCat(
        "depth_tolerance_m must be finite and >= 0, got ", depth_tolerance_m));
  }
  if (!(min_fraction >= 0 && min_fraction <= 1)) {
    return absl::InvalidArgumentError(
        absl::StrCat("min_fraction must be in [0, 1], got ", min_fraction));
  }
  if (!std::isfinite(max_spacing_m) || max_spacing_m <= 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_spacing_m must be > 0, got ", max_spacing_m));
  }
  if (max_samples < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_samples must be >= 1, got ", max_samples));
  }
  return absl::OkStatus();
}

absl::Status ValidateCaptureCheck(const std::vector<Vec3>& partition,
                                  const CaptureCheckOptions& options) {
  if (partition.size() != 4) {
    return absl::InvalidArgumentError(
        absl::StrCat("partition must have 4 corners, got ", partition.size()));
  }
  for (size_t i = 0; i < partition.size(); ++i) {
    const Vec3& p = partition[i];
    if (!p.allFinite()) {
      return absl::InvalidArgumentError(
          absl::StrCat("partition[", i, "] must be finite, got (", p.x(), ", ",
                       p.y(), ", ", p.z(), ")"));
    }
  }
  // The same test the world applies to the partition of a capture request.
  const Vec3 u = partition[1] - partition[0];
  const Vec3 v = partition[3] - partition[0];
  if (u.norm() < 0.1 || v.norm() < 0.1) {
    return absl::InvalidArgumentError(
        absl::StrFormat("partition sides must be >= 0.1 m, got %.3f and %.3f m",
                        u.norm(), v.norm()));
  }
  const Vec3 gap = partition[0] + u + v - partition[2];
  if (gap.norm() > 0.05 + 0.01 * std::max(u.norm(), v.norm())) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "partition must be a planar parallelogram in order around it: "
        "partition[2] is %.3f m from partition[0] + (1 - 0) + (3 - 0)",
        gap.norm()));
  }
  if (u.cross(v).norm() < 0.5 * u.norm() * v.norm()) {
    return absl::InvalidArgumentError(
        "partition sides must not be nearly parallel (at least 30 degrees "
        "apart)");
  }
  return options.Validate();
}

Vec3 FoldOntoCorner(const std::vector<Vec3>& partition,
                    const Vec3& corner_vertex, double s, double t) {
  const Vec3& origin = partition[0];
  const Vec3 u = partition[1] - origin;
  const Vec3 v = partition[3] - origin;
  // The vertex's place along the chord, and the vertex line at height t.
  const double s_vertex =
      std::clamp((corner_vertex - origin).dot(u) / u.squaredNorm(), 0.0, 1.0);
  const double t_vertex = (corner_vertex - origin).dot(v) / v.squaredNorm();
  const Vec3 on_line = corner_vertex + (t - t_vertex) * v;
  const Vec3 left = origin + t * v;
  const Vec3 right = origin + u + t * v;
  if (s <= s_vertex) {
    return s_vertex > 0 ? left + (on_line - left) * (s / s_vertex) : on_line;
  }
  return on_line + (right - on_line) * ((s - s_vertex) / (1 - s_vertex));
}

absl::StatusOr<CaptureCheck> CheckCaptureInFrame(
    const DepthFrame& frame, const std::vector<Vec3>& partition,
    const CaptureCheckOptions& options,
    const std::optional<Vec3>& corner_vertex) {
  if (absl::Status s = ValidateCaptureCheck(partition, options); !s.ok()) {
    return s;
  }
  if (corner_vertex && !corner_vertex->allFinite()) {
    return absl::InvalidArgumentError(
        absl::StrCat("corner_vertex must be finite, got (", corner_vertex->x(),
                     ", ", corner_vertex->y(), ", ", corner_vertex->z(), ")"));
  }
  if (absl::Status s = frame.Validate(); !s.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("frame.", s.message()));
  }
  const FrameGeometry geometry(frame);
  const Vec3& origin = partition[0];
  const Vec3 u = partition[1] - origin;
  const Vec3 v = partition[3] - origin;

  // About one sample per pixel of the partition's image, so that narrow
  // things in front of it (a drone, a pole) are not missed, and no coarser
  // than max_spacing_m when the partition is near.
  CaptureCheck check;
  const ImagePoint centre = geometry.Project(origin + 0.5 * u + 0.5 * v);
  double spacing = options.max_spacing_m;
  if (centre.in_front) {
    spacing = std::min(spacing, centre.depth_m / frame.intrinsics.focal_px);
  }
  double nu = std::max(1.0, std::ceil(u.norm() / spacing));
  double nv = std::max(1.0, std::ceil(v.norm() / spacing));
  const double max_samples = options.max_samples;
  if (nu * nv > max_samples) {
    // Coarsen both sides by the same factor; a side already at one sample
    // leaves the rest to the other.
    const double shrink = std::sqrt(max_samples / (nu * nv));
    nu = std::clamp(std::floor(nu * shrink), 1.0, max_samples);
    nv = std::clamp(std::floor(nv * shrink), 1.0, std::floor(max_samples / nu));
    nu = std::min(nu, std::floor(max_samples / nv));
  }
  const int n_u = static_cast<int>(nu);
  const int n_v = static_cast<int>(nv);
  check.spacing_m = std::max(u.norm() / n_u, v.norm() / n_v);

  std::vector<double> errors;
  double depth_sum = 0;
  for (int j = 0; j < n_v; ++j) {
    for (int i = 0; i < n_u; ++i) {
      const double s = (i + 0.5) / n_u, t = (j + 0.5) / n_v;
      const Vec3 sample = corner_vertex
                              ? FoldOntoCorner(partition, *corner_vertex, s, t)
                              : origin + u * s + v * t;
      const ImagePoint p = geometry.Project(sample);
      ++check.samples;
      depth_sum += p.depth_m;
      if (!geometry.InImage(p)) continue;
      ++check.in_image;
      const int pu = static_cast<int>(p.u_px);
      const int pv = static_cast<int>(p.v_px);
      if (!geometry.HasReturn(frame.Index(pu, pv))) continue;
      ++check.with_return;
      const double error = geometry.PlanarDepth(pu, pv) - p.depth_m;
      errors.push_back(error);
      if (std::abs(error) <= options.depth_tolerance_m) ++check.matched;
    }
  }
  check.in_image_fraction = static_cast<double>(check.in_image) / check.samples;
  check.matched_fraction = static_cast<double>(check.matched) / check.samples;
  check.mean_distance_m = depth_sum / check.samples;
  if (!errors.empty()) check.median_depth_error_m = Median(errors);
  check.ok = check.in_image_fraction >= options.min_fraction &&
             check.matched_fraction >= options.min_fraction;
  return check;
}

}  // namespace simcov::perception
