// One partition's constellation as an optimisation problem (Eq. 3-4).
//
// The k cameras share an orientation (the partition's axis, Sec. 4.3: views
// perpendicular to the surface) and lie on the line target + x right - d
// axis. Decision variables: the rig's centre offset along `right`, the
// baselines between neighbouring cameras (one shared value, or k - 1 with
// the asymmetric-baseline relaxation) and, with the distance relaxation,
// each camera's distance d_i in [(1 - rho) f / delta, f / delta].
//
// Constraints (a violation > 0 makes a rig infeasible): every partition
// corner projects into every image (Eq. 3), neighbouring images overlap by
// >= 50 % of the wider one, viewpoints keep the drone separation from each
// other and the safe distance from every known solid, stay inside the area
// bounds, and see the partition without occlusion.
#ifndef SIMCOV_SERVICES_CONSTELLATION_CORE_RIG_H_
#define SIMCOV_SERVICES_CONSTELLATION_CORE_RIG_H_

#include <array>
#include <string>
#include <vector>

#include "absl/container/inlined_vector.h"
#include "services/constellation/core/options.h"
#include "services/constellation/core/partitions.h"
#include "world/geometry.h"

namespace simcov::constellation {

// A vertical prism: `footprint` from z_min_m to z_max_m. A footprint of two
// vertices is a thin wall.
struct Prism {
  geo::Polygon footprint;
  double z_min_m = 0;
  double z_max_m = 0;
};

// Distance from `p` to the solid prism (m); 0 inside.
double DistanceToPrism(const Prism& prism, const geo::Vec3& p);
// True when the segment a -> b passes through the prism's interior or
// surface.
bool SegmentHitsPrism(const Prism& prism, const geo::Vec3& a,
                      const geo::Vec3& b);

// Everything viewpoints must respect besides the partition itself.
struct Scene {
  std::vector<Prism> solids;  // the object and every known obstacle
  // Index in `solids` of the object itself when its footprint is convex,
  // else -1. A convex solid hides a point on its surface exactly when the
  // point's face turns away from the camera, so no segment test is needed.
  int convex_object = -1;
  bool has_bounds = false;
  geo::Vec2 bounds_min = geo::Vec2::Zero();  // m
  geo::Vec2 bounds_max = geo::Vec2::Zero();  // m
};
Scene MakeScene(const geo::ObjectModel& object,
                const std::vector<geo::Wall>& walls,
                const Surroundings& surroundings);

enum Violation {
  kViewViolation = 0,      // a partition point is outside an image
  kOverlapViolation,       // neighbouring images overlap < 50 %
  kSeparationViolation,    // viewpoints closer than the drone separation
  kSafeDistanceViolation,  // a viewpoint too close to a solid
  kBoundsViolation,        // a viewpoint outside the area
  kOcclusionViolation,     // a solid blocks the view
  kViolationCount
};
// Human-readable reason for an infeasible partition.
std::string ViolationReason(Violation v, const Options& options,
                            double delta_px_per_m);

struct CameraPose {
  geo::Vec3 position = geo::Vec3::Zero();  // m
  geo::Vec3 axis = geo::Vec3::UnitY();     // optical axis, unit
  geo::Vec3 right = geo::Vec3::UnitX();    // image x axis, unit
  geo::Vec3 up = geo::Vec3::UnitZ();       // image y axis (up), unit
  double distance_m = 0;                   // to the target along the axis
  double YawRad() const;                   // CCW from +x
  double PitchRad() const;                 // elevation, positive up
};

// Pixel coordinates of `p` in `camera` (origin at the image centre, x right,
// y up); z is the depth along the axis (m).
geo::Vec3 Project(const geo::Camera& camera, const CameraPose& pose,
                  const geo::Vec3& p);

struct Evaluation {
  double depth_error_m = 0;       // J_de, mean over neighbouring pairs, m
  double matching_error = 0;      // J_me = (1/a)(1 - e^{-b|gamma|}), mean
  double additional_area_m2 = 0;  // J_as, m^2
  double de_norm = 0;  // J_de / J_de at baseline L_P and distance f/delta
  double me_norm = 0;  // J_me itself, in [0, 1/a)
  double as_norm = 0;  // J_as / image footprint area at f / delta
  double j_co = 0;     // Eq. (4) on the normalised terms
  std::array<double, kViolationCount> violation{};
  absl::InlinedVector<double, kMaxK> baselines_m;  // neighbours' distance, m

  double TotalViolation() const;
  Violation Dominant() const;
};

class RigProblem {
 public:
  // `scene` must outlive the problem.
  RigProblem(const PartitionGeom& partition, const Options& options,
             const Layout& layout, const Scene* scene);

  const std::vector<double>& lower() const { return lower_; }
  const std::vector<double>& upper() const { return upper_; }
  size_t dimension() const { return lower_.size(); }

  // Offsets along `right` (ascending) and distances of the k cameras (m).
  using Values = absl::InlinedVector<double, kMaxK>;
  void Decode(const std::vector<double>& x, Values* offsets_m,
              Values* distances_m) const;
  absl::InlinedVector<CameraPose, kMaxK> Poses(
      const std::vector<double>& x) const;
  Evaluation Evaluate(const std::vector<double>& x) const;
  // Objectives minimised by NSGA-II: {J_de, J_me, -J_as} normalised;
  // infeasible rigs get 1e6 (1 + violation) in every component.
  std::array<double, 3> Fitness(const std::vector<double>& x) const;
  // J_co plus 1e6 (1 + violation) when infeasible.
  double PenalisedJco(const std::vector<double>& x) const;
  // Same problem for another partition of the same GeometryKey: only the
  // constraints of that partition's surroundings differ.
  const PartitionGeom& partition() const { return partition_; }
  // True when the rig has the relaxation variables of Fig. 4.
  bool relaxed() const { return gap_vars_ > 1 || distance_vars_ > 0; }
  // `x` with the first baseline and the first distance copied to the
  // others: a rig the unrelaxed problem could also choose.
  std::vector<double> Symmetrised(const std::vector<double>& x) const;
  // The unrelaxed rig closest to `x`: mean baseline, largest distance.
  std::vector<double> SymmetricStart(const std::vector<double>& x) const;
  // Coordinates that drive a symmetrised rig: the centre, the first
  // baseline and the first distance.
  bool IsSymmetricLeader(size_t i) const {
    return i <= 1 || i == static_cast<size_t>(1 + gap_vars_);
  }

 private:
  const PartitionGeom& partition_;
  const Options& options_;
  const Scene* scene_;
  int k_;
  double nominal_m_;      // f / delta
  double width_m_;        // nominal image footprint width w d / f
  double image_area_m2_;  // nominal image footprint area, m^2
  double de_ref_m_;       // J_de at baseline L_P, distance f / delta
  int gap_vars_ = 0;
  int distance_vars_ = 0;
  std::vector<double> lower_, upper_;
  std::vector<geo::Vec3> samples_;         // partition points checked for views
  std::vector<geo::Vec3> sample_normals_;  // outward normal of each sample
};

}  // namespace simcov::constellation

#endif  // SIMCOV_SERVICES_CONSTELLATION_CORE_RIG_H_
