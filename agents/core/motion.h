// Motion of the drone agent: where to fly and how, as a setpoint for the
// world's flight controller. Every setpoint comes from the drone's own
// navigator (nav/navigator.h): the height map its depth frames build, the
// planner with a status on it, and ORCA among the peers whose broadcasts it
// heard. A goal goes in (GoTo) and a setpoint and a status come out;
// exploring (Sec. 4.5) is a chain of pass-through goals, an FP follower's
// slot is a goal, and the other parts' own manoeuvres (wall following,
// ascent, hovering) go through Steer, which keeps them clear of peers and of
// what the frames showed.
//
// Beside those, what the other parts ask of what the drone knows of
// obstacles: whether a viewpoint fits the map or lies in a building whose
// model it was told of, and what the map shows around a place (the others
// of a Compute request, the points that blocked a viewpoint).
#ifndef SIMCOV_AGENTS_CORE_MOTION_H_
#define SIMCOV_AGENTS_CORE_MOTION_H_

#include <cstdint>
#include <optional>
#include <vector>

#include "agents/core/agent_context.h"
#include "agents/core/explorer.h"
#include "agents/core/known_models.h"
#include "agents/core/nav/map_frame.h"
#include "agents/core/nav/navigator.h"
#include "agents/core/types.h"

namespace simcov::agent {

// Paths and viewpoints keep this much beyond the 3 m separation from what
// the map shows (and drones from each other), so that control error does
// not cross the threshold, m.
inline constexpr double kClearanceMarginM = 0.5;

// The navigator's options for a drone of `config`: the map over the area
// (and a border beyond it), the clearance of the 3 m separation plus the
// margin, the drone's speeds and control period.
nav::NavigatorOptions NavigatorOptionsFor(const Config& config);

class Motion {
 public:
  // Where to fly to, and how to arrive.
  struct Goal {
    geo::Vec3 position_m = geo::Vec3::Zero();
    double yaw_rad = 0;    // heading taken near the goal, rad
    double pitch_rad = 0;  // camera pitch taken near the goal, rad
    bool hold = false;     // hold the position at the goal (a viewpoint)
  };

  // Reads the drone's state, peers and known objects from `ctx`, which
  // must outlive it.
  explicit Motion(const AgentContext& ctx);

  // The map points of a frame.
  void OnFrame(const nav::MapFrame& frame);

  // Setpoints; each is this tick's whole command, and one of them is
  // called per tick.
  MotionSetpoint GoTo(const Goal& goal);
  // An explorer's straight legs and random turns at the cruise altitude:
  // a leg the map says has no way (or whose end is blocked) is turned away
  // from.
  MotionSetpoint Explore();
  // FP: a follower's slot beside its leader; it explores alone once the
  // leader has been silent for member_timeout_s.
  MotionSetpoint FollowLeader();
  MotionSetpoint Hover();
  // Hover, climbing or descending to the cruise altitude.
  MotionSetpoint HoverAtCruise();
  // A manoeuvre of another part: velocity `v` with the given heading and
  // camera pitch, kept clear of peers and of what the map shows.
  MotionSetpoint Steer(const geo::Vec3& v, double yaw_rad,
                       double pitch_rad = 0);
  // Horizontal velocity back to `at` (at most 1 m/s), m/s.
  geo::Vec2 HoldHorizontal(const geo::Vec2& at) const;

  // How the last setpoint's flight stands.
  nav::NavStatus status() const { return nav_.status(); }
  // The goal the last GoTo could not reach (no path, or the goal blocked on
  // the map): the caller gives it up.
  bool Unreachable() const {
    return status() == nav::NavStatus::kNoPath ||
           status() == nav::NavStatus::kGoalBlocked;
  }

  // Models of objects the drone was told of (its own Abstract results,
  // peers' announcements), for InsideKnownBuilding.
  void SetFootprint(ObjectId id, const geo::Polygon& footprint,
                    double height_m);
  void ForgetFootprint(ObjectId id);
  // A known footprint lies under (or within 1 m of) viewpoint `p` and
  // reaches up to it: the viewpoint cannot be reached.
  bool InsideKnownBuilding(const geo::Vec3& p) const;
  // Whether `p` is clear on the map with everything around it seen.
  bool ViewpointFits(const geo::Vec3& p) const { return nav_.ViewpointFits(p); }
  // Whether something seen on the map stands within the clearance of `p`
  // (unknown space does not count): a viewpoint there does not fit.
  bool SeenBlocks(const geo::Vec3& p) const;
  // Centres of the occupied columns within the clearance of `p` that reach
  // up to its clearance floor, at most kMaxSeenPoints of them, nearest
  // first: what blocks a viewpoint there.
  std::vector<geo::Vec2> BlockingPoints(const geo::Vec3& p) const;
  // The buildings and obstacles the map shows within `radius_m` of
  // `center_m` as prisms (footprint, walls and height), leaving out those
  // that overlap `exclude` (the object a plan is made for).
  std::vector<geo::ObjectModel> SeenAround(const geo::Vec2& center_m,
                                           double radius_m,
                                           const geo::Polygon& exclude) const;
  const nav::HeightMap& map() const { return nav_.map(); }
  const nav::Navigator& navigator() const { return nav_; }

  // Where the drone last planned to fly to, m.
  const geo::Vec3& target() const { return target_; }

  // Whether a peer is near enough that the avoidance of peers may act on it
  // within its look-ahead (closer than the two discs plus time_horizon_s at
  // both speeds, within the vertical clearance): the drone then shares its
  // state at the control rate, since a peer's position extrapolated over a
  // quarter second misses an acceleration by up to 0.5 m between two
  // drones, all of the margin the discs keep beyond the 3 m separation.
  bool PeerInAvoidanceRange() const;

 private:
  std::vector<nav::NavPeer> Peers() const;
  // Horizontal velocity `horizontal_mps`, climbing or descending to the
  // cruise altitude, heading kept; through Steer.
  MotionSetpoint AtCruise(const geo::Vec2& horizontal_mps);
  MotionSetpoint FromNav(const nav::NavSetpoint& s) const;
  // Where peer `p` is now, extrapolated from its last state (at most 2 s).
  geo::Vec3 PeerPositionNow(const Peer& p) const;
  double Time() const {
    return static_cast<double>(ctx_.tick) * config_.tick_s;
  }

  // What the last setpoint was, and at which tick.
  enum class Kind { kNone, kGoTo, kExplore, kFollow, kSteer };
  void Mark(Kind kind) {
    kind_ = kind;
    kind_tick_ = ctx_.tick;
  }
  // The last tick's setpoint was of `kind`: its goal and status carry on.
  bool Continuing(Kind kind) const {
    return kind_ == kind && kind_tick_ >= ctx_.tick - 2 &&
           kind_tick_ < ctx_.tick;
  }

  const AgentContext& ctx_;
  const Config& config_;
  const nav::NavigatorOptions options_;
  nav::PlannerOptions seen_only_;  // unknown columns free unless seen
  nav::Navigator nav_;
  Explorer explorer_;
  KnownModels models_;  // models of objects the drone was told of

  // Explore: the current leg's end.
  std::optional<geo::Vec3> leg_end_;
  double leg_started_s_ = 0;
  // FP: the follower's slot, re-taken when the leader moved on.
  std::optional<geo::Vec3> slot_;

  geo::Vec3 target_ = geo::Vec3::Zero();
  bool airborne_ = false;  // took off (reached the cruise altitude once)
  Kind kind_ = Kind::kNone;
  int64_t kind_tick_ = -1;
};

}  // namespace simcov::agent

#endif  // SIMCOV_AGENTS_CORE_MOTION_H_
