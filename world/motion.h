// Point-mass drone motion with a SimpleFlight-like setpoint controller:
// velocity mode, go-to (position) mode and hold, under speed, vertical
// speed, acceleration and yaw-rate limits.
#ifndef SIMCOV_WORLD_MOTION_H_
#define SIMCOV_WORLD_MOTION_H_

#include "absl/status/status.h"
#include "world/config.h"
#include "world/geometry.h"

namespace simcov::world {

struct Setpoint {
  enum class Mode { kHold, kVelocity, kGoTo };
  Mode mode = Mode::kHold;
  geo::Vec3 velocity_mps = geo::Vec3::Zero();  // kVelocity, world frame, m/s
  double yaw_rate = 0;                         // kVelocity, radians per second
  geo::Vec3 target_m = geo::Vec3::Zero();      // kGoTo, metres
  double yaw = 0;                              // kGoTo, radians
  double max_speed_mps = 0;                    // kGoTo; 0 = cruise speed

  static Setpoint Hold() { return Setpoint{}; }
  static Setpoint Velocity(const geo::Vec3& v_mps, double yaw_rate);
  static Setpoint GoTo(const geo::Vec3& target_m, double yaw,
                       double max_speed_mps = 0);
};

// OK when every number is finite and within `limits` (velocity components,
// yaw rate, go-to speed, target altitude). Messages name the field.
absl::Status ValidateSetpoint(const Setpoint& setpoint,
                              const DroneLimits& limits);

struct MotionState {
  geo::Vec3 position_m = geo::Vec3::Zero();
  geo::Vec3 velocity_mps = geo::Vec3::Zero();
  double yaw = 0;       // radians, wrapped to (-pi, pi]
  double yaw_rate = 0;  // radians per second
  // Hold anchor: where a hold started (hover there).
  bool holding = false;
  geo::Vec3 hold_position_m = geo::Vec3::Zero();
  double hold_yaw = 0;
};

// Advances `state` by `dt_s` towards `setpoint`. The velocity changes by at
// most max_accel * dt, the horizontal speed stays <= max_speed, |vz| <=
// max_vertical_speed, |yaw rate| <= max_yaw_rate; go-to brakes so that it
// stops at the target without overshoot.
void StepMotion(const DroneLimits& limits, const Setpoint& setpoint,
                double dt_s, MotionState* state);

// Angle wrapped to (-pi, pi].
double WrapAngle(double a);

}  // namespace simcov::world

#endif  // SIMCOV_WORLD_MOTION_H_
