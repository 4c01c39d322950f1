#include "world/config.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"

namespace simcov::world {
namespace {

absl::Status Positive(const char* name, double v) {
  if (!std::isfinite(v) || v <= 0) {
    return absl::InvalidArgumentError(
        absl::StrCat(name, " must be finite and > 0, got ", v));
  }
  return absl::OkStatus();
}

absl::Status NonNegative(const char* name, double v) {
  if (!std::isfinite(v) || v < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat(name, " must be finite and >= 0, got ", v));
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status DroneLimits::Validate() const {
  for (const absl::Status& s :
       {Positive("limits.max_speed_mps", max_speed_mps),
        Positive("limits.max_vertical_speed_mps", max_vertical_speed_mps),
        Positive("limits.max_accel_mps2", max_accel_mps2),
        Positive("limits.max_yaw_rate", max_yaw_rate),
        Positive("limits.cruise_speed_mps", cruise_speed_mps),
        NonNegative("limits.min_altitude_m", min_altitude_m),
        Positive("limits.max_altitude_m", max_altitude_m),
        Positive("limits.radius_m", radius_m)}) {
    if (!s.ok()) return s;
  }
  if (cruise_speed_mps > max_speed_mps) {
    return absl::InvalidArgumentError(absl::StrCat(
        "limits.cruise_speed_mps must be <= limits.max_speed_mps (",
        max_speed_mps, "), got ", cruise_speed_mps));
  }
  if (max_altitude_m <= min_altitude_m) {
    return absl::InvalidArgumentError(
        absl::StrCat("limits.max_altitude_m must be > limits.min_altitude_m (",
                     min_altitude_m, "), got ", max_altitude_m));
  }
  return absl::OkStatus();
}

int64_t WorldConfig::FrameIntervalTicks() const {
  const double ticks = 1.0 / (camera_rate_hz * tick_s);
  return std::max<int64_t>(1, std::llround(ticks));
}

int WorldConfig::PhysicsSubsteps() const {
  return std::max(
      1, static_cast<int>(std::ceil(tick_s / max_physics_step_s - 1e-9)));
}

absl::Status WorldConfig::Validate() const {
  for (const absl::Status& s :
       {Positive("tick_s", tick_s),
        Positive("max_physics_step_s", max_physics_step_s),
        Positive("camera_rate_hz", camera_rate_hz),
        NonNegative("depth_noise_stddev_m", depth_noise_stddev_m),
        Positive("max_range_m", max_range_m),
        Positive("safe_distance_m", safe_distance_m),
        Positive("cell_size_m", cell_size_m),
        Positive("explored_cell_size_m", explored_cell_size_m),
        NonNegative("delta_tolerance", delta_tolerance),
        NonNegative("distance_tolerance_m", distance_tolerance_m),
        NonNegative("occlusion_tolerance_m", occlusion_tolerance_m),
        Positive("surface_tolerance_m", surface_tolerance_m),
        Positive("max_sim_time_s", max_sim_time_s),
        NonNegative("spawn_altitude_m", spawn_altitude_m),
        Positive("spawn_spacing_m", spawn_spacing_m),
        Positive("camera_focal_px", camera_focal_px),
        Positive("camera_width_px", camera_width_px),
        Positive("camera_height_px", camera_height_px)}) {
    if (!s.ok()) return s;
  }
  if (tick_s > 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("tick_s must be <= 1, got ", tick_s));
  }
  if (camera_rate_hz * tick_s > 1 + 1e-9) {
    return absl::InvalidArgumentError(
        absl::StrCat("camera_rate_hz must be <= 1 / tick_s (", 1 / tick_s,
                     "), got ", camera_rate_hz));
  }
  if (frame_width < 2 || frame_width > 1920) {
    return absl::InvalidArgumentError(
        absl::StrCat("frame_width must be in [2, 1920], got ", frame_width));
  }
  if (frame_height < 2 || frame_height > 1080) {
    return absl::InvalidArgumentError(
        absl::StrCat("frame_height must be in [2, 1080], got ", frame_height));
  }
  if (cell_size_m > 0.5) {
    return absl::InvalidArgumentError(
        absl::StrCat("cell_size_m must be <= 0.5, got ", cell_size_m));
  }
  for (auto [name, v] :
       {std::pair{"min_overlap_fraction", min_overlap_fraction},
        {"covered_fraction_done", covered_fraction_done},
        {"explored_fraction_done", explored_fraction_done}}) {
    if (!std::isfinite(v) || v < 0 || v > 1) {
      return absl::InvalidArgumentError(
          absl::StrCat(name, " must be in [0, 1], got ", v));
    }
  }
  if (frames_kept < 1 || frames_kept > 1000) {
    return absl::InvalidArgumentError(
        absl::StrCat("frames_kept must be in [1, 1000], got ", frames_kept));
  }
  if (!std::isfinite(camera_pitch) || std::abs(camera_pitch) > 1.5) {
    return absl::InvalidArgumentError(absl::StrCat(
        "camera_pitch must be in [-1.5, 1.5] radians, got ", camera_pitch));
  }
  if (spawn_spacing_m < safe_distance_m) {
    return absl::InvalidArgumentError(
        absl::StrCat("spawn_spacing_m must be >= safe_distance_m (",
                     safe_distance_m, "), got ", spawn_spacing_m));
  }
  return limits.Validate();
}

}  // namespace simcov::world
