// The drone as auctioneer of its own objects (Algorithm 1): it keeps the
// book of each object it found (or took over) with the state of every
// constellation, runs role requests and auctions for what is free, decides
// and confirms teams, and keeps a ledger of each confirmed team whose
// lease it renews in its heartbeats. Also what goes with the book: the
// re-plans of given-up constellations, AD's re-plan for the number of
// parallel teams and its sharing of long queues, the adoption of a failed
// announcer's objects, and FP's fixed teams (docs/agents.md, "Algorithm 1
// as implemented", "Never two teams on one constellation: leases",
// "Variants").
//
// auctioneer.cc holds Algorithm 1's phases; auctioneer_book.cc the book
// and the team ledgers.
#ifndef SIMCOV_AGENTS_CORE_AUCTIONEER_H_
#define SIMCOV_AGENTS_CORE_AUCTIONEER_H_

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <vector>

#include "agents/core/agent_context.h"
#include "agents/core/allocation.h"
#include "agents/core/messages.h"
#include "agents/core/motion.h"
#include "agents/core/role_machine.h"
#include "agents/core/team_member.h"
#include "agents/core/types.h"

namespace simcov::agent {

class Auctioneer {
 public:
  // What the auctioneer needs of the rest of the agent.
  class Host {
   public:
    virtual ~Host() = default;
    // This drone's own team, as the member reports it.
    virtual TeamStatus team_status() const = 0;
    bool in_team() const { return team_status().member; }
    // The object this drone observes, if any.
    virtual std::optional<ObjectId> observed_object() const = 0;
    // Send the heartbeat (with the leases) at this tick.
    virtual void HeartbeatNow() = 0;
  };

  // All must outlive the auctioneer.
  Auctioneer(AgentContext& ctx, RoleMachine& roles, Motion& motion, Host& host);

  bool auctioning() const { return auction_.has_value(); }
  // Objects in the book (own, with constellations not yet known to be
  // captured).
  int own_objects() const { return static_cast<int>(book_.size()); }
  // The load of this drone's own free constellations, those of object
  // `except` left out, s.
  double OwnLoadS(ObjectId except = 0) const;
  // A Compute request for `model` with the buildings this drone knows
  // (own objects and those announced with a model).
  ComputeRequest MakeComputeRequest(RequestId request, ObjectId id,
                                    const geo::ObjectModel& model,
                                    int parallel_teams) const;

  // Its own observation planned object `id`: into the book, and the next
  // role request at once (Alg. 1 line 8); FP gives it to the fixed team.
  void AddObservedObject(ObjectId id, const geo::ObjectModel& model,
                         const ConstellationPlan& plan);
  // Team `team` gave its constellation `item_index` up: if this drone
  // auctions it, it is planned again later.
  void NoteSkipped(TeamId team, int item_index,
                   const std::vector<geo::Vec2>& seen_points_m);

  // Any message from `from` is a sign of life of a ledger's member.
  void Heard(DroneId from);
  void OnRoleReply(DroneId from, const RoleReply& m);
  // An older auction's offer closes a younger own one short of bids.
  void OnOffer(DroneId from, const ConstellationOffer& m);
  void OnBid(DroneId from, const Bid& m);
  void OnAck(DroneId from, const Ack& m);
  void OnCancel(DroneId from, const Cancel& m);
  void OnRelease(DroneId from, const Release& m);
  void OnHeartbeat(DroneId from, const Heartbeat& m);
  // Re-plans, adoptions and AD re-plans; other results are ignored.
  void OnComputeResult(const ComputeResult& r);

  // Step parts, in call order: ledgers (progress, sharing, leases that
  // ended), orphans, re-plans of given-up constellations, Algorithm 1.
  void RunLedgers();
  // Takes over the objects of an announcer that fell silent (failed) while
  // they were still in its book; forgets its objects without a model.
  void AdoptOrphans();
  // Objects whose only pending constellations were given up are planned
  // again for those walls, with what is known now (at most twice; then
  // they are given up for good).
  void ReplanSkipped();
  void Run();

  // The leases of the teams still renewed, extended from now (for the
  // heartbeat).
  std::vector<Lease> RenewLeases();
  // Re-announces the objects of the book, and those it covered.
  void Announce();

 private:
  // kSkipped: a team gave it up (unreachable viewpoint); planned again
  // once nothing else of the object is pending.
  enum class ItemState { kFree, kOffered, kAssigned, kDone, kSkipped };
  struct ObjectBook {
    ObjectId id = 0;
    geo::ObjectModel model;
    ConstellationPlan plan;
    std::vector<ItemState> state;
    int replans = 0;  // of given-up constellations
    // Surface points teams saw near the viewpoints they gave up, m.
    std::vector<geo::Vec2> seen_points_m;
  };
  enum class Phase { kIdle, kAwaitReplies, kCollectBids, kReplan, kAwaitAcks };
  struct PendingTeam {
    TeamAssignment assignment;
    std::vector<int> item_indices;
    std::set<DroneId> acked;
    bool confirmed = false;
    bool failed = false;  // a member withdrew before confirmation
  };
  struct CurrentAuction {
    AuctionId id = 0;
    ObjectId object_id = 0;
    std::vector<int> items;  // plan indices on offer
    int needed = 0;          // bids that let the auction decide early
    std::map<DroneId, BidInfo> bids;
    int64_t start_tick = 0;
    int64_t last_offer_tick = 0;
    int64_t decision_tick = 0;
    int64_t last_decision_tick = 0;
    RequestId replan_request = 0;
    int replan_teams = 0;
    std::vector<PendingTeam> teams;
    bool fixed_team = false;  // FP: no bidding, the team is given
  };
  // A confirmed team as its auctioneer keeps it.
  struct TeamLedger {
    ObjectId object_id = 0;
    std::vector<DroneId> members;
    std::vector<int> item_indices;  // in covering order
    int progress = 0;
    std::map<DroneId, int64_t> heard_tick;
    int64_t created_tick = 0;
    int64_t lease_expiry_tick = 0;
    bool renewing = true;
    // AD sharing: the team was asked to keep only its first `keep` items;
    // each member's answer (how many it still holds) until all gave back.
    int keep = 0;
    std::map<DroneId, int> holds;
  };

  // Algorithm 1 (auctioneer.cc).
  void StartAuction();
  void Allocate();
  void SendDecision();
  void CloseAuction(bool success);
  void FailTeam(PendingTeam& team);
  int64_t AckDeadlineTick() const;
  void StartFixedTeam(ObjectId id);
  // Free drones that answered the last role request, plus this drone
  // unless it covers.
  int FreeDronesSeen() const;

  // The book and the ledgers (auctioneer_book.cc).
  // A report of team progress: the first `progress` constellations are
  // finished, `skipped` of them (indices within the team's) given up.
  void MarkProgress(TeamLedger& ledger, int progress,
                    const std::vector<int>& skipped);
  // AD: free drones answered a role request and no constellation is free:
  // ask the team with the longest queue to give its tail back.
  void ShareLongestQueue(int free_drones);
  // The ledger's team as one could share it: the items it would give back
  // (0 when sharing is off, pending, or not worth it).
  int ShareableItems(const TeamLedger& ledger, int free_teams) const;
  // Members gave the asked-for tail back: it is free for auctions again.
  void ReleaseSharedTail(TeamLedger& ledger);
  void AnnounceOwn(ObjectId id, bool covered = false, bool released = false);
  // FP, a drone that leads no team: gives its objects up (announced
  // released) once no auction or team of its own works on them.
  void HandOver();
  // Every constellation of own object `id` was captured.
  void MarkCovered(ObjectId id);
  void SetRole(Role role);

  AgentContext& ctx_;
  const Config& config_;
  RoleMachine& roles_;
  Motion& motion_;
  Host& host_;

  int64_t next_auction_seq_ = 1;
  std::map<ObjectId, ObjectBook> book_;
  Phase phase_ = Phase::kIdle;
  int64_t next_request_tick_ = 0;
  int64_t request_tick_ = 0;
  std::set<DroneId> free_drones_;
  std::optional<CurrentAuction> auction_;
  std::map<TeamId, TeamLedger> ledgers_;
  std::map<RequestId, ObjectId> skipped_replans_;
  std::map<RequestId, ObjectId> adopt_requests_;  // Compute for orphans
  std::set<ObjectId> adopted_;      // orphans taken over (or being planned)
  std::set<ObjectId> covered_own_;  // re-announced as covered
  // Objects given up (HandOver), with how many more times to announce
  // them released (in case one announcement is lost).
  std::map<ObjectId, int> released_;
};

}  // namespace simcov::agent

#endif  // SIMCOV_AGENTS_CORE_AUCTIONEER_H_
