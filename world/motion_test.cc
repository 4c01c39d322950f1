#include "world/motion.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace simcov::world {
namespace {

constexpr double kDt = 0.05;

TEST(MotionTest, VelocityModeRespectsAccelerationAndSpeed) {
  DroneLimits limits;
  MotionState s;
  s.position_m = {0, 0, 10};
  const Setpoint sp = Setpoint::Velocity({10, 0, 0}, 0);
  double prev = 0;
  for (int i = 0; i < 100; ++i) {
    StepMotion(limits, sp, kDt, &s);
    const double v = s.velocity_mps.norm();
    EXPECT_LE(v - prev, limits.max_accel_mps2 * kDt + 1e-12);
    EXPECT_LE(v, limits.max_speed_mps + 1e-12);
    prev = v;
  }
  EXPECT_NEAR(s.velocity_mps.x(), 10, 1e-9);
  // 2.5 s to reach 10 m/s at 4 m/s^2, then 2.5 s at 10 m/s.
  EXPECT_NEAR(s.position_m.x(), 0.5 * 4 * 2.5 * 2.5 + 10 * 2.5, 0.6);
}

TEST(MotionTest, VerticalAndYawRateLimits) {
  DroneLimits limits;
  MotionState s;
  s.position_m = {0, 0, 10};
  for (int i = 0; i < 200; ++i) {
    StepMotion(limits, Setpoint::GoTo({0, 0, 100}, M_PI, 0), kDt, &s);
    EXPECT_LE(std::abs(s.velocity_mps.z()),
              limits.max_vertical_speed_mps + 1e-12);
    EXPECT_LE(std::abs(s.yaw_rate), limits.max_yaw_rate + 1e-12);
  }
  EXPECT_NEAR(std::abs(s.yaw), M_PI, 1e-9);  // 2 s at 90 deg/s
}

TEST(MotionTest, GoToArrivesAtCruiseWithoutOvershoot) {
  DroneLimits limits;
  MotionState s;
  s.position_m = {0, 0, 5};
  const geo::Vec3 target(40, 30, 12);
  double max_speed = 0, max_along = 0;
  const geo::Vec3 dir = (target - s.position_m).normalized();
  for (int i = 0; i < 400; ++i) {
    StepMotion(limits, Setpoint::GoTo(target, 0.5), kDt, &s);
    max_speed = std::max(max_speed, s.velocity_mps.head<2>().norm());
    max_along =
        std::max(max_along, (s.position_m - geo::Vec3(0, 0, 5)).dot(dir));
  }
  EXPECT_LE(max_speed, limits.cruise_speed_mps + 1e-9);
  EXPECT_GT(max_speed, 0.95 * limits.cruise_speed_mps);
  EXPECT_LT((s.position_m - target).norm(), 1e-3);
  EXPECT_LT(s.velocity_mps.norm(), 1e-3);
  EXPECT_LE(max_along, (target - geo::Vec3(0, 0, 5)).norm() + 0.05);
  EXPECT_NEAR(s.yaw, 0.5, 1e-9);
}

TEST(MotionTest, HoldBrakesThenStays) {
  DroneLimits limits;
  MotionState s;
  s.position_m = {0, 0, 5};
  s.velocity_mps = {5, 0, 0};
  for (int i = 0; i < 100; ++i) StepMotion(limits, Setpoint::Hold(), kDt, &s);
  // Braking from 5 m/s at 4 m/s^2 takes ~3.1 m.
  EXPECT_NEAR(s.position_m.x(), 5.0 * 5.0 / (2 * 4), 0.3);
  const geo::Vec3 rest = s.position_m;
  for (int i = 0; i < 100; ++i) StepMotion(limits, Setpoint::Hold(), kDt, &s);
  EXPECT_LT((s.position_m - rest).norm(), 1e-6);
}

TEST(MotionTest, ValidationNamesTheField) {
  DroneLimits limits;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(
      ValidateSetpoint(Setpoint::Velocity({nan, 0, 0}, 0), limits).message(),
      "velocity.vx must be finite, got nan");
  EXPECT_EQ(ValidateSetpoint(Setpoint::GoTo({0, inf, 5}, 0), limits).message(),
            "go_to.position.y must be finite, got inf");
  EXPECT_FALSE(
      ValidateSetpoint(Setpoint::Velocity({20, 0, 0}, 0), limits).ok());
  EXPECT_FALSE(ValidateSetpoint(Setpoint::Velocity({0, 0, 0}, 5), limits).ok());
  EXPECT_FALSE(ValidateSetpoint(Setpoint::GoTo({0, 0, -1}, 0), limits).ok());
  EXPECT_FALSE(ValidateSetpoint(Setpoint::GoTo({0, 0, 5}, 0, 50), limits).ok());
  EXPECT_TRUE(ValidateSetpoint(Setpoint::Velocity({7, 7, 1}, 1), limits).ok());
  EXPECT_TRUE(ValidateSetpoint(Setpoint::Hold(), limits).ok());
}

}  // namespace
}  // namespace simcov::world
