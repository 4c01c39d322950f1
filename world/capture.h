// Validation of simultaneous captures (Sec. 3, 4.3): k drones of one
// capture group take images at the same tick; the world checks the
// constellation geometrically and, when it holds, marks the covered cells.
#ifndef SIMCOV_WORLD_CAPTURE_H_
#define SIMCOV_WORLD_CAPTURE_H_

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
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
  double delta_px_per_m = 0;           // planned resolution, px/m
  int k = 0;                           // views in the group
};

// OK when the group id is set, 1 <= k <= drone_count, delta > 0 and the
// partition is a planar parallelogram with sides >= 0.1 m.
absl::Status ValidateCaptureRequest(const CaptureRequest& request,
                                    int drone_count);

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
  double achieved_delta_px_per_m = 0;  // lowest over samples and cameras
  double min_overlap_fraction = 0;     // lowest pairwise overlap
  double newly_covered_m2 = 0;
  std::vector<int> drone_ids;
  std::array<geo::Vec3, 4> partition{};  // as the group requested, metres
  // Object of interest most of the partition's samples lie on (index into
  // the scene's objects); when none does (or the group failed before its
  // samples were cast), the object nearest the partition; -1 without any.
  int object_index = -1;
  std::string object_id;  // its scenario id, filled in by the simulation
};

class CaptureValidator {
 public:
  // All pointers must outlive the validator.
  CaptureValidator(const RayCaster* caster, CoverageMap* coverage,
                   const WorldConfig& config);

  // Checks the captures of one group submitted at `tick` (members sorted by
  // drone id) and marks cells when the group is valid. Checks, in order:
  // group size and agreement, safe distance, partition inside every image,
  // occlusion, resolution >= planned delta * (1 - tolerance), pairwise
  // overlap >= min_overlap_fraction, a surface of interest behind it.
  GroupResult Evaluate(const std::vector<CaptureMember>& members, int64_t tick);

  // Pairwise image overlap on the plane through `partition`: the area of
  // the intersection of both image footprints over the larger footprint.
  double Overlap(const CameraPose& a, const CameraPose& b,
                 const std::array<geo::Vec3, 4>& partition) const;

 private:
  const RayCaster* caster_;
  CoverageMap* coverage_;
  WorldConfig config_;
};

}  // namespace simcov::world

#endif  // SIMCOV_WORLD_CAPTURE_H_
