// The drone agent's decision engine: a deterministic, tick-driven state
// machine of Fig. 2 (explore, observe, auction, cover) running Algorithm 1
// as auctioneer and the bidding and team protocol around it.
//
// An adapter drives it: once per world tick it passes a TickInput (own
// state, the perception and service results that arrived, the broker
// envelopes delivered at this tick) to Step() and carries out the
// TickOutput (motion setpoint, outgoing envelopes, service calls, an
// optional capture). The agent knows only its own state, its sensors and
// what peers told it. Not thread-safe; one instance per drone.
//
// Agent composes the parts that decide (docs/agents.md, "Parts of the
// agent"): the role machine, the observer, the team member, the
// auctioneer and the navigator, which share an AgentContext. It hands
// each input to the parts it concerns and runs them in a fixed order.
#ifndef SIMCOV_AGENTS_CORE_AGENT_H_
#define SIMCOV_AGENTS_CORE_AGENT_H_

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "absl/status/statusor.h"
#include "agents/core/agent_context.h"
#include "agents/core/auctioneer.h"
#include "agents/core/config.h"
#include "agents/core/explored_map.h"
#include "agents/core/messages.h"
#include "agents/core/motion.h"
#include "agents/core/observer.h"
#include "agents/core/role_machine.h"
#include "agents/core/team_member.h"
#include "agents/core/tick_io.h"
#include "agents/core/types.h"

namespace simcov::agent {

class Agent : private Observer::Host,
              private TeamMember::Host,
              private Auctioneer::Host {
 public:
  // Fails when `config` does not validate.
  static absl::StatusOr<std::unique_ptr<Agent>> Create(const Config& config);

  // REQUIRES: config.Validate().ok().
  explicit Agent(const Config& config);

  // Advances the agent to `input.tick`. Ticks must increase.
  TickOutput Step(const TickInput& input);

  Role role() const { return roles_.role(); }
  // Simulated seconds spent in each role, indexed by Role.
  const std::array<double, kRoleCount>& role_seconds() const {
    return roles_.seconds();
  }

  // Constellations this drone holds now: its confirmed team, under a valid
  // lease, and the partitions not captured yet.
  using Holding = agent::Holding;
  std::optional<Holding> holding() const;

  // Objects this drone auctions (own, with constellations not yet known
  // to be captured).
  int own_objects() const { return auctioneer_.own_objects(); }
  // Partitions this drone captured as a team member (successful groups).
  int captures() const { return member_.captures(); }
  // Objects this drone knows to be covered (own and announced).
  int covered_objects() const { return static_cast<int>(ctx_.covered.size()); }
  // Fraction of the area this drone knows to be seen (explored end only).
  double explored_fraction() const { return explored_.Fraction(); }
  // Where the drone last planned to fly to (for logs), m.
  const geo::Vec3& nav_target() const { return motion_.target(); }
  nav::NavStatus nav_status() const { return motion_.status(); }
  const Motion& motion() const { return motion_; }
  int64_t tick() const { return ctx_.tick; }
  const DroneState& state() const { return ctx_.self; }

 private:
  // Inputs, in the order Step takes them.
  void HandleServiceResults(const TickInput& in);
  void HandlePerception(const PerceptionResult& p);
  void HandleEnvelope(const Envelope& e);
  void OnHeartbeat(DroneId from, int64_t sent_tick, const Heartbeat& m);
  // Outputs: this tick's motion (by the part whose role it is), and the
  // heartbeat and announcements when due.
  void Behave();
  void MaybeHeartbeat();

  // What the drone is engaged in, for the role machine's guards.
  RoleMachine::Activity CurrentActivity() const;

  // Observer::Host.
  ComputeRequest MakeComputeRequest(RequestId request, ObjectId id,
                                    const geo::ObjectModel& model,
                                    int parallel_teams) const override;
  void ObjectPlanned(ObjectId id, const geo::ObjectModel& model,
                     const ConstellationPlan& plan) override;
  // TeamMember::Host.
  double OwnLoadS() const override;
  void NoteSkipped(TeamId team, int item_index,
                   const std::vector<geo::Vec2>& seen_points_m) override;
  bool auctioning() const override;
  bool observing() const override;
  // Auctioneer::Host.
  TeamStatus team_status() const override;
  std::optional<ObjectId> observed_object() const override;
  void HeartbeatNow() override;

  AgentContext ctx_;
  const Config& config_ = ctx_.config;
  RoleMachine roles_{config_, [this] { return CurrentActivity(); }};
  // With the explored end: the ground this drone and its peers have seen.
  ExploredMap explored_;
  Motion motion_{ctx_};
  Observer observer_{ctx_, roles_, motion_, *this};
  TeamMember member_{ctx_, roles_, motion_, *this};
  Auctioneer auctioneer_{ctx_, roles_, motion_, *this};
  int64_t last_heartbeat_tick_ = -1000000;
  int64_t last_announce_tick_ = -1000000;
  int64_t last_perceive_tick_ = -1000000;
};

}  // namespace simcov::agent

#endif  // SIMCOV_AGENTS_CORE_AGENT_H_
