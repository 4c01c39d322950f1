// A drone's flight to a goal on its own map, once per control tick: the
// HeightMap built from its frames, PlanPath on it and ORCA between drones,
// composed into a velocity setpoint with a status.
//
// Plans. A path is planned (planner.h: climb over the start, fly level,
// come down over the goal) when the goal changes, when the map changed where
// the rest of the path runs and a leg of it is no longer clear, every
// replan_period_s while the path crosses columns not seen yet, when the
// drone is pushed 2 m off it, and after a look or a back-off. When no path
// is found under the planner's known-free rule, the plan is repeated with
// unknown columns taken at their highest return (free when they have none):
// if that one finds a path, the way is only unseen and the drone flies it as
// far as it is seen (kLooking while it has to wait); if it does not, the
// outcome is the drone's (kNoPath, kGoalBlocked). A start that is not clear
// is backed off from when a return was seen within the clearance
// (kBackingOff), and looked around otherwise. A path found that detours
// through seen space where one through unseen space is much shorter (1.2 x
// + 4 m) gives way to the shorter one for up to 4 s of kLooking per goal:
// the drone turns to see the straight way rather than wind round it.
//
// Known-free rule in the controller. The drone flies a leg only as far as
// it is known clear: its stopping distance along the path (v^2 / 2a, plus a
// tick of latency and stop_margin_m) must pass SegmentClear with `from` its
// own position, so every column within the clearance of it must have been
// seen. Where it is not, the drone slows down or stops and turns the camera
// to the unseen part (kLooking) until the frames show it. A descent starts
// only once the goal column is clear at the goal's altitude on the map; the
// camera pitches down towards it on the approach. Surroundings not seen yet
// at the start (a drone that has just taken off) are looked at by a yaw
// sweep with the camera pitched steeply down, then along the way to the
// goal: the drone's own column, carved only down to its body, counts
// against it until a ray has bounded it near the ground.
//
// Avoidance. ORCA (orca.h) adjusts the horizontal velocity among peers at
// every tick; a climb or descent towards a peer within 2 x orca.radius_m
// horizontally is held. A velocity that ORCA turned away from the checked
// path must itself stop within known clear space, or is slowed until it
// does (to zero); so must the way the drone is moving while its velocity
// swings round at a turn.
//
// Camera. The drone faces its way with the camera pitched
// travel_pitch_rad, pitched down to look_pitch_rad while it waits for the
// way to be seen, and turns to the goal's yaw and pitch within
// align_distance_m of a hold goal.
//
// Not thread-safe. Deterministic: the same frames and calls give the same
// setpoints.
#ifndef SIMCOV_AGENTS_CORE_NAV_NAVIGATOR_H_
#define SIMCOV_AGENTS_CORE_NAV_NAVIGATOR_H_

#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "agents/core/nav/height_map.h"
#include "agents/core/nav/map_frame.h"
#include "agents/core/nav/orca.h"
#include "agents/core/nav/planner.h"
#include "world/geometry.h"

namespace simcov::agent::nav {

struct NavigatorOptions {
  HeightMap::Options map;
  PlannerOptions planner;
  // ORCA's max_speed_mps caps the horizontal setpoint; keep it at least
  // cruise_speed_mps.
  OrcaOptions orca;

  double cruise_speed_mps = 5;  // horizontal speed en route, m/s
  double climb_speed_mps = 2;   // vertical speed of climbs and descents, m/s
  double max_accel_mps2 = 4;    // the airframe's acceleration limit, m/s^2
  double brake_accel_mps2 = 2;  // deceleration planned for stops, m/s^2
  double tick_s = 0.05;         // control period: a setpoint's latency, s
  double stop_margin_m = 1;     // known clear beyond the stopping distance
  double arrive_tolerance_m = 0.5;  // hold goals: arrived this near, m
  double arrive_speed_mps = 0.3;    // ... this slow, m/s
  double arrive_yaw_rad = 0.1;      // ... and turned to the goal's yaw
  double pass_radius_m = 3;         // pass-through goals: arrived this near, m
  double align_distance_m = 3;      // hold goals: goal's yaw/pitch within this
  double replan_period_s = 2;       // re-plan period while the path is unseen
  double yaw_rate_rad_s = 1.57;     // the airframe's yaw rate (sweeps), rad/s
  double body_radius_m = 0.5;       // the drone's own column is carved above
  // Largest deviation from the path at a turn (sets the turn's speed), m.
  double corner_deviation_m = 0.5;
  double travel_pitch_rad = -0.2;  // camera pitch en route, rad
  double look_pitch_rad = -0.5;    // ... waiting for the way to be seen
  // ... looking at the drone's own surroundings or under a descent: the
  // bottom of a 36 degree vertical field of view near straight down.
  double look_down_pitch_rad = -1.25;
  double descent_look_m = 10;    // camera towards a descent this near, m
  double backoff_speed_mps = 1;  // backing off from something too near, m/s
  double backoff_search_m = 8;   // nearest clear point searched this far, m

  // OK when the map, planner and ORCA options are, every speed, rate,
  // distance and period is finite and positive (the pitches finite, in
  // [-pi/2, pi/2]); names the bad field and its value.
  absl::Status Validate() const;
};

struct NavGoal {
  geo::Vec3 position_m = geo::Vec3::Zero();
  double yaw_rad = 0;    // hold goals: heading to turn to, rad
  double pitch_rad = 0;  // hold goals: camera pitch to turn to, rad
  // True: stop exactly there, turned to yaw/pitch (a viewpoint). False:
  // pass through (an exploration leg): no braking, arrived within
  // pass_radius_m; the drone then holds there until the next goal.
  bool hold = true;
};

enum class NavStatus {
  kIdle,         // no goal: hovering
  kEnRoute,      // flying the path
  kArrived,      // at the goal (hold goals: holding there, turned)
  kLooking,      // waiting, camera on the way, until frames show it clear
  kNoPath,       // no way to the goal on the map: hovering
  kGoalBlocked,  // the goal itself is not clear on the map: hovering
  kBackingOff,   // too near something seen: moving to the nearest clear point
  kSteering,     // the caller's own velocity (Steer), made safe
};
std::string_view NavStatusName(NavStatus status);

struct NavSetpoint {
  geo::Vec3 velocity_mps = geo::Vec3::Zero();  // world frame, m/s
  double yaw_rad = 0;                          // heading to turn to, rad
  double pitch_rad = 0;                        // camera pitch, rad
};

// A peer's broadcast state.
struct NavPeer {
  geo::Vec3 position_m = geo::Vec3::Zero();
  geo::Vec3 velocity_mps = geo::Vec3::Zero();
};

class Navigator {
 public:
  // REQUIRES: options.Validate().ok().
  explicit Navigator(const NavigatorOptions& options);

  // Perception's map points of one frame.
  void OnFrame(const MapFrame& frame);

  // One control tick at `time_s` (non-decreasing): the drone's state, the
  // caller's goal (nullopt: none) and the peers' broadcasts (not the drone
  // itself). kNoPath and kGoalBlocked hover (zero velocity) and are re-
  // planned every replan_period_s while the map changes; the caller decides
  // what to do instead.
  NavSetpoint Step(double time_s, const geo::Vec3& position_m,
                   const geo::Vec3& velocity_mps, double yaw_rad,
                   const std::optional<NavGoal>& goal,
                   const std::vector<NavPeer>& peers);

  // One control tick of a manoeuvre of the caller's own (wall following,
  // an ascent, a hover): `desired_mps` made safe. ORCA among peers as in
  // Step; the horizontal motion may not bring the drone, at its stopping
  // distance, nearer than the clearance to a return seen on the map (nor
  // nearer than it is, when it is already), and a descent stops above a
  // seen top within the clearance. Unknown space is not held against it:
  // such a manoeuvre looks where it goes. Drops any goal.
  NavSetpoint Steer(double time_s, const geo::Vec3& position_m,
                    const geo::Vec3& velocity_mps, const geo::Vec3& desired_mps,
                    double yaw_rad, double pitch_rad,
                    const std::vector<NavPeer>& peers);

  NavStatus status() const { return status_; }
  // Outcome of the last plan under the planner's known-free rule.
  PlanStatus last_plan() const { return last_plan_; }
  // The path flown: its start, then the planner's waypoints; empty when
  // there is none.
  const std::vector<geo::Vec3>& path() const { return path_; }
  // Whether the path counts unseen columns as free (the way still to be
  // seen).
  bool path_through_unknown() const { return path_unknown_; }
  const HeightMap& map() const { return map_; }
  int64_t plans() const { return plans_; }  // PlanPath calls so far

  // Whether `p_m` is clear on the map with everything around it seen: a
  // member checks a viewpoint before it flies there.
  bool ViewpointFits(const geo::Vec3& p_m) const;

 private:
  enum class Mode { kIdle, kFollow, kLookAround, kBackOff, kHover };
  // What a mode asks of the tick, before ORCA and the map check.
  struct Command {
    geo::Vec3 velocity_mps = geo::Vec3::Zero();
    double yaw_rad = 0;
    double pitch_rad = 0;
    NavStatus status = NavStatus::kIdle;
    bool checked = false;  // the horizontal velocity was checked on the map
    // Where the map checks of the motion start (the drone, or the point of
    // the path it tracks), and the path's direction there when the drone
    // is flying it (zero otherwise).
    geo::Vec3 from_m = geo::Vec3::Zero();
    geo::Vec2 path_dir = geo::Vec2::Zero();
    bool check_motion = true;  // the way the drone moves must be clear
  };

  void Replan(const geo::Vec3& p, double yaw);
  // Held behind a still peer: a path round it, on a circle the two discs
  // clear, then on to the goal; false when there is none.
  bool PlanDetour(const geo::Vec3& p);
  // PlanPath with peers hovering in the way as things to go round.
  PlanResult Plan(const geo::Vec3& start, const geo::Vec3& goal,
                  const PlannerOptions& o);
  void MaybeReplan(const geo::Vec3& p, double yaw);
  bool PathStillClear(const geo::Vec3& p);
  Command Follow(const geo::Vec3& p, const geo::Vec3& v, double yaw);
  Command LookAround(const geo::Vec3& p, double yaw);
  Command BackOff(const geo::Vec3& p, double yaw);
  Command Hover(const geo::Vec3& p, double yaw, NavStatus status) const;
  NavSetpoint Finish(const geo::Vec3& p, const geo::Vec3& v, Command c,
                     const std::vector<NavPeer>& peers);
  // The nearest point within backoff_search_m reached without coming nearer
  // to what blocks `p`, and clear with its surroundings seen.
  // The largest clearance `p` keeps from what the map shows (at least
  // 0.05 m), a little under it, m.
  double KeptClearance(const geo::Vec3& p) const;
  std::optional<geo::Vec3> BackOffTarget(const geo::Vec3& p) const;

  // Path geometry.
  bool Vertical(size_t leg) const;
  void AdvanceLegs(const geo::Vec3& p);
  // Nearest point of the current leg to `p` (horizontal legs: at the leg's
  // altitude).
  geo::Vec3 Projection(const geo::Vec3& p) const;
  // How far along the path from `q` (on the current leg) it is known clear,
  // up to `limit_m`, and the direction of the piece where it stops.
  double KnownAhead(const geo::Vec3& p, const geo::Vec3& q, double limit_m,
                    geo::Vec2* look_dir) const;
  double StopDistance(double speed_mps) const;
  // The speed whose StopDistance is `distance_m` (0 below the margin).
  double SafeSpeed(double distance_m) const;
  double VerticalSpeed(double dz_m) const;
  bool StartClear(const geo::Vec3& p) const;
  // Whether a return (not only an upper bound) was seen within the
  // clearance of `p` above its clearance floor.
  bool SeenNear(const geo::Vec3& p) const;
  // The lowest altitude, between the goal's and `z_leg`, at which the rest
  // of the level path is known clear from `p` (z_leg when the goal is not
  // lower).
  double DescentFloor(const geo::Vec3& p, double z_leg) const;
  // Horizontal distance from `p` to the nearest column with a return above
  // its clearance floor, up to `radius_m` (radius_m when there is none).
  double SeenDistance(const geo::Vec3& p, double radius_m) const;
  // `vz` (m/s), or 0 when it climbs or descends onto a peer.
  double HoldVerticalForPeers(const geo::Vec3& p, double vz,
                              const std::vector<NavPeer>& peers) const;

  NavigatorOptions options_;
  PlannerOptions optimistic_;  // unknown taken at its highest return
  HeightMap map_;

  double now_s_ = 0;
  std::optional<NavGoal> goal_;
  Mode mode_ = Mode::kIdle;
  NavStatus status_ = NavStatus::kIdle;
  NavStatus hover_status_ = NavStatus::kNoPath;
  PlanStatus last_plan_ = PlanStatus::kNoPath;
  bool arrived_ = false;

  std::vector<geo::Vec3> path_;
  size_t leg_ = 0;  // the current leg: path_[leg_] -> path_[leg_ + 1]
  bool path_unknown_ = false;     // crosses unseen columns
  bool path_optimistic_ = false;  // planned with optimistic_
  int64_t plan_version_ = -1;     // map version the path was checked at
  int64_t planned_version_ = -1;  // map version at the last plan
  double plan_time_s_ = -1e9;
  double sweep_sign_ = 1;    // look-around turning direction
  bool look_ahead_ = false;  // look-around done, looking towards the goal
  double look_ahead_s_ = 0;  // ... since
  int64_t look_frame_ = -1;  // frames_ when the camera was on the way
  int64_t frames_ = 0;       // OnFrame calls
  geo::Vec3 hold_m_ = geo::Vec3::Zero();  // where a look-around hovers
  std::optional<geo::Vec3> backoff_target_;
  double looking_s_ = 0;  // kLooking on a path, for the current goal
  int64_t plans_ = 0;
  std::vector<NavPeer> peers_;  // this tick's
  double stall_since_s_ = -1;   // en route but held still since (-1: not)
};

}  // namespace simcov::agent::nav

#endif  // SIMCOV_AGENTS_CORE_NAV_NAVIGATOR_H_
