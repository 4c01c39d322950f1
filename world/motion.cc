#include "world/motion.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"

namespace simcov::world {
namespace {

absl::Status Finite(const char* name, double v) {
  if (!std::isfinite(v)) {
    return absl::InvalidArgumentError(
        absl::StrCat(name, " must be finite, got ", v));
  }
  return absl::OkStatus();
}

absl::Status AtMost(const char* name, double v, double limit) {
  if (std::abs(v) > limit * (1 + 1e-9)) {
    return absl::InvalidArgumentError(
        absl::StrCat(name, " must be within +-", limit, " (limit), got ", v));
  }
  return absl::OkStatus();
}

// Scales v so that its horizontal part is <= h_max and |vz| <= v_max.
geo::Vec3 ClampVelocity(geo::Vec3 v, double h_max, double v_max) {
  const double h = v.head<2>().norm();
  double scale = 1;
  if (h > h_max) scale = std::min(scale, h_max / h);
  if (std::abs(v.z()) > v_max) scale = std::min(scale, v_max / std::abs(v.z()));
  return v * scale;
}

}  // namespace

double WrapAngle(double a) {
  a = std::remainder(a, 2 * M_PI);
  if (a <= -M_PI) a += 2 * M_PI;
  return a;
}

Setpoint Setpoint::Velocity(const geo::Vec3& v_mps, double yaw_rate) {
  Setpoint s;
  s.mode = Mode::kVelocity;
  s.velocity_mps = v_mps;
  s.yaw_rate = yaw_rate;
  return s;
}

Setpoint Setpoint::GoTo(const geo::Vec3& target_m, double yaw,
                        double max_speed_mps) {
  Setpoint s;
  s.mode = Mode::kGoTo;
  s.target_m = target_m;
  s.yaw = yaw;
  s.max_speed_mps = max_speed_mps;
  return s;
}

absl::Status ValidateSetpoint(const Setpoint& s, const DroneLimits& limits) {
  switch (s.mode) {
    case Setpoint::Mode::kHold:
      return absl::OkStatus();
    case Setpoint::Mode::kVelocity: {
      for (const absl::Status& st : {Finite("velocity.vx", s.velocity_mps.x()),
                                     Finite("velocity.vy", s.velocity_mps.y()),
                                     Finite("velocity.vz", s.velocity_mps.z()),
                                     Finite("velocity.yaw_rate", s.yaw_rate)}) {
        if (!st.ok()) return st;
      }
      const double h = s.velocity_mps.head<2>().norm();
      if (h > limits.max_speed_mps * (1 + 1e-9)) {
        return absl::InvalidArgumentError(
            absl::StrCat("velocity (vx, vy) horizontal speed must be <= ",
                         limits.max_speed_mps, " m/s, got ", h));
      }
      for (const absl::Status& st :
           {AtMost("velocity.vz", s.velocity_mps.z(),
                   limits.max_vertical_speed_mps),
            AtMost("velocity.yaw_rate", s.yaw_rate, limits.max_yaw_rate)}) {
        if (!st.ok()) return st;
      }
      return absl::OkStatus();
    }
    case Setpoint::Mode::kGoTo: {
      for (const absl::Status& st :
           {Finite("go_to.position.x", s.target_m.x()),
            Finite("go_to.position.y", s.target_m.y()),
            Finite("go_to.position.z", s.target_m.z()),
            Finite("go_to.yaw", s.yaw),
            Finite("go_to.max_speed", s.max_speed_mps)}) {
        if (!st.ok()) return st;
      }
      if (s.max_speed_mps < 0 || s.max_speed_mps > limits.max_speed_mps) {
        return absl::InvalidArgumentError(
            absl::StrCat("go_to.max_speed must be in [0, ",
                         limits.max_speed_mps, "] m/s, got ", s.max_speed_mps));
      }
      if (s.target_m.z() < limits.min_altitude_m ||
          s.target_m.z() > limits.max_altitude_m) {
        return absl::InvalidArgumentError(absl::StrCat(
            "go_to.position.z must be in [", limits.min_altitude_m, ", ",
            limits.max_altitude_m, "] m, got ", s.target_m.z()));
      }
      return absl::OkStatus();
    }
  }
  return absl::OkStatus();
}

void StepMotion(const DroneLimits& limits, const Setpoint& setpoint,
                double dt_s, MotionState* st) {
  geo::Vec3 v_des = geo::Vec3::Zero();
  double rate_des = 0;
  const geo::Vec3* target = nullptr;
  double target_yaw = 0;
  double speed = limits.cruise_speed_mps;
  if (setpoint.mode != Setpoint::Mode::kHold) st->holding = false;
  switch (setpoint.mode) {
    case Setpoint::Mode::kVelocity:
      v_des = ClampVelocity(setpoint.velocity_mps, limits.max_speed_mps,
                            limits.max_vertical_speed_mps);
      rate_des = std::clamp(setpoint.yaw_rate, -limits.max_yaw_rate,
                            limits.max_yaw_rate);
      break;
    case Setpoint::Mode::kGoTo:
      target = &setpoint.target_m;
      target_yaw = setpoint.yaw;
      if (setpoint.max_speed_mps > 0) {
        speed = std::min(setpoint.max_speed_mps, limits.max_speed_mps);
      }
      break;
    case Setpoint::Mode::kHold:
      if (!st->holding) {
        // Stop first, then hover where the drone came to rest.
        st->hold_yaw = st->yaw;
        if (st->velocity_mps.norm() < 1e-3) {
          st->holding = true;
          st->hold_position_m = st->position_m;
        }
      }
      if (st->holding) target = &st->hold_position_m;
      target_yaw = st->hold_yaw;
      break;
  }
  if (target != nullptr) {
    const geo::Vec3 err = *target - st->position_m;
    const double dist = err.norm();
    if (dist > 1e-9) {
      // Speed that still allows braking to rest at the target in discrete
      // steps of a * dt (n steps cover a dt^2 n (n + 1) / 2), and that does
      // not step past it within this tick.
      const double a_dt = limits.max_accel_mps2 * dt_s;
      const double n_steps = (std::sqrt(1 + 8 * dist / (a_dt * dt_s)) - 1) / 2;
      const double brake = n_steps * a_dt;
      const double v = std::min({speed, brake, dist / dt_s});
      v_des =
          ClampVelocity(err / dist * v, speed, limits.max_vertical_speed_mps);
    }
  }
  if (setpoint.mode != Setpoint::Mode::kVelocity) {
    const double yaw_err = WrapAngle(target_yaw - st->yaw);
    rate_des =
        std::clamp(yaw_err / dt_s, -limits.max_yaw_rate, limits.max_yaw_rate);
  }
  geo::Vec3 dv = v_des - st->velocity_mps;
  const double max_dv = limits.max_accel_mps2 * dt_s;
  if (dv.norm() > max_dv) dv *= max_dv / dv.norm();
  st->velocity_mps = ClampVelocity(st->velocity_mps + dv, limits.max_speed_mps,
                                   limits.max_vertical_speed_mps);
  st->position_m += st->velocity_mps * dt_s;
  st->yaw_rate = rate_des;
  st->yaw = WrapAngle(st->yaw + rate_des * dt_s);
  if (setpoint.mode == Setpoint::Mode::kHold && !st->holding &&
      st->velocity_mps.norm() < 1e-3) {
    st->velocity_mps.setZero();
  }
}

}  // namespace simcov::world
