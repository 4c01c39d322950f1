// Scoring of simultaneous captures (Sec. 3, 4.3) on the true surfaces: k
// drones of one capture group take images at the same tick; the world
// counts the true surface points of the partition the group meant that
// every camera really saw, and marks their cells with the resolution they
// were seen at. The verdict goes to the admin face only (the truth
// boundary, ARCHITECTURE.md).
#ifndef SIMCOV_WORLD_CAPTURE_H_
#define SIMCOV_WORLD_CAPTURE_H_

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "world/config.h"
#include "world/coverage.h"
#include "world/depth_camera.h"
#include "world/ray_caster.h"

namespace simcov::world {

struct CaptureRequest {
  std::string group_id;                // constellation id
  std::array<geo::Vec3, 4> partition;  // corners in order, metres
  // Corner partitions: the corner the partition folds around, metres. The
  // partition (the chord across the corner) then stands for the two planes
  // from its side edges (0-3 and 1-2) to the line through this vertex
  // parallel to them.
  std::optional<geo::Vec3> corner_vertex;
  double delta_px_per_m = 0;  // planned resolution, px/m
  int k = 0;                  // views in the group
};

// OK when the group id is set, 1 <= k <= drone_count, delta > 0, the
// partition is a planar parallelogram with sides >= 0.1 m and the corner
// vertex (if any) is finite.
absl::Status ValidateCaptureRequest(const CaptureRequest& request,
                                    int drone_count);

// The surface a partition stands for: its rectangle, or for a corner
// partition the two faces folded around the corner vertex.
class PartitionSurface {
 public:
  // REQUIRES: `request` passed ValidateCaptureRequest.
  explicit PartitionSurface(const CaptureRequest& request);

  // Distance from `p` to the nearest point of the (bounded) surface, m.
  double Distance(const geo::Vec3& p) const;
  // Points on the surface at most `step_m` apart (at most 400 x 400 per
  // face), cell centres of a regular grid on each face.
  std::vector<geo::Vec3> Samples(double step_m) const;
  bool folded() const { return faces_.size() > 1; }

 private:
  struct Face {  // {origin + a u + b v : a, b in [0, 1]}
    geo::Vec3 origin, u, v;
  };
  std::vector<Face> faces_;
};

// Linear pixel density, px/m, of a pinhole camera with focal length
// `focal_px` at `pose` on the surface point `point` with unit normal
// `normal`: one pixel covers z^2 cos(phi) / (f^2 cos(theta)) m^2 there, so
// delta = (f / z) sqrt(cos(theta) / cos(phi)), z the depth along the
// optical axis, theta the angle between the viewing ray and the normal, phi
// between the ray and the optical axis. f / z on a fronto-parallel surface
// (theta = phi); lower at oblique incidence; 0 behind the camera or edge-on.
double TrueDensityPxPerM(const CameraPose& pose, double focal_px,
                         const geo::Vec3& point, const geo::Vec3& normal);

enum class CaptureOutcome {
  kValid = 1,
  kIncompleteGroup = 2,
  kInconsistent = 3,
  kTooClose = 4,
  kOffTarget = 5,
  kOccluded = 6,
  kLowResolution = 7,
  kLowOverlap = 8,
  kNoSurface = 9,
};
const char* CaptureOutcomeName(CaptureOutcome outcome);

struct CaptureMember {
  int drone_id = 0;
  CameraPose pose;  // camera pose at the capture tick
  CaptureRequest request;
};

struct GroupResult {
  std::string group_id;
  int64_t tick = 0;
  CaptureOutcome outcome = CaptureOutcome::kIncompleteGroup;
  std::string reason;
  // Over the cells the group covered: per cell the lowest true density over
  // its cameras, area-weighted mean, px/m (0 when it covered nothing).
  double achieved_delta_px_per_m = 0;
  double planned_delta_px_per_m = 0;  // the request's delta, px/m
  double min_overlap_fraction = 0;    // lowest neighbouring-pair overlap
  double covered_m2 = 0;              // area of the cells it covered, m^2
  double newly_covered_m2 = 0;        // of which not covered before, m^2
  std::vector<int> drone_ids;
  std::array<geo::Vec3, 4> partition{};  // as the group requested, metres
  // Object of interest most of the group's true points lie on (index into
  // the scene's objects); when it has none, the object nearest the
  // partition; -1 without any.
  int object_index = -1;
  std::string object_id;  // its scenario id, filled in by the simulation
};

class CaptureValidator {
 public:
  // All pointers must outlive the validator.
  CaptureValidator(const RayCaster* caster, CoverageMap* coverage,
                   const WorldConfig& config);

  // Scores the captures of one group taken at `tick` (members sorted by
  // drone id) in a mission with `k` views per group; `drones` are the
  // bodies of every live drone at that tick (the members' own included:
  // each camera ignores its own body). Marks the cells the group covered.
  //
  // Group checks, in order: exactly k members agreeing on the request
  // (INCOMPLETE_GROUP, INCONSISTENT); then the lead camera's (first
  // member's) rays through samples of the partition's surface give the
  // true points: first hits on an object of interest within
  // surface_tolerance_m of that surface (none: NO_SURFACE or OCCLUDED);
  // every camera at least the safe distance from them (TOO_CLOSE);
  // neighbouring images overlapping >= min_overlap_fraction on the true
  // surface (LOW_OVERLAP). A true point then counts when it lies in every
  // image, no geometry or drone hides it from any camera, and every camera
  // sees it at >= delta (1 - delta_tolerance) (by config.delta_check). The
  // group is VALID when it covered at least one cell; otherwise the outcome
  // names the condition that removed most points.
  GroupResult Evaluate(const std::vector<CaptureMember>& members, int k,
                       const std::vector<Sphere>& drones, int64_t tick);

  // Overlap of the images of `a` and `b` on the true surface of object
  // `object`: camera rays over each image (a 96 x 54 grid) hit true points
  // of the object; the share of a's points that b also sees and of b's
  // that a sees, the smaller of the two (the area of the shared footprint
  // over the larger footprint). `others` hide points; each camera's own
  // body is skipped when it looks (the other camera's body may hide). With
  // `faces`, only points on those faces of the object count (the faces the
  // group captures): what else of the object an image shows (another wing of an
  // L-shaped block, a wall around the corner) is not the surface the images
  // must share.
  struct Face {
    int wall = -1;  // footprint edge index, -1 for the roof
    bool roof = false;
    auto operator<=>(const Face&) const = default;
  };
  double TrueOverlap(const CaptureMember& a, const CaptureMember& b, int object,
                     const std::vector<Sphere>& others,
                     const std::set<Face>* faces = nullptr) const;

 private:
  // True when neither geometry nor a body of `drones` hides `point` from
  // `from`: the first hit lies within occlusion_tolerance_m (plus the sway
  // amplitude of the shape hit) of the point.
  bool Visible(const geo::Vec3& from, const geo::Vec3& point,
               const std::vector<Sphere>& drones) const;

  const RayCaster* caster_;
  CoverageMap* coverage_;
  WorldConfig config_;
};

}  // namespace simcov::world

#endif  // SIMCOV_WORLD_CAPTURE_H_
