// Configuration of one drone agent. Defaults are the paper's values where
// it gives them (Sec. 5.1) and documented choices elsewhere (docs/agents.md).
#ifndef SIMCOV_AGENTS_CORE_CONFIG_H_
#define SIMCOV_AGENTS_CORE_CONFIG_H_

#include <cstdint>

#include "absl/status/status.h"
#include "agents/core/types.h"
#include "world/geometry.h"

namespace simcov::agent {

struct Config {
  DroneId id = 1;      // this drone, 1..num_drones
  int num_drones = 1;  // m; FP forms its fixed teams from it
  int k = 2;           // views per constellation
  Variant variant = Variant::kAD;
  // p, the number of objects of interest, known a priori (Sec. 5.1): the
  // drone reports its part done once its book shows this many objects
  // covered. 0 = unknown: it never reports done.
  int object_count = 0;
  // The explored end (Sec. 3): the drone also needs the area explored, as
  // far as it knows (its ExploredMap, shared in heartbeats), to this
  // fraction before it reports done.
  bool end_explored = false;
  double explored_fraction_done = 0.95;
  double explored_cell_m = 10;  // cell edge of the ExploredMap, m
  uint64_t seed = 1;            // exploration randomness; mixed with id

  double tick_s = 0.05;  // simulated seconds per tick

  // Area to explore: axis-aligned rectangle, m. Ground station at (0, 0).
  geo::Vec2 area_min_m = geo::Vec2(-120, -120);
  geo::Vec2 area_max_m = geo::Vec2(120, 120);
  double border_margin_m = 5;  // turn when this close to the border, m
  double min_leg_m = 20;       // a new heading must stay inside this far, m

  // Timeouts of Algorithm 1, simulated seconds (Sec. 5.1).
  double t_r_s = 3;             // T_r: role request period
  double t_a_s = 5;             // T_a: bid collection
  double t_c_s = 10;            // T_c: a bidder cancels without acknowledgment
  double message_period_s = 1;  // heartbeat / repeat period (1 s update rate)
  double role_reply_window_s = 1;  // replies counted after a role request, s
  double ack_timeout_s = 3;        // auctioneer waits this long for acks, s
  double replan_timeout_s = 3;     // AD waits this long for a re-plan, s
  double lease_s = 15;             // a team's hold on its constellations, s
  double member_timeout_s = 8;     // a silent teammate is taken as failed, s
  double capture_lead_s = 1;       // capture tick this far after all are ready
  // A team leader that has no member's own check of a capture this long
  // after the capture tick counts the attempt as failed, s.
  double capture_check_timeout_s = 3;
  // Attempts at one constellation whose checks fail before the team gives
  // it up (the auctioneer plans the wall again).
  int max_capture_attempts = 3;
  // A team leader gives a constellation up that was not captured this long
  // after the team started on it (a viewpoint nobody can reach), s.
  double item_timeout_s = 240;
  // A member that has come no nearer its viewpoint for this long (blocked
  // by something it cannot see, e.g. an unknown roof below) reports it
  // unreachable, s.
  double stuck_s = 60;
  double load_per_item_s = 10;  // load of one pending own constellation, s
  // AD: a confirmed team gives the tail of its constellations back to be
  // auctioned to free drones when at least this many would go (0 = never).
  int share_min_items = 4;

  // Flight.
  double cruise_altitude_m = 6;  // exploration altitude, m
  double cruise_speed_mps = 5;   // horizontal speed, m/s
  double climb_speed_mps = 2;    // ascent speed while observing, m/s
  // Climbs and descents on the way between places (the airframe allows
  // 3 m/s), m/s.
  double transit_climb_speed_mps = 2.8;
  double max_altitude_m = 120;     // ascent stops here, m
  double min_separation_m = 3;     // between drones and to objects (Sec. 5.1)
  double separation_margin_m = 2;  // extra clearance kept when possible, m
  double obstacle_stop_m = 8;      // free distance ahead that counts as blocked
  double point_obstacle_radius_m = 2;  // extent assumed for an obstacle hit
  double arrive_tolerance_m = 0.5;     // at a viewpoint when this close, m
  double arrive_speed_mps = 0.3;       // ... and slower than this, m/s
  double yaw_tolerance_rad = 0.03;     // ... and heading within this, rad
  double camera_focal_px = 1662.8;     // capture camera focal length, px
  double camera_width_px = 1920;       // image width, px (Sec. 5.1)
  double camera_height_px = 1080;      // image height, px
  double camera_range_m = 120;         // depth camera range, m

  // Observation (Sec. 4.5).
  int perceive_period_ticks = 4;     // at most one Perceive per N ticks
  double detection_range_m = 40;     // detections farther away are ignored
  int min_detection_pixels = 50;     // smaller clusters are ignored
  double wall_distance_m = 6;        // fixed wall-following distance, m
  double follow_speed_mps = 2;       // wall-following speed, m/s
  double loop_close_m = 4;           // loop closes this near the start, m
  double association_margin_m = 10;  // same object when this near, m
  double observe_timeout_s = 900;    // give up an observation after, s
  double service_retry_s = 2;        // retry a failed service call after, s

  // REQUIRES nothing; OK when every field is in range. Messages name the
  // field and its value.
  absl::Status Validate() const;

  int64_t Ticks(double seconds) const;  // seconds -> ticks, at least 1
};

}  // namespace simcov::agent

#endif  // SIMCOV_AGENTS_CORE_CONFIG_H_
