// What several parts of the drone agent read and write: its own state at
// the current tick, the peers it has heard, the objects it knows, the
// step's output and the way out for messages. One per agent, owned by
// Agent and passed by reference to each part; no part keeps a copy.
//
// Also the small helpers the parts share (plane projections, angles, FP's
// fixed teams, ids).
#ifndef SIMCOV_AGENTS_CORE_AGENT_CONTEXT_H_
#define SIMCOV_AGENTS_CORE_AGENT_CONTEXT_H_

#include <cstdint>
#include <deque>
#include <map>
#include <numbers>
#include <optional>
#include <set>
#include <vector>

#include "agents/core/config.h"
#include "agents/core/messages.h"
#include "agents/core/tick_io.h"
#include "agents/core/types.h"

namespace simcov::agent {

// An object this drone knows of: observed by itself, or announced.
struct KnownObject {
  ObjectId id = 0;
  int64_t detected_tick = 0;
  geo::Vec2 center_m = geo::Vec2::Zero();
  double radius_m = 0;
  bool has_model = false;
  std::optional<geo::ObjectModel> model;  // from the announcement
  int64_t announced_tick = -1;            // last announcement heard
  DroneId announced_by = 0;  // its sender, the drone whose book holds it
  bool released = false;     // that announcement gave the object up (FP)
};

// A peer as this drone last heard of it.
struct Peer {
  geo::Vec3 position_m = geo::Vec3::Zero();
  geo::Vec3 velocity_mps = geo::Vec3::Zero();
  int64_t heard_tick = 0;
  int64_t state_tick = 0;  // tick of the position
  Role role = Role::kExplore;
  TeamId team_id = 0;
};

struct AgentContext {
  explicit AgentContext(const Config& c) : config(c) {}

  const Config config;
  int64_t tick = -1;  // the tick being stepped (the last one between steps)
  DroneState self;    // own state at `tick`
  // The output of the step under way; null between steps.
  TickOutput* out = nullptr;
  // Envelopes this drone sent itself, handled at the start of the next step.
  std::deque<Envelope> self_queue;
  std::map<DroneId, Peer> peers;  // every drone heard from
  std::map<ObjectId, KnownObject> known;
  // Objects covered as this drone knows: its own books finished, and
  // peers' announcements. The mission is done once it holds object_count.
  std::set<ObjectId> covered;
  std::optional<PerceptionResult> last_perception;
  RequestId next_request = 1;  // service-call ids, unique per agent
  // Peers silent for member_timeout_s, taken as failed for good (FP's
  // teams re-form round them: FpTeams).
  std::set<DroneId> failed;

  RequestId NewRequestId() { return next_request++; }
  // Adds to `failed` the peers not heard for member_timeout_s.
  void NoteFailures();
  // To one drone; to itself through self_queue. REQUIRES: out.
  void Send(DroneId to, Payload payload);
  // To every other drone, and to itself too with `loopback`.
  // REQUIRES: out.
  void Broadcast(Payload payload, bool loopback);
  // The known object whose extent (plus association_margin_m) holds `p`.
  std::optional<ObjectId> Associate(const geo::Vec2& p) const;
};

inline constexpr double kPi = std::numbers::pi;

inline geo::Vec2 Xy(const geo::Vec3& v) { return v.head<2>(); }
double Wrap(double a);  // to [-pi, pi]
double Clamp(double v, double lo, double hi);

inline DroneId AnnouncerOf(ObjectId id) {
  return static_cast<DroneId>(id / kObjectIdStride);
}
inline DroneId AuctioneerOf(AuctionId id) {
  return static_cast<DroneId>(id / kAuctionIdStride);
}

// FP's teams of k among drones 1 … m, given the drones known to have
// failed. Fixed team t (drones t·k+1 … t·k+k) stands while none of its
// members failed; the living members of the broken ones and the drones
// left over when k does not divide m, in id order, form further teams of k
// (the drones left after that explore alone). Each team in id order, its
// first drone the leader; teams in the order of their leaders.
std::vector<std::vector<DroneId>> FpTeams(const Config& config,
                                          const std::set<DroneId>& failed);
// The team of drone `config.id` among FpTeams; empty when it is in none.
std::vector<DroneId> FpTeam(const Config& config,
                            const std::set<DroneId>& failed = {});
// Its first drone, the leader; 0 when the drone is in no team.
DroneId FpLeader(const Config& config, const std::set<DroneId>& failed = {});

// Straight-line time from `from` to the nearest offered viewpoint at the
// cruise speed, s (a bid's eta_s).
double EtaS(const Config& config, const geo::Vec3& from,
            const std::vector<OfferedItem>& items);

// Appends the points of `add` not within 1 m of one in `to`, while `to`
// has fewer than `max_count`.
void AppendPoints(std::vector<geo::Vec2>& to, const std::vector<geo::Vec2>& add,
                  int max_count);

// Centre and radius of the points' ground projections; unchanged when
// `points` is empty.
void Extent(const std::vector<geo::Vec2>& points, geo::Vec2& center,
            double& radius);

}  // namespace simcov::agent

#endif  // SIMCOV_AGENTS_CORE_AGENT_CONTEXT_H_
