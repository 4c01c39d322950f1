// A drone as bidder and team member: it answers role requests, bids in
// one auction at a time (the best offer of a tick), joins the team it is
// placed in and acknowledges it, holds its constellations under the
// auctioneer's lease, flies to its viewpoint of each constellation in turn
// and captures with its teammates at the tick the leader fixes (Ready ->
// CaptureAt -> its own check of its image -> CaptureCheck), and leaves the
// team when it is done or the team dissolves (docs/agents.md, "Bids",
// "Covering", "Never two teams on one constellation: leases").
//
// The leader of a team is its first member; it judges each attempt from
// the members' checks and gives constellations up that cannot be
// captured.
#ifndef SIMCOV_AGENTS_CORE_TEAM_MEMBER_H_
#define SIMCOV_AGENTS_CORE_TEAM_MEMBER_H_

#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <vector>

#include "agents/core/agent_context.h"
#include "agents/core/messages.h"
#include "agents/core/motion.h"
#include "agents/core/role_machine.h"
#include "agents/core/types.h"

namespace simcov::agent {

// Group id of a simultaneous capture: unique per team, constellation and
// attempt.
GroupId MakeGroupId(TeamId team, int item_index, int attempt);

// Constellations this drone holds now: its confirmed team, under a valid
// lease, and the partitions not captured yet.
struct Holding {
  TeamId team_id = 0;
  ObjectId object_id = 0;
  std::vector<int> partition_ids;
};

// This drone's team as it reports it (heartbeats, its own auctioneer's
// ledgers).
struct TeamStatus {
  TeamId team_id = 0;   // current team, else the last one; 0 = none yet
  bool member = false;  // in that team now (confirmed or not)
  bool confirmed = false;
  // Constellations of that team, from the first, whose outcome this drone
  // knows (captured or given up).
  int progress = 0;
  std::vector<int> skipped;  // of those, given up (indices in the team's)
  int limit = 0;  // constellations held, from the first (member only)
};

class TeamMember {
 public:
  // What the member needs of the rest of the agent.
  class Host {
   public:
    virtual ~Host() = default;
    // This drone's own unassigned work, s (a bid's load_s).
    virtual double OwnLoadS() const = 0;
    // Team `team` gave its constellation `item_index` up (with what it saw
    // near the viewpoints): if this drone auctions it, it is planned again.
    virtual void NoteSkipped(TeamId team, int item_index,
                             const std::vector<geo::Vec2>& seen_points_m) = 0;
    // This drone runs an auction of its own.
    virtual bool auctioning() const = 0;
    // This drone observes an object.
    virtual bool observing() const = 0;
  };

  // All must outlive the member.
  TeamMember(AgentContext& ctx, RoleMachine& roles, Motion& motion, Host& host);

  bool in_team() const { return team_.has_value(); }
  bool confirmed() const { return team_ && team_->confirmed; }
  bool bidding() const { return bid_.has_value(); }
  TeamStatus status() const;
  std::optional<Holding> holding() const;
  // Partitions this drone captured (successful groups).
  int captures() const { return captures_; }

  // Any message from `from` is a sign of life of a teammate.
  void Heard(DroneId from);
  void OnRoleRequest(DroneId from, const RoleRequest& m);
  void OnOffer(DroneId from, const ConstellationOffer& m);
  void OnDecision(DroneId from, const Decision& m);
  void OnConfirm(DroneId from, const Confirm& m);
  void OnCancel(DroneId from, const Cancel& m);
  void OnRelease(DroneId from, const Release& m);
  void OnHeartbeat(DroneId from, const Heartbeat& m);
  void OnReady(DroneId from, const Ready& m);
  void OnCaptureAt(DroneId from, const CaptureAt& m);
  void OnCaptureCheck(DroneId from, const CaptureCheck& m);
  // The camera took the image of a capture: ask perception to check it.
  void OnShutter(const Shutter& s);
  void OnCaptureCheckResult(const CaptureCheckResult& r);
  // This drone's own auctioneer renews its leases (in its heartbeat): a
  // self-member takes its own team's at once.
  void ApplyOwnLeases(const std::vector<Lease>& leases);

  // The best offer of this tick gets the bid, if the drone may bid.
  void MaybeBid();
  // T_c for a bid without acknowledgment; a confirmed member's lease and
  // teammates' silence.
  void RunTimers();
  // This tick's motion and capture handshake. REQUIRES: in_team().
  void Step();

 private:
  // A member's own check of one capture attempt: in place at the capture
  // tick, and its image shows the partition (perception's answer).
  struct OwnCheck {
    int item_index = 0;
    int attempt = 0;
    GroupId group_id = 0;  // 0: not captured (not in place)
    bool at_viewpoint = false;
    int64_t shutter_tick = -1;
    RequestId request_id = 0;  // the CaptureCheckRequest, 0 = not asked
    bool reported = false;     // sent to the leader
    bool ok = false;
    double matched_fraction = 0;
    int64_t reported_tick = 0;
    int64_t sent_tick = 0;  // last (re)sent
  };
  struct OutstandingBid {
    AuctionId auction_id = 0;
    DroneId auctioneer = 0;
    int64_t sent_tick = 0;
  };
  struct Membership {
    TeamAssignment team;
    AuctionId auction_id = 0;
    DroneId auctioneer = 0;
    ObjectId object_id = 0;
    int my_index = 0;
    bool confirmed = false;
    bool finished = false;
    int64_t joined_tick = 0;
    int64_t lease_expiry_tick = 0;
    int progress = 0;
    // Constellations held, from the first: all of team.partitions unless
    // the auctioneer took the tail back (AD sharing).
    int limit = 0;
    std::map<DroneId, int64_t> heard_tick;
    int64_t last_ready_tick = -1;
    std::optional<CaptureAt> scheduled;
    GroupId awaiting_group = 0;  // captured, the camera has not said so yet
    std::optional<OwnCheck> own_check;
    int failed_attempts = 0;  // leader: failed attempts at the current item
    int64_t awaiting_since_tick = 0;
    int64_t item_started_tick = 0;  // when the team started on the item
    // Nearest this member came to its viewpoint of the item, and when.
    double nearest_m = std::numeric_limits<double>::infinity();
    int64_t nearest_tick = 0;
    // Since when the navigator has found no way to the viewpoint (-1: it
    // has one).
    int64_t unreachable_tick = -1;
    // Leader only: a member reported its viewpoint unreachable.
    bool skip_requested = false;
    // Surface points members reported with a blocked viewpoint, m.
    std::vector<geo::Vec2> seen_points_m;
    // Leader only.
    std::set<DroneId> ready;
    // Members' checks of the current attempt, and the items captured.
    std::map<DroneId, CaptureCheck> checks;
    std::set<int> captured_items;
    // Constellations given up (indices within the team's), as this drone
    // knows; the leader knows them all.
    std::vector<int> skipped_items;
    std::set<int> known_items;  // captured or given up, as this drone knows
    int attempt = 0;
    int64_t leader_capture_tick = -1;
    int64_t last_capture_at_tick = -1;
  };

  void RunBidTimer();
  void RunMemberTimers();
  void JoinTeam(const TeamAssignment& team, AuctionId auction,
                DroneId auctioneer, ObjectId object);
  void LeaveTeam(bool announce);
  // The current constellation is done: captured, or given up.
  // `skipped`: the team gave it up (this drone knows it for certain).
  void CompleteItem(bool captured = true, bool skipped = false);
  // This member's check of the current attempt is known: tell the leader.
  // REQUIRES: team_ and team_->own_check.
  void ReportCheck(bool ok, double matched_fraction);
  // Applies an auctioneer's keep_items (AD sharing).
  void KeepOnly(int keep_items);
  bool IsLeader() const;
  // The constellations of `m`'s team, from the first, whose outcome
  // (captured or given up) this drone knows: a member that caught up with
  // its leader past a notice it missed knows only that they are finished,
  // not which way, and reports no further.
  static int KnownProgress(const Membership& m);
  // Resolution a capture group claims for `part`: what its viewpoints give
  // on all of it (the plan's delta when they give nothing), px/m.
  double PartitionDeltaPxPerM(const Partition& part,
                              double plan_delta_px_per_m) const;
  void SetRole(Role role);

  AgentContext& ctx_;
  const Config& config_;
  RoleMachine& roles_;
  Motion& motion_;
  Host& host_;

  std::optional<OutstandingBid> bid_;
  std::set<AuctionId> bid_history_;
  std::optional<ConstellationOffer> best_offer_;
  DroneId best_offer_from_ = 0;
  double best_offer_cost_ = 0;
  std::optional<Membership> team_;
  TeamId last_team_id_ = 0;
  int last_team_progress_ = 0;
  std::vector<int> last_team_skipped_;
  int captures_ = 0;
};

}  // namespace simcov::agent

#endif  // SIMCOV_AGENTS_CORE_TEAM_MEMBER_H_
