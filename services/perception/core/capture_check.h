// A drone's own check of a capture (CheckCapture): whether the image its
// shutter took shows the partition it planned at the planned distance. The
// partition is sampled on a grid, every sample is projected into the image
// through the image's camera pose and pinhole model, and the image's depth
// at that pixel is compared with the sample's depth. Only the image and the
// plan are used, never the world's surfaces: a floating partition (a wall
// model in the wrong place), a partition out of view or one hidden behind
// something nearer all show in the depths.
#ifndef SIMCOV_SERVICES_PERCEPTION_CORE_CAPTURE_CHECK_H_
#define SIMCOV_SERVICES_PERCEPTION_CORE_CAPTURE_CHECK_H_

#include <optional>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "services/perception/core/depth_frame.h"

namespace simcov::perception {

struct CaptureCheckOptions {
  // A sample matches when |image depth - planned depth| is at most this, m.
  // Covers depth noise (a few cm), a swaying object's top (0.4 m in the
  // semi_dynamic scenario; the model holds the median position) and the
  // object model's placement error (well under the 0.5 m Douglas-Peucker
  // tolerance), while a partition planned a couple of metres off the
  // surface, or a drone or obstacle in front of it, fails.
  double depth_tolerance_m = 1.0;
  // The check passes when at least this fraction of the samples lies in the
  // image and at least this fraction matches, 0..1. Leaves room for pixels
  // at the partition's rim that see past the surface's edge and isolated
  // dropouts.
  double min_fraction = 0.9;
  // Grid spacing of the samples: the footprint of one pixel at the depth of
  // the partition's centre, at most this, m.
  double max_spacing_m = 0.5;
  // At most this many samples: the grid is coarsened evenly beyond it.
  int max_samples = 400;

  // OK when the tolerance is finite and >= 0, min_fraction in [0, 1],
  // max_spacing_m > 0 and max_samples >= 1; names the field.
  absl::Status Validate() const;
};

struct CaptureCheck {
  // in_image_fraction >= min_fraction and matched_fraction >= min_fraction.
  bool ok = false;
  int samples = 0;      // partition samples projected
  int in_image = 0;     // samples in front of the camera and inside the image
  int with_return = 0;  // of those, samples whose pixel has a return
  int matched = 0;      // of those, samples within the depth tolerance
  double in_image_fraction = 0;  // in_image / samples
  double matched_fraction = 0;   // matched / samples
  // Median of (image depth - planned depth) over the samples with a return,
  // m; positive when the surface seen is farther than planned; 0 without
  // any.
  double median_depth_error_m = 0;
  // Mean planned depth of all samples along the optical axis, m.
  double mean_distance_m = 0;
  double spacing_m = 0;  // grid spacing used, m (the larger of both sides)
};

// OK when `partition` has 4 finite corners in order around a planar
// parallelogram (corner 2 within 0.05 m + 1 % of the longer side of
// corner 0 + (1 - 0) + (3 - 0)) with sides >= 0.1 m and not nearly
// parallel (at least 30 degrees apart), and `options` is valid; names the
// field ("partition[2] must be finite, got (1, nan, 3)").
absl::Status ValidateCaptureCheck(const std::vector<Vec3>& partition,
                                  const CaptureCheckOptions& options);

// A corner partition's partition is the chord across the corner (its side
// edges lie on the two walls); it stands for the two planes from those side
// edges to the vertex line, the line through `corner_vertex` parallel to
// the side edges. Maps a point of the chord rectangle, at (s, t) in [0, 1]^2
// along (1 - 0) and (3 - 0), onto that folded surface: the part before the
// vertex's place along the chord onto the first plane, the rest onto the
// second. REQUIRES: `partition` passes ValidateCaptureCheck.
Vec3 FoldOntoCorner(const std::vector<Vec3>& partition,
                    const Vec3& corner_vertex, double s, double t);

// Checks `partition` (4 corners, world frame, m) against `frame`, the image
// a shutter took. Samples lie at the centres of an nu x nv grid over the
// partition (deterministic: the same input gives the same samples); a
// sample is in the image when its projection falls inside it, and matches
// when its pixel has a return whose planar depth is within the tolerance of
// the sample's planar depth. INVALID_ARGUMENT for what ValidateCaptureCheck
// refuses and for a malformed frame ("frame." and the field).
// With `corner_vertex`, the samples are folded onto the corner's two planes
// (FoldOntoCorner); the vertex must be finite.
absl::StatusOr<CaptureCheck> CheckCaptureInFrame(
    const DepthFrame& frame, const std::vector<Vec3>& partition,
    const CaptureCheckOptions& options,
    const std::optional<Vec3>& corner_vertex = std::nullopt);

}  // namespace simcov::perception

#endif  // SIMCOV_SERVICES_PERCEPTION_CORE_CAPTURE_CHECK_H_
