// Surface abstraction (Sec. 3, 4.5): from the depth points a drone gathered
// while wall-following once around an object, and the readings of its
// ascent, build the object model the constellation computation takes:
// footprint polygon, height and surfaces S_i (start, end, L_i, H_i, outward
// normal), plus the observed sway of semi-dynamic objects.
//
// Footprint: the points between the ground and the roof are projected to the
// ground plane and rasterised; gaps up to gap_closing_m are closed by
// dilation, the region the wall ring encloses is filled, and its outline is
// traced and simplified with Douglas-Peucker (tolerance
// simplify_tolerance_m). Edges shorter than min_wall_length_m are dropped and
// edges turning by less than merge_angle_rad are merged into one straight
// wall. Each wall's line is then fitted to the raw points near it: direction
// by principal axis, position by the median perpendicular offset, so a
// swaying wall is placed at its median position. Vertices are the
// intersections of neighbouring wall lines.
#ifndef SIMCOV_SERVICES_PERCEPTION_CORE_ABSTRACTION_H_
#define SIMCOV_SERVICES_PERCEPTION_CORE_ABSTRACTION_H_

#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "services/perception/core/depth_frame.h"
#include "world/geometry.h"

namespace simcov::perception {

struct AbstractionConfig {
  double cell_m = 0.25;  // occupancy grid cell edge, m
  // Gaps between neighbouring wall points up to this are bridged, m.
  double gap_closing_m = 1.0;
  // Douglas-Peucker tolerance on the traced outline, m.
  double simplify_tolerance_m = 0.5;
  // Consecutive walls whose directions differ by less than this are merged
  // into one straight wall, radians (15 degrees).
  double merge_angle_rad = 0.2617993877991494;
  // Walls shorter than this are merged into their neighbours, m.
  double min_wall_length_m = 1.0;
  // Points within this distance of a traced wall are used to fit it, m.
  double fit_band_m = 1.5;
  // Points closer than this to a wall's ends are left out of its line fit
  // (they may belong to the neighbouring wall), m; at most a quarter of the
  // wall's length is trimmed at each end.
  double fit_trim_m = 1.0;
  // Fraction of each wall's length that must carry points; below it the
  // loop is taken as not closed. Unitless in (0, 1].
  double min_wall_coverage = 0.6;
  // Points are thinned to one per cubic voxel of this edge before the fit;
  // 0 keeps every point, m.
  double thin_voxel_m = 0.2;
  // Fewest footprint points (between ground and roof) accepted.
  int min_points = 30;
  // Fewest points a wall's line fit needs.
  int min_points_per_wall = 8;
  // Points below this height are ground and ignored, m.
  double ground_clearance_m = 0.2;
  // Points within this of the roof height are roof, not wall, m.
  double roof_margin_m = 0.3;
  // Without ascent height readings the height is the n-th highest point
  // z (robust to a few outliers).
  int height_rank = 3;
  // The drone's loop must wind around the object by at least 2 pi minus
  // this, radians (30 degrees).
  double max_loop_gap_rad = 0.5235987755982988;
  // Quantiles whose half spread is the observed sway amplitude of a wall:
  // (q_high - q_low) / 2 of the residuals about the fitted line of its
  // upper-half points, each scaled by height / z to the roof (the sway is a
  // top displacement growing linearly with height).
  double sway_quantile_low = 0.05;
  double sway_quantile_high = 0.95;

  // OK when every field is finite and in range; names the bad field.
  absl::Status Validate() const;
};

// What a drone gathered while observing one object.
struct ObservationSamples {
  // Object points seen during the wall-following loop, world frame, m.
  std::vector<Vec3> wall_points_m;
  // Object points seen during the ascent, world frame, m (optional).
  std::vector<Vec3> ascent_points_m;
  // Roof height readings of the ascent, m above ground (optional). When
  // given, the height is their median.
  std::vector<double> ascent_heights_m;
  // Drone positions along the loop, in flight order, world frame, m
  // (optional). When given, the loop must wind once around the object.
  std::vector<Vec3> viewpoints_m;
};

// One fitted wall and its evidence.
struct WallFit {
  geo::Wall wall;
  int point_count = 0;  // points used for the line fit
  double rms_m = 0;     // RMS distance of those points to the line, m
  double coverage = 0;  // fraction of the wall's length with points
  // Observed top displacement of this wall along its normal, m.
  double sway_amplitude_m = 0;
  // True when enough points of the wall's upper half were seen for the
  // sway estimate; else sway_amplitude_m is the unscaled spread (a lower
  // bound).
  bool upper_half_observed = false;
};

struct Abstraction {
  geo::ObjectModel model;     // counter-clockwise footprint, height, walls
  std::vector<WallFit> fits;  // one per model wall, same order
  // Observed top displacement amplitude of the object, m:
  // sqrt(2 * mean of sway_amplitude_m^2 over the walls seen in their upper
  // half), the shear amplitude of a shape swaying along one direction when
  // those walls' normals are spread evenly (e.g. two sides of a corner).
  double sway_amplitude_m = 0;
  int points_used = 0;          // footprint points after filtering, thinning
  double loop_winding_rad = 0;  // winding of the viewpoints, 0 if none
};

// REQUIRES: config.Validate().ok().
// Errors: INVALID_ARGUMENT for empty or non-finite samples or too few points
// (the message names the field and index); FAILED_PRECONDITION when the
// loop does not close (viewpoints do not wind around the object, points do
// not enclose an area, a wall is not observed) or no simple polygon results.
absl::StatusOr<Abstraction> Abstract(const ObservationSamples& samples,
                                     const AbstractionConfig& config);

// Douglas-Peucker simplification of a closed polygon with tolerance
// `tolerance_m`; keeps the two mutually farthest vertices.
geo::Polygon SimplifyClosed(const geo::Polygon& ring, double tolerance_m);

}  // namespace simcov::perception

#endif  // SIMCOV_SERVICES_PERCEPTION_CORE_ABSTRACTION_H_
