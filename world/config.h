// Configuration of a simulated world: clock, camera sampling, drone limits,
// capture-check tolerances and the mission end condition.
#ifndef SIMCOV_WORLD_CONFIG_H_
#define SIMCOV_WORLD_CONFIG_H_

#include <cstdint>

#include "absl/status/status.h"

namespace simcov::world {

// Limits of the point-mass drone model. The defaults are those of a small
// quadrotor under AirSim's SimpleFlight controller.
struct DroneLimits {
  double max_speed_mps = 10;                 // horizontal speed limit, m/s
  double max_vertical_speed_mps = 3;         // |vz| limit, m/s
  double max_accel_mps2 = 4;                 // acceleration limit, m/s^2
  double max_yaw_rate = 1.5707963267948966;  // 90 deg/s, radians per second
  double cruise_speed_mps = 5;  // go_to speed when none is given, m/s
  double min_altitude_m = 0.5;  // lowest allowed z setpoint, metres
  double max_altitude_m = 120;  // highest allowed z setpoint, metres
  double radius_m = 0.5;        // collision radius, metres

  absl::Status Validate() const;
};

// How a mission ends by itself.
enum class MissionEnd {
  kAllObjectsCovered = 1,   // Sec. 5.1: every object covered
  kCoveredAndExplored = 2,  // Sec. 3: covered and the area explored
  kTimeLimitOnly = 3,       // only max_sim_time_s ends it
  // Every live drone reported done (DroneCommand::done): the drones decide,
  // the world only scores.
  kAgentsDone = 4,
};

// Which pixel density a covered point must reach against the planned delta.
enum class DeltaCheck {
  // f / z, z the depth along the optical axis: the quantity the plan's
  // delta is (Eq. 1-2, delta = f / y_hat); what the drones can fly to.
  kPlanarDepth = 1,
  // The density on the true surface, incidence included (TrueDensityPxPerM):
  // stricter than the plan wherever the surface is not fronto-parallel.
  kSurfaceDensity = 2,
};

struct WorldConfig {
  double tick_s = 0.05;  // simulated seconds per tick
  // Longest motion-integration step, seconds: a tick longer than this is
  // integrated in equal sub-steps, so the control period (one command per
  // drone per tick) can grow without coarsening motion and contact checks.
  double max_physics_step_s = 0.05;
  double camera_rate_hz = 2;            // depth frames per simulated second
  int frame_width = 160;                // sampled columns of a depth frame
  int frame_height = 90;                // sampled rows of a depth frame
  double depth_noise_stddev_m = 0;      // Gaussian depth noise, metres
  double max_range_m = 120;             // depth range, metres
  DroneLimits limits;                   // per-drone motion limits
  double safe_distance_m = 3;           // drone-drone and drone-object, metres
  double cell_size_m = 0.5;             // coverage grid cell edge, metres
  double explored_cell_size_m = 2;      // explored-area grid cell edge, metres
  double min_overlap_fraction = 0.5;    // pairwise image overlap required
  double delta_tolerance = 0.05;        // relative slack on planned delta
  double distance_tolerance_m = 0.05;   // slack on the safe distance, metres
  double occlusion_tolerance_m = 0.3;   // a hit this close to a sample is it, m
  double covered_fraction_done = 0.95;  // object covered at this fraction
  double max_sim_time_s = 3600;         // mission time limit, seconds
  MissionEnd mission_end = MissionEnd::kAllObjectsCovered;
  double explored_fraction_done = 0.95;  // for kCoveredAndExplored
  int frames_kept = 8;                   // depth frames held per drone
  double spawn_altitude_m = 2;           // start height above the station, m
  double spawn_spacing_m = 4;            // start grid spacing, metres
  double camera_pitch = 0;               // frontal camera pitch, radians
  // A capture counts a true surface point only within this distance of the
  // surface its partition stands for, metres.
  double surface_tolerance_m = 1;
  DeltaCheck delta_check = DeltaCheck::kPlanarDepth;  // per covered point
  // Full-resolution camera (Sec. 5.1): f = 1662.8 px, 1920 x 1080 px.
  double camera_focal_px = 1662.8;  // pixels
  double camera_width_px = 1920;    // pixels
  double camera_height_px = 1080;   // pixels

  // Ticks between two depth frames (>= 1).
  int64_t FrameIntervalTicks() const;
  // Motion sub-steps per tick (>= 1), each tick_s / PhysicsSubsteps() long.
  int PhysicsSubsteps() const;
  // Focal length at the sampled resolution, pixels.
  double SampledFocalPx() const {
    return camera_focal_px * frame_width / camera_width_px;
  }
  absl::Status Validate() const;
};

}  // namespace simcov::world

#endif  // SIMCOV_WORLD_CONFIG_H_
