// Plain value types the drone agent's decision engine consumes and produces.
//
// Frame and units follow world/geometry.h: x east, y north, z up, metres;
// yaw counter-clockwise from +x in radians; pitch 0 = horizontal, radians.
// Ticks count fixed simulation steps from 0; the world is the clock.
#ifndef SIMCOV_AGENTS_CORE_TYPES_H_
#define SIMCOV_AGENTS_CORE_TYPES_H_

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include "agents/core/nav/map_frame.h"
#include "world/geometry.h"

namespace simcov::agent {

using DroneId = int;        // 1..m; 0 means "none" or "broadcast"
using ObjectId = int64_t;   // announcer id * kObjectIdStride + sequence
using AuctionId = int64_t;  // auctioneer id * kAuctionIdStride + sequence
using TeamId = int64_t;     // auction id * kMaxTeamsPerAuction + index
using GroupId = int64_t;    // capture group, see MakeGroupId()
using RequestId = int64_t;  // service-call request, unique per agent

inline constexpr int64_t kObjectIdStride = 1'000'000;
inline constexpr int64_t kAuctionIdStride = 1'000'000;
inline constexpr int64_t kMaxTeamsPerAuction = 64;

// Roles of Fig. 2.
enum class Role { kExplore = 0, kObserve = 1, kAuction = 2, kCover = 3 };
inline constexpr int kRoleCount = 4;
std::string_view RoleName(Role role);

// Assignment variants of Sec. 4.4 / 5.1.
enum class Variant { kAD, kOB, kSB, kFP };
std::string_view VariantName(Variant variant);

// What the drone knows of itself this tick (own sensors: GPS, IMU,
// barometer).
struct DroneState {
  geo::Vec3 position_m = geo::Vec3::Zero();
  geo::Vec3 velocity_mps = geo::Vec3::Zero();
  double yaw_rad = 0;
  bool alive = true;
};

// Class of a detected pixel cluster in a depth frame.
enum class DetectionClass { kObject, kObstacle };

// One pixel cluster of a depth frame (Sec. 4.5).
struct Detection {
  DetectionClass cls = DetectionClass::kObject;
  double distance_m = 0;  // distance to the nearest pixel of the cluster, m
  // Bearing of the cluster relative to the camera axis, radians,
  // counter-clockwise positive (left of the axis).
  double bearing_rad = 0;
  // Estimated world position of the visible face (cluster centre), m.
  geo::Vec3 face_position_m = geo::Vec3::Zero();
  int pixel_count = 0;  // pixels in the cluster
  // World points of the cluster, evenly spread over it (objects only), m.
  std::vector<geo::Vec3> points_m;
};

// Result of one Perceive call: detections of the frame taken at `tick`.
struct PerceptionResult {
  int64_t tick = 0;  // tick the frame was rendered at
  geo::Vec3 camera_position_m = geo::Vec3::Zero();  // drone position then, m
  double camera_yaw_rad = 0;    // camera heading then, radians
  double camera_pitch_rad = 0;  // camera elevation then, radians (0 = level)
  std::vector<Detection> detections;
  // Free distance along the camera axis before anything (object, obstacle)
  // at flight level, m; +inf when nothing within sensor range.
  double free_distance_ahead_m = 0;
  // The frame's rays, thinned, for the drone's own map (absent when
  // perception sent none or sent them malformed).
  std::optional<nav::MapFrame> map_frame;
};

// One depth sample taken while observing an object: the point on the
// object's surface and where the camera was.
struct DepthSample {
  geo::Vec3 camera_position_m = geo::Vec3::Zero();  // m
  geo::Vec3 surface_point_m = geo::Vec3::Zero();    // m
};

// Kind of a partition (Sec. 4.3).
enum class PartitionKind { kWall, kRoof, kCorner };

// One viewpoint of a constellation: camera pose.
struct Viewpoint {
  geo::Vec3 position_m = geo::Vec3::Zero();
  double yaw_rad = 0;
  double pitch_rad = 0;
};

// A partition P_sij with its constellation of k viewpoints (Sec. 4.3).
struct Partition {
  int id = 0;             // unique within its plan
  int surface_index = 0;  // index of the wall in ObjectModel::walls
  PartitionKind kind = PartitionKind::kWall;
  // Counter-clockwise seen from outside, m.
  // Corner partitions: the chord across the corner (its corners lie on
  // the two walls), m.
  std::array<geo::Vec3, 4> corners_m{geo::Vec3::Zero(), geo::Vec3::Zero(),
                                     geo::Vec3::Zero(), geo::Vec3::Zero()};
  // Corner partitions: the corner the chord folds around, m; the partition
  // stands for the two planes from the chord's side edges to it.
  std::optional<geo::Vec3> corner_vertex_m;
  std::vector<Viewpoint> viewpoints;  // k viewpoints, one per team member
};

// The constellation plan of one object (constellation service output).
struct ConstellationPlan {
  double delta_px_per_m = 0;  // planned resolution delta, px/m
  int k = 1;                  // views per constellation
  int parallel_teams = 1;     // teams the plan was computed for
  std::vector<Partition> partitions;
};

// Service-call requests the adapter performs; results come back in a later
// TickInput carrying the same request id.
struct AbstractRequest {
  RequestId request_id = 0;
  ObjectId object_id = 0;
  std::vector<DepthSample> samples;
};
struct AbstractResult {
  RequestId request_id = 0;
  bool ok = false;  // false when the call failed; the agent retries
  // The service refused the samples themselves (too few wall points, say):
  // asking again with the same samples cannot succeed.
  bool rejected = false;
  geo::ObjectModel model;
};
struct ComputeRequest {
  RequestId request_id = 0;
  ObjectId object_id = 0;
  geo::ObjectModel model;
  int k = 1;
  // Number of teams that cover the object in parallel (AD adapts delta to
  // it, PAPER-NOTES item 5); 1 for OB, SB and FP.
  int parallel_teams = 1;
  // The other buildings the drone knows (footprint + height): viewpoints
  // keep the safe distance from them and see past them.
  std::vector<geo::ObjectModel> others;
  // Plan only these walls (empty: all), at this fixed resolution (0: by
  // Eq. 1), e.g. to plan given-up constellations again.
  std::vector<int> wall_indices;
  double fixed_delta_px_per_m = 0;
};
struct ComputeResult {
  RequestId request_id = 0;
  bool ok = false;  // false when the call failed; the agent retries
  ConstellationPlan plan;
};

// A simultaneous capture this drone submits this tick. All k members of a
// group submit the same group id at the same tick.
struct CaptureCommand {
  GroupId group_id = 0;
  ObjectId object_id = 0;
  int partition_id = 0;
  std::array<geo::Vec3, 4> corners_m{geo::Vec3::Zero(), geo::Vec3::Zero(),
                                     geo::Vec3::Zero(), geo::Vec3::Zero()};
  double planned_delta_px_per_m = 0;
  std::optional<geo::Vec3> corner_vertex_m;  // corner partitions, m
  Viewpoint viewpoint;  // the pose this member was assigned
};
// The drone's camera took the image of a capture: all its own sensing says
// of the capture (the world's verdict stays with the world).
struct Shutter {
  GroupId group_id = 0;
  int64_t tick = 0;  // tick the image was taken at
};
// The drone asks perception whether the image its shutter took shows the
// partition at the planned distance.
struct CaptureCheckRequest {
  RequestId request_id = 0;
  GroupId group_id = 0;
  int64_t tick = 0;  // the shutter's tick
  std::array<geo::Vec3, 4> corners_m{geo::Vec3::Zero(), geo::Vec3::Zero(),
                                     geo::Vec3::Zero(), geo::Vec3::Zero()};
  std::optional<geo::Vec3> corner_vertex_m;
};
struct CaptureCheckResult {
  RequestId request_id = 0;
  GroupId group_id = 0;
  bool ok = false;  // the image shows the partition (false too on failure)
  double matched_fraction = 0;  // partition samples the image showed, 0..1
};

// Motion setpoint for the world's flight controller.
struct MotionSetpoint {
  enum class Mode { kVelocity, kPosition };
  Mode mode = Mode::kVelocity;
  geo::Vec3 velocity_mps = geo::Vec3::Zero();  // used in kVelocity
  geo::Vec3 position_m = geo::Vec3::Zero();    // used in kPosition
  double yaw_rad = 0;                          // heading to hold
  double camera_pitch_rad = 0;                 // gimbal pitch
};

// A role change, for the time-per-role metrics.
struct RoleChange {
  int64_t tick = 0;
  Role from = Role::kExplore;
  Role to = Role::kExplore;
};

}  // namespace simcov::agent

#endif  // SIMCOV_AGENTS_CORE_TYPES_H_
