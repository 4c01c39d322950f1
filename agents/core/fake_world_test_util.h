// Test fixture: a small in-process world for agent tests. Boxes stand for
// buildings; fake kinematics, a ray-cast "perception", Abstract and
// Compute doubles, simultaneous-capture checks, and a lockstep broker with
// latency, seeded loss and a scripted drop filter. Drones without an agent
// ("scripted") are played by the test through Inject() / TakeFor().
#ifndef SIMCOV_AGENTS_CORE_FAKE_WORLD_TEST_UTIL_H_
#define SIMCOV_AGENTS_CORE_FAKE_WORLD_TEST_UTIL_H_

#include <functional>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <vector>

#include "agents/core/agent.h"

namespace simcov::agent::testing {

struct Box {
  geo::Vec2 min_m = geo::Vec2::Zero();
  geo::Vec2 max_m = geo::Vec2::Zero();
  double height_m = 10;
  bool obstacle = false;  // avoided, never covered
};

struct WorldOptions {
  int latency_ticks = 1;        // broker latency, ticks
  double loss = 0;              // loss probability per envelope and receiver
  uint64_t seed = 1;            // channel loss
  int service_delay_ticks = 5;  // Abstract / Compute answer after, ticks
  double max_speed_mps = 8;
  double max_accel_mps2 = 4;
  double camera_range_m = 40;
  double capture_tolerance_m = 1.0;  // max distance to the viewpoint, m
  // Also see the roof of a box below the camera (points where rays in the
  // lower half of the field of view meet it), as the real camera does;
  // off, a box lower than the drone shows its walls only.
  bool roof_points = false;
};

class FakeWorld {
 public:
  // Drones 1..num_agents run an Agent built from `base` (id and
  // num_drones set per drone); num_agents+1..num_drones are scripted.
  FakeWorld(const WorldOptions& options, std::vector<Box> boxes,
            const Config& base, int num_agents, int num_drones);

  void Step();
  int64_t tick() const { return tick_; }
  double time_s() const { return tick_ * base_.tick_s; }

  // Scripted drones.
  void Inject(DroneId from, DroneId to, Payload payload);
  std::vector<Envelope> TakeFor(DroneId scripted);
  void SetScriptedPosition(DroneId id, const geo::Vec3& p);

  // Everything real agents sent (whether delivered or not), in order.
  const std::vector<Envelope>& sent() const { return sent_; }
  void ClearSent() { sent_.clear(); }

  Agent& agent(DroneId id) { return *agents_.at(id); }
  const DroneState& state(DroneId id) const { return states_.at(id); }
  void Kill(DroneId id) { states_[id].alive = false; }
  void Teleport(DroneId id, const geo::Vec3& p) { states_[id].position_m = p; }

  // Returns true for an envelope to drop on its way to `to`.
  std::function<bool(const Envelope&, DroneId to)> drop;
  // Called with every agent's output, right after its Step (before the
  // world acts on it).
  std::function<void(DroneId id, const TickOutput& out)> on_output;
  // Returns true when drone `id`'s own check of its image of capture group
  // `group` is to fail (as if the image did not show the partition).
  std::function<bool(DroneId id, const CaptureCommand& capture)> fail_check;
  // Own checks that failed so far (drone, group).
  int failed_checks() const { return failed_checks_; }
  // Drone `id` said done in its last step (TickOutput::done).
  bool done(DroneId id) const { return done_.contains(id); }
  // Every live agent said done in its last step.
  bool AllDone() const;

  // Checks and results.
  int double_holdings() const { return double_holdings_; }
  int min_separation_violations() const { return separation_violations_; }
  int collisions() const { return collisions_; }
  int successful_captures() const { return successful_captures_; }
  bool AllCovered() const;
  int covered_boxes() const;
  // Every Compute request real agents made, in order.
  const std::vector<ComputeRequest>& compute_requests() const {
    return compute_requests_;
  }
  // Ticks in which some constellation was held (by any team).
  int64_t holding_ticks() const { return holding_ticks_; }

 private:
  struct Delivery {
    int64_t due_tick;
    DroneId to;
    Envelope envelope;
  };
  std::vector<ComputeRequest> compute_requests_;
  PerceptionResult Perceive(DroneId id) const;
  void Integrate(DroneId id, const MotionSetpoint& sp);
  void Route(const Envelope& e);
  void CheckInvariants();
  int BoxOf(const geo::Polygon& footprint) const;

  WorldOptions options_;
  std::vector<Box> boxes_;
  Config base_;
  int num_agents_;
  int num_drones_;
  int64_t tick_ = 0;
  std::mt19937_64 rng_;
  std::map<DroneId, std::unique_ptr<Agent>> agents_;
  std::map<DroneId, DroneState> states_;
  std::map<DroneId, MotionSetpoint> setpoints_;
  std::vector<Delivery> in_flight_;
  std::map<DroneId, std::vector<Envelope>> scripted_inbox_;
  std::vector<Envelope> sent_;

  std::map<DroneId, std::vector<std::pair<int64_t, PerceptionResult>>>
      perceptions_;
  std::map<DroneId, std::vector<std::pair<int64_t, AbstractResult>>> abstracts_;
  std::map<DroneId, std::vector<std::pair<int64_t, ComputeResult>>> computes_;
  // Images the drones' shutters took: the drone's state and its command.
  struct Image {
    DroneState state;
    CaptureCommand command;
  };
  std::map<DroneId, std::map<GroupId, Image>> images_;
  std::map<DroneId, std::vector<Shutter>> shutters_;
  std::map<DroneId, std::vector<std::pair<int64_t, CaptureCheckResult>>>
      checks_;

  // Coverage truth: plans handed out per object id (a full plan, then the
  // re-plans of given-up walls, whose partitions the auctioneer numbers on
  // from the highest id it holds), captured partitions.
  struct PlanRecord {
    ConstellationPlan plan;
    int id_offset = 0;
  };
  std::map<ObjectId, std::vector<PlanRecord>> plans_;
  std::map<ObjectId, int> object_box_;
  std::map<ObjectId, std::set<int>> captured_;

  int double_holdings_ = 0;
  int separation_violations_ = 0;
  int collisions_ = 0;
  int successful_captures_ = 0;
  int failed_checks_ = 0;
  int64_t holding_ticks_ = 0;
  std::set<DroneId> done_;
};

}  // namespace simcov::agent::testing

#endif  // SIMCOV_AGENTS_CORE_FAKE_WORLD_TEST_UTIL_H_
