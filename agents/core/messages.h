// Broker payloads of the coordination protocol (Algorithm 1 and the team
// protocol around it). The broker relays them without reading them; the
// adapter converts them to and from protobuf.
#ifndef SIMCOV_AGENTS_CORE_MESSAGES_H_
#define SIMCOV_AGENTS_CORE_MESSAGES_H_

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "agents/core/types.h"

namespace simcov::agent {

// Alg. 1 line 9: who is free to bid? Broadcast by an auctioneer every T_r.
struct RoleRequest {
  ObjectId object_id = 0;  // object the auctioneer wants to assign
};

// Answer to a RoleRequest, sent to the requester only by drones free to bid.
struct RoleReply {
  Role role = Role::kExplore;
  geo::Vec3 position_m = geo::Vec3::Zero();
  double load_s = 0;  // the drone's own pending work, s
};

// One item offered in an auction: a constellation (partition).
struct OfferedItem {
  int partition_id = 0;
  int surface_index = 0;
  geo::Vec3 first_viewpoint_m = geo::Vec3::Zero();  // m
};

// Alg. 1 line 16: the constellations on offer. Broadcast, repeated every
// message period until T_a.
struct ConstellationOffer {
  AuctionId auction_id = 0;
  ObjectId object_id = 0;
  Variant variant = Variant::kAD;
  int k = 1;
  int64_t start_tick = 0;  // when the auction started; older ones win ties
  std::vector<OfferedItem> items;
};

// A bid; lower cost is a better ("higher") bid.
struct Bid {
  AuctionId auction_id = 0;
  double eta_s = 0;   // estimated time to reach the nearest offered viewpoint
  double load_s = 0;  // bidder's current load, s
  double cost_s = 0;  // eta_s + load_s
  geo::Vec3 position_m = geo::Vec3::Zero();
};

// One team of k drones and the constellations it covers, in order.
struct TeamAssignment {
  TeamId team_id = 0;
  std::vector<DroneId> members;       // member i takes viewpoint i
  std::vector<Partition> partitions;  // in covering order
  double delta_px_per_m = 0;          // planned resolution, px/m
};

// Alg. 1 line 22: the allocation. Broadcast (every bidder learns whether it
// won), repeated to members that have not acknowledged yet.
struct Decision {
  AuctionId auction_id = 0;
  ObjectId object_id = 0;
  std::vector<TeamAssignment> teams;
  geo::Polygon object_footprint;  // for obstacle bypass, m
  double object_height_m = 0;
};

// A winner accepts its place in a team (Alg. 1 line 23).
struct Ack {
  AuctionId auction_id = 0;
  TeamId team_id = 0;
};

// The auctioneer's acknowledgment of a fully acknowledged team: the team
// now holds its constellations until `lease_expiry_tick`, renewed through
// the auctioneer's heartbeats.
struct Confirm {
  AuctionId auction_id = 0;
  TeamId team_id = 0;
  int64_t lease_expiry_tick = 0;
};

// Withdrawal: a bidder cancels its bid after T_c without acknowledgment
// (team_id 0), or the auctioneer closes an auction or an unacknowledged
// team (team_id 0 = the whole auction).
struct Cancel {
  AuctionId auction_id = 0;
  TeamId team_id = 0;
};

// A member leaves a confirmed team (teammate lost, lease lapsed) and no
// longer holds its constellations. `progress` constellations were captured.
struct Release {
  TeamId team_id = 0;
  int progress = 0;
  std::vector<int> skipped = {};  // constellations the team gave up
};

// A newly detected object, or an update of it (Sec. 4.5 detection; lets
// peers associate their detections by position so one object is observed
// once). The earliest (detected_tick, announcer) wins a conflict.
struct ObjectAnnouncement {
  ObjectId object_id = 0;
  int64_t detected_tick = 0;
  geo::Vec2 center_m = geo::Vec2::Zero();  // estimate, m
  double radius_m = 0;                     // extent estimate, m
  std::optional<geo::ObjectModel> model;   // once abstracted
  bool withdrawn = false;  // the announcer yields to an earlier announcement
  // Every constellation of the object was captured, as the announcer's
  // book shows (its teams' own checks of their captures).
  bool covered = false;
  // FP: the announcer leads no team any more and gives the object up (its
  // book no longer holds it); the leaders' lowest-id one takes it over.
  bool released = false;
};

// Lease renewal carried in an auctioneer's heartbeat. AD: `keep_items` > 0
// asks the team to give back its constellations from that index on (it
// keeps the one it is working on), so that free drones can take them.
struct Lease {
  TeamId team_id = 0;
  int64_t expiry_tick = 0;
  int keep_items = 0;  // 0 = keep all
};

// Broadcast every message period (1 s, Sec. 5.1): own state, the team the
// drone is in (or was last in) and its progress, and lease renewals.
struct Heartbeat {
  geo::Vec3 position_m = geo::Vec3::Zero();
  geo::Vec3 velocity_mps = geo::Vec3::Zero();
  Role role = Role::kExplore;
  TeamId team_id = 0;     // current or last team, 0 = none
  int team_progress = 0;  // constellations of that team captured
  bool in_team = false;   // still holding that team's constellations
  // How many of the team's constellations (from the first) the drone holds
  // in total; fewer than assigned once it gave some back. 0 = none.
  int team_items = 0;
  std::vector<Lease> leases;
  // With the explored end: the ground cells it knows to be seen
  // (ExploredMap::bits); empty otherwise.
  std::string explored;
  // Constellations of that team it gave up (indices within the team's), as
  // the drone knows; its leader knows them all.
  std::vector<int> team_skipped;
};

// A team member is at its viewpoint of constellation `item_index`.
// Seen surface points one Ready or CaptureAt carries at most.
inline constexpr int kMaxSeenPoints = 64;

struct Ready {
  TeamId team_id = 0;
  int item_index = 0;
  // The member cannot reach its viewpoint (inside or too near a building
  // learnt of after the plan was made): the team gives the item up.
  bool blocked = false;
  // With `blocked`: surface points seen near the viewpoint (of buildings
  // nobody has modelled), m; the re-plan avoids them.
  std::vector<geo::Vec2> seen_points_m = {};
};

// The team leader fixes the tick at which every member captures.
struct CaptureAt {
  TeamId team_id = 0;
  int item_index = 0;
  int attempt = 0;
  int64_t capture_tick = 0;
  // The leader gives constellation `item_index` up (unreachable, or not
  // captured within item_timeout_s); members move on to the next one.
  bool skip = false;
  // With `skip`: surface points the team has seen near the given-up
  // viewpoints, m; the auctioneer's re-plan avoids them.
  std::vector<geo::Vec2> seen_points_m = {};
  // Constellation `item_index` was captured at attempt `attempt`: every
  // member's own check passed; members move on to the next one.
  bool captured = false;
};

// A member's own check of its image of a capture, to the team leader: it
// was at its viewpoint at the shutter's tick and the image shows the
// partition at the planned distance.
struct CaptureCheck {
  TeamId team_id = 0;
  int item_index = 0;
  int attempt = 0;
  bool ok = false;
  double matched_fraction = 0;  // partition samples the image showed, 0..1
};

using Payload =
    std::variant<RoleRequest, RoleReply, ConstellationOffer, Bid, Decision, Ack,
                 Confirm, Cancel, Release, ObjectAnnouncement, Heartbeat, Ready,
                 CaptureAt, CaptureCheck>;

// Name of the payload type, for per-type message counters.
std::string_view PayloadName(const Payload& payload);

// A broker envelope. `to` = 0 broadcasts to every other drone; the broker
// does not echo a broadcast back to its sender.
struct Envelope {
  DroneId from = 0;
  DroneId to = 0;
  int64_t sent_tick = 0;  // stamped by the sender
  Payload payload;
};

}  // namespace simcov::agent

#endif  // SIMCOV_AGENTS_CORE_MESSAGES_H_
