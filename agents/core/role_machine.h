// The role machine of Fig. 2 (docs/agents.md, "Role machine"): the drone's
// current role, the time it spent in each, the transitions allowed between
// them, and the guards that say what the drone may start in its role.
//
// The roles say what the drone does; what it is engaged in (an observation,
// a bid, a team, an auction) the other parts of the agent know, and the
// guards read it through the Activity callback. An illegal transition is a
// programming error: Set() aborts with the two roles named.
#ifndef SIMCOV_AGENTS_CORE_ROLE_MACHINE_H_
#define SIMCOV_AGENTS_CORE_ROLE_MACHINE_H_

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "agents/core/config.h"
#include "agents/core/types.h"

namespace simcov::agent {

class RoleMachine {
 public:
  // What the drone is engaged in, as the other parts know it.
  struct Activity {
    bool observing = false;  // an observation is under way
    bool in_team = false;    // a member of a team (confirmed or not)
    bool team_confirmed = false;
    bool bidding = false;     // a bid is out
    bool auctioning = false;  // an auction of its own is under way
    bool fp_leader = false;   // FP: leads a team (FpTeams)
  };

  // `activity` is asked by the guards; REQUIRES: it is callable.
  RoleMachine(const Config& config, std::function<Activity()> activity);

  Role role() const { return role_; }
  // Simulated seconds spent in each role, indexed by Role.
  const std::array<double, kRoleCount>& seconds() const { return seconds_; }

  // Counts `seconds` to the current role.
  void Advance(double seconds);

  // Changes the role; a change to the current role is none. Each change is
  // appended to `changes` (when not null) with `tick`.
  // REQUIRES: Allowed(role(), to), or the process aborts.
  void Set(Role to, int64_t tick, std::vector<RoleChange>* changes);

  // The transitions of the table in docs/agents.md, plus cover -> auction
  // (an AD auctioneer whose own team ends while its auction runs) and every
  // role to itself.
  static bool Allowed(Role from, Role to);

  // PAPER-NOTES item 4: explorers bid, and so does an auctioneer whose own
  // role request found too few free drones (it explores between rounds,
  // Alg. 1 lines 8 and 27). Observers, coverers, a drone running an
  // auction and a drone already bidding do not; nor does anyone in FP.
  bool CanBid() const;
  // An explorer with nothing else under way; in FP only a fixed team's
  // leader observes.
  bool CanStartObserving() const;
  // Algorithm 1 may run (role requests, auctions): not in FP, not while
  // observing or bidding; in a team only an AD drone whose team is
  // confirmed (it shares its teams' queues beside its own team and does not
  // bid then); otherwise an explorer or auctioneer.
  bool AuctionProcessMayRun() const;

 private:
  const Variant variant_;
  std::function<Activity()> activity_;
  Role role_ = Role::kExplore;
  std::array<double, kRoleCount> seconds_{};
};

}  // namespace simcov::agent

#endif  // SIMCOV_AGENTS_CORE_ROLE_MACHINE_H_
