// The truth boundary, checked on the contracts: every field of every reply
// an agent receives (the world's Drive observations, perception's
// Subscribe / Perceive / Abstract / CheckCapture, constellation's Compute,
// the broker's Connect) and everything nested in them is on an explicit
// allowlist, each with the reason a drone may know it. A field added to any
// of them fails this test until it is listed here with its reason; a
// verdict derived from the world's truth (a capture outcome, an object's
// identity, covered area, achieved resolution) has no reason to be listed.
#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>
#include <vector>

#include "absl/strings/str_join.h"
#include "simcov/v1/broker.pb.h"
#include "simcov/v1/constellation.pb.h"
#include "simcov/v1/perception.pb.h"
#include "simcov/v1/world.pb.h"

namespace simcov::agent {
namespace {

using google::protobuf::Descriptor;

// Why a drone may know a field.
constexpr char kOwnState[] =
    "own state: what the drone's own body, IMU, GPS and camera trigger tell "
    "it";
constexpr char kClock[] =
    "the lockstep protocol: the tick, the stream's own status, stop";
constexpr char kMission[] =
    "a mission parameter every drone is given before it starts";
constexpr char kSensing[] =
    "sensing: the drone's own depth and segmentation images, as perception "
    "reads them (detections, free space, the capture image's check)";
constexpr char kShared[] =
    "a geometry value type, reasoned about where it is used";
constexpr char kOwnComputation[] =
    "a computation on the drone's own data (its observation samples, its "
    "object model, its request), by a stateless service";
constexpr char kModel[] =
    "an object model abstracted from a drone's own samples (its own "
    "Abstract, or a peer's announcement)";
constexpr char kPeer[] = "a peer's message, relayed by the broker unread";

// Fields by full name (without the package), each with its reason.
const std::map<std::string, const char*>& Allowlist() {
  static const auto* list = new std::map<std::string, const char*>{
      {"Observation.tick", kClock},
      {"Observation.sim_time_s", kClock},
      {"Observation.state", kOwnState},
      {"DroneState.drone_id", kOwnState},
      {"DroneState.position", kOwnState},
      {"Vec3.x", kShared},
      {"Vec3.y", kShared},
      {"Vec3.z", kShared},
      {"DroneState.velocity", kOwnState},
      {"DroneState.yaw", kOwnState},
      {"DroneState.yaw_rate", kOwnState},
      {"DroneState.status", kOwnState},
      {"DroneState.distance_flown_m", kOwnState},
      {"Observation.frame_ready", kOwnState},
      {"Observation.mission_over", kClock},
      {"Observation.tick_s", kClock},
      {"Observation.command_status", kClock},
      {"CommandStatus.code", kClock},
      {"CommandStatus.message", kClock},
      {"Observation.limits", kOwnState},
      {"DroneLimits.max_speed_mps", kOwnState},
      {"DroneLimits.max_vertical_speed_mps", kOwnState},
      {"DroneLimits.max_accel_mps2", kOwnState},
      {"DroneLimits.max_yaw_rate", kOwnState},
      {"DroneLimits.cruise_speed_mps", kOwnState},
      {"DroneLimits.min_altitude_m", kOwnState},
      {"DroneLimits.max_altitude_m", kOwnState},
      {"DroneLimits.radius_m", kOwnState},
      {"Observation.drone_count", kMission},
      {"Observation.shutters", kOwnState},
      {"Shutter.group_id", kOwnState},
      {"Shutter.tick", kOwnState},
      {"PerceiveReply.drone_id", kClock},
      {"PerceiveReply.tick", kClock},
      {"PerceiveReply.sim_time_s", kClock},
      {"PerceiveReply.camera_pose", kSensing},
      {"Pose.position", kShared},
      {"Pose.yaw", kShared},
      {"Pose.pitch", kShared},
      {"PerceiveReply.detections", kSensing},
      {"Detection.detection_class", kSensing},
      {"Detection.pixel_count", kSensing},
      {"Detection.distance_m", kSensing},
      {"Detection.min_distance_m", kSensing},
      {"Detection.bearing", kSensing},
      {"Detection.elevation", kSensing},
      {"Detection.angular_width", kSensing},
      {"Detection.angular_height", kSensing},
      {"Detection.face_position", kSensing},
      {"Detection.min_z_m", kSensing},
      {"Detection.max_z_m", kSensing},
      {"Detection.u_min", kSensing},
      {"Detection.u_max", kSensing},
      {"Detection.v_min", kSensing},
      {"Detection.v_max", kSensing},
      {"Detection.clipped_left", kSensing},
      {"Detection.clipped_right", kSensing},
      {"Detection.clipped_top", kSensing},
      {"Detection.clipped_bottom", kSensing},
      {"Detection.points", kSensing},
      {"PerceiveReply.free_distance_ahead_m", kSensing},
      {"PerceiveReply.corridor_clear", kSensing},
      {"PerceiveReply.ground_px", kSensing},
      {"PerceiveReply.no_return_px", kSensing},
      {"PerceiveReply.small_cluster_px", kSensing},
      {"PerceiveReply.width", kSensing},
      {"PerceiveReply.height", kSensing},
      {"PerceiveReply.subscribed", kClock},
      {"PerceiveReply.error_code", kClock},
      {"PerceiveReply.error_message", kClock},
      {"PerceiveReply.map_points", kSensing},
      {"MapPoints.origin", kSensing},
      {"MapPoints.hits_cm", kSensing},
      {"MapPoints.ground_cm", kSensing},
      {"MapPoints.misses_cm", kSensing},
      {"AbstractReply.model", kOwnComputation},
      {"ObjectModel.footprint", kModel},
      {"Vec2.x", kShared},
      {"Vec2.y", kShared},
      {"ObjectModel.height", kModel},
      {"ObjectModel.walls", kModel},
      {"Wall.start", kModel},
      {"Wall.end", kModel},
      {"Wall.base_z", kModel},
      {"Wall.height", kModel},
      {"Wall.normal", kModel},
      {"ObjectModel.sway_amplitude", kModel},
      {"AbstractReply.walls", kOwnComputation},
      {"WallEvidence.point_count", kOwnComputation},
      {"WallEvidence.rms_m", kOwnComputation},
      {"WallEvidence.coverage", kOwnComputation},
      {"WallEvidence.sway_amplitude_m", kOwnComputation},
      {"AbstractReply.points_used", kOwnComputation},
      {"AbstractReply.loop_winding", kOwnComputation},
      {"AbstractReply.simplify_tolerance_m", kOwnComputation},
      {"CheckCaptureReply.ok", kSensing},
      {"CheckCaptureReply.samples", kSensing},
      {"CheckCaptureReply.in_image_fraction", kSensing},
      {"CheckCaptureReply.matched_fraction", kSensing},
      {"CheckCaptureReply.median_depth_error_m", kSensing},
      {"CheckCaptureReply.mean_distance_m", kSensing},
      {"ComputeReply.object_id", kOwnComputation},
      {"ComputeReply.plan_id", kOwnComputation},
      {"ComputeReply.delta_px_per_m", kOwnComputation},
      {"ComputeReply.delta_max_px_per_m", kOwnComputation},
      {"ComputeReply.j_mo", kOwnComputation},
      {"ComputeReply.j_nc", kOwnComputation},
      {"ComputeReply.j_cq", kOwnComputation},
      {"ComputeReply.distance_m", kOwnComputation},
      {"ComputeReply.partition_width_m", kOwnComputation},
      {"ComputeReply.partition_height_m", kOwnComputation},
      {"ComputeReply.partitions", kOwnComputation},
      {"Partition.id", kOwnComputation},
      {"Partition.surface", kOwnComputation},
      {"Partition.kind", kOwnComputation},
      {"Partition.corners", kOwnComputation},
      {"Partition.corner_vertex", kOwnComputation},
      {"Partition.status", kOwnComputation},
      {"Partition.reason", kOwnComputation},
      {"Partition.viewpoints", kOwnComputation},
      {"Viewpoint.pose", kOwnComputation},
      {"Viewpoint.distance_m", kOwnComputation},
      {"Viewpoint.resolution_px_per_m", kOwnComputation},
      {"Partition.depth_error_m", kOwnComputation},
      {"Partition.matching_error", kOwnComputation},
      {"Partition.additional_area_m2", kOwnComputation},
      {"Partition.j_co", kOwnComputation},
      {"Partition.pareto_front_size", kOwnComputation},
      {"Partition.baselines_m", kOwnComputation},
      {"Partition.width_index", kOwnComputation},
      {"Partition.row_index", kOwnComputation},
      {"ComputeReply.feasible_count", kOwnComputation},
      {"ComputeReply.infeasible_count", kOwnComputation},
      {"ComputeReply.optimisations", kOwnComputation},
      {"ComputeReply.compute_ms", kOwnComputation},
      {"Down.tick", kPeer},
      {"Down.incoming", kPeer},
      {"Envelope.from", kPeer},
      {"Envelope.to", kPeer},
      {"Envelope.sent_tick", kPeer},
      {"Envelope.seq", kPeer},
      {"Envelope.role_request", kPeer},
      {"RoleRequest.object_id", kPeer},
      {"Envelope.role_reply", kPeer},
      {"RoleReply.role", kPeer},
      {"RoleReply.position", kPeer},
      {"RoleReply.load_s", kPeer},
      {"Envelope.offer", kPeer},
      {"ConstellationOffer.auction_id", kPeer},
      {"ConstellationOffer.object_id", kPeer},
      {"ConstellationOffer.variant", kPeer},
      {"ConstellationOffer.k", kPeer},
      {"ConstellationOffer.items", kPeer},
      {"OfferedItem.partition_id", kPeer},
      {"OfferedItem.surface_index", kPeer},
      {"OfferedItem.first_viewpoint", kPeer},
      {"ConstellationOffer.start_tick", kPeer},
      {"Envelope.bid", kPeer},
      {"Bid.auction_id", kPeer},
      {"Bid.eta_s", kPeer},
      {"Bid.load_s", kPeer},
      {"Bid.cost_s", kPeer},
      {"Bid.position", kPeer},
      {"Envelope.decision", kPeer},
      {"Decision.auction_id", kPeer},
      {"Decision.object_id", kPeer},
      {"Decision.teams", kPeer},
      {"TeamAssignment.team_id", kPeer},
      {"TeamAssignment.members", kPeer},
      {"TeamAssignment.partitions", kPeer},
      {"AssignedPartition.id", kPeer},
      {"AssignedPartition.surface_index", kPeer},
      {"AssignedPartition.kind", kPeer},
      {"AssignedPartition.corners", kPeer},
      {"AssignedPartition.viewpoints", kPeer},
      {"AssignedPartition.corner_vertex", kPeer},
      {"TeamAssignment.delta_px_per_m", kPeer},
      {"Decision.object_footprint", kPeer},
      {"Decision.object_height", kPeer},
      {"Envelope.ack", kPeer},
      {"Acknowledgment.auction_id", kPeer},
      {"Acknowledgment.team_id", kPeer},
      {"Envelope.confirm", kPeer},
      {"Confirm.auction_id", kPeer},
      {"Confirm.team_id", kPeer},
      {"Confirm.lease_expiry_tick", kPeer},
      {"Envelope.cancel", kPeer},
      {"Cancel.auction_id", kPeer},
      {"Cancel.team_id", kPeer},
      {"Envelope.release", kPeer},
      {"Release.team_id", kPeer},
      {"Release.progress", kPeer},
      {"Envelope.announcement", kPeer},
      {"ObjectAnnouncement.object_id", kPeer},
      {"ObjectAnnouncement.detected_tick", kPeer},
      {"ObjectAnnouncement.center", kPeer},
      {"ObjectAnnouncement.radius", kPeer},
      {"ObjectAnnouncement.model", kPeer},
      {"ObjectAnnouncement.withdrawn", kPeer},
      {"ObjectAnnouncement.covered", kPeer},
      {"ObjectAnnouncement.released", kPeer},
      {"Envelope.heartbeat", kPeer},
      {"Heartbeat.position", kPeer},
      {"Heartbeat.velocity", kPeer},
      {"Heartbeat.role", kPeer},
      {"Heartbeat.team_id", kPeer},
      {"Heartbeat.team_progress", kPeer},
      {"Heartbeat.in_team", kPeer},
      {"Heartbeat.leases", kPeer},
      {"Lease.team_id", kPeer},
      {"Lease.expiry_tick", kPeer},
      {"Lease.keep_items", kPeer},
      {"Heartbeat.team_items", kPeer},
      {"Heartbeat.explored", kPeer},
      {"Heartbeat.team_skipped", kPeer},
      {"Release.skipped", kPeer},
      {"Envelope.ready", kPeer},
      {"Ready.team_id", kPeer},
      {"Ready.item_index", kPeer},
      {"Ready.blocked", kPeer},
      {"Ready.seen_points", kPeer},
      {"Envelope.capture_at", kPeer},
      {"CaptureAt.team_id", kPeer},
      {"CaptureAt.item_index", kPeer},
      {"CaptureAt.attempt", kPeer},
      {"CaptureAt.capture_tick", kPeer},
      {"CaptureAt.skip", kPeer},
      {"CaptureAt.seen_points", kPeer},
      {"CaptureAt.captured", kPeer},
      {"Envelope.capture_check", kPeer},
      {"CaptureCheck.team_id", kPeer},
      {"CaptureCheck.item_index", kPeer},
      {"CaptureCheck.attempt", kPeer},
      {"CaptureCheck.ok", kPeer},
      {"CaptureCheck.matched_fraction", kPeer},
  };
  return *list;
}

// Full names (without "simcov.v1.") of every field reachable from `d`.
void Walk(const Descriptor* d, std::set<std::string>& messages,
          std::set<std::string>& fields) {
  if (!messages.insert(d->full_name()).second) return;
  for (int i = 0; i < d->field_count(); ++i) {
    const google::protobuf::FieldDescriptor* f = d->field(i);
    std::string name = f->full_name();
    if (name.rfind("simcov.v1.", 0) == 0) name = name.substr(10);
    fields.insert(name);
    if (f->message_type() != nullptr) Walk(f->message_type(), messages, fields);
  }
}

std::set<std::string> FieldsOf(const std::vector<const Descriptor*>& roots) {
  std::set<std::string> messages, fields;
  for (const Descriptor* d : roots) Walk(d, messages, fields);
  return fields;
}

// What an agent receives: the replies of every call and stream it uses.
std::vector<const Descriptor*> AgentReplies() {
  return {v1::Observation::descriptor(),    // WorldDrive.Drive
          v1::PerceiveReply::descriptor(),  // Perception.Subscribe, Perceive
          v1::AbstractReply::descriptor(),  // Perception.Abstract
          v1::CheckCaptureReply::descriptor(),  // Perception.CheckCapture
          v1::ComputeReply::descriptor(),       // Constellation.Compute
          v1::Down::descriptor()};              // Broker.Connect
}

std::vector<std::string> Unlisted(const std::set<std::string>& fields) {
  std::vector<std::string> out;
  for (const std::string& f : fields) {
    if (!Allowlist().contains(f)) out.push_back(f);
  }
  return out;
}

TEST(TruthBoundaryTest, EveryFieldAnAgentReceivesIsListedWithItsReason) {
  const std::vector<std::string> unlisted = Unlisted(FieldsOf(AgentReplies()));
  EXPECT_TRUE(unlisted.empty())
      << "fields an agent receives without a reason on the allowlist: "
      << absl::StrJoin(unlisted, ", ");
}

TEST(TruthBoundaryTest, EveryListedFieldExists) {
  const std::set<std::string> fields = FieldsOf(AgentReplies());
  for (const auto& [name, reason] : Allowlist()) {
    EXPECT_TRUE(fields.contains(name)) << name << " is listed but not sent";
    EXPECT_GT(std::string(reason).size(), 10u) << name;
  }
}

// The walk reaches nested messages: the world's verdict on a capture group
// (CaptureResult, what observations carried before drones judged their own
// captures) is caught wherever an agent-facing reply would carry it. The
// admin face's StateSnapshot carries it, and every verdict field shows up.
TEST(TruthBoundaryTest, AWorldVerdictIsCaught) {
  const std::vector<std::string> unlisted =
      Unlisted(FieldsOf({v1::StateSnapshot::descriptor()}));
  const std::set<std::string> caught(unlisted.begin(), unlisted.end());
  for (const char* verdict :
       {"CaptureResult.outcome", "CaptureResult.reason",
        "CaptureResult.object_id", "CaptureResult.newly_covered_m2",
        "CaptureResult.achieved_delta_px_per_m"}) {
    EXPECT_TRUE(caught.contains(verdict)) << verdict;
  }
  // And the observation's old field is gone for good (reserved).
  EXPECT_EQ(v1::Observation::descriptor()->FindFieldByNumber(5), nullptr);
  EXPECT_TRUE(v1::Observation::descriptor()->IsReservedName("capture_results"));
}

}  // namespace
}  // namespace simcov::agent
