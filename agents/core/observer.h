// The observe role (Sec. 4.5): a drone that detects an object nobody has
// announced announces it, approaches it to wall_distance_m, follows its
// walls with the object on its left until the loop closes, climbs beside
// it until the camera looks over the roof, asks perception's Abstract for
// the object model and the constellation service's Compute for its plan,
// and comes back down to the cruise altitude, where it hands the plan to
// Algorithm 1. The earlier detection of an object keeps it: an observer
// that hears of an earlier announcement of the same object abandons its
// own.
//
// It also keeps what the drone knows of peers' objects up to date from
// their announcements.
#ifndef SIMCOV_AGENTS_CORE_OBSERVER_H_
#define SIMCOV_AGENTS_CORE_OBSERVER_H_

#include <cstdint>
#include <optional>
#include <vector>

#include "agents/core/agent_context.h"
#include "agents/core/motion.h"
#include "agents/core/role_machine.h"
#include "agents/core/types.h"

namespace simcov::agent {

class Observer {
 public:
  // What the observer needs of the rest of the agent.
  class Host {
   public:
    virtual ~Host() = default;
    // A Compute request for `model` with the buildings this drone knows.
    virtual ComputeRequest MakeComputeRequest(RequestId request, ObjectId id,
                                              const geo::ObjectModel& model,
                                              int parallel_teams) const = 0;
    // The observed object `id` is planned and the drone is back at the
    // cruise altitude: Algorithm 1 takes it over (Alg. 1 line 8).
    virtual void ObjectPlanned(ObjectId id, const geo::ObjectModel& model,
                               const ConstellationPlan& plan) = 0;
  };

  // All must outlive the observer.
  Observer(AgentContext& ctx, RoleMachine& roles, Motion& motion, Host& host);

  bool observing() const { return observation_.has_value(); }
  // The object being observed, if any.
  std::optional<ObjectId> object_id() const;

  // The object detections of a frame, nearest first: they update the
  // observation, or start one (when the role machine allows it) on the
  // nearest that no known object explains.
  void OnObjects(const std::vector<const Detection*>& objects,
                 const PerceptionResult& p);
  void OnAbstractResult(const AbstractResult& r);
  // Whether `r` answered the observation's Compute request.
  bool OnComputeResult(const ComputeResult& r);
  void OnAnnouncement(DroneId from, const ObjectAnnouncement& m);

  // This tick's motion and service requests while observing.
  // REQUIRES: observing().
  void Step();
  // Re-announces the observed object (its extent so far), if any.
  void Announce();

 private:
  enum class Phase { kApproach, kCircle, kAscend, kAbstract, kCompute };
  struct Observation {
    ObjectId object_id = 0;
    int64_t detected_tick = 0;
    int64_t start_tick = 0;
    Phase phase = Phase::kApproach;
    std::vector<DepthSample> samples;
    geo::Vec2 face_m = geo::Vec2::Zero();  // last seen face, m
    double distance_m = 0;                 // last seen distance, m
    double bearing_world_rad = 0;          // direction to the face, rad
    int64_t seen_tick = 0;
    geo::Vec2 loop_start_m = geo::Vec2::Zero();
    double swept_rad = 0;
    double last_bearing_rad = 0;
    // Time the wall following has been held back by something in its way
    // (the drone's own map, through Motion::Steer), s; it widens the loop.
    double held_s = 0;
    // Time the map has refused the descent of an approach from above the
    // cruise altitude, s.
    double high_held_s = 0;
    double ascent_altitude_m = 0;
    // Where the ascent started: the drone climbs and descends there, beside
    // the wall, never over the roof, m.
    geo::Vec2 ascent_start_m = geo::Vec2::Zero();
    int misses = 0;
    int above = 0;  // frames in a row that show the object below the camera
    RequestId request_id = 0;
    int64_t retry_tick = -1;
    geo::ObjectModel model;
    std::optional<ConstellationPlan> plan;  // ready; leave at cruise altitude
  };

  void Start(const Detection& d, const PerceptionResult& p);
  void Finish();  // plan known, back at cruise altitude
  void Abandon();
  void AnnounceOwn(bool withdrawn);
  void SetRole(Role role);

  AgentContext& ctx_;
  const Config& config_;
  RoleMachine& roles_;
  Motion& motion_;
  Host& host_;
  int64_t next_object_seq_ = 1;
  // An observation was given up because the map refused the descent: none
  // starts again until the drone is back near the cruise altitude (off the
  // roof, as an explorer).
  bool wait_for_cruise_ = false;
  std::optional<Observation> observation_;
};

}  // namespace simcov::agent

#endif  // SIMCOV_AGENTS_CORE_OBSERVER_H_
