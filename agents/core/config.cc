#include "agents/core/config.h"

#include <cmath>

#include "absl/strings/str_cat.h"

namespace simcov::agent {
namespace {

absl::Status Positive(const char* name, double value) {
  if (!(value > 0) || !std::isfinite(value)) {
    return absl::InvalidArgumentError(
        absl::StrCat(name, " must be > 0, got ", value));
  }
  return absl::OkStatus();
}

}  // namespace

std::string_view RoleName(Role role) {
  switch (role) {
    case Role::kExplore:
      return "explore";
    case Role::kObserve:
      return "observe";
    case Role::kAuction:
      return "auction";
    case Role::kCover:
      return "cover";
  }
  return "unknown";
}

std::string_view VariantName(Variant variant) {
  switch (variant) {
    case Variant::kAD:
      return "AD";
    case Variant::kOB:
      return "OB";
    case Variant::kSB:
      return "SB";
    case Variant::kFP:
      return "FP";
  }
  return "unknown";
}

int64_t Config::Ticks(double seconds) const {
  return std::max<int64_t>(1, std::llround(seconds / tick_s));
}

absl::Status Config::Validate() const {
  if (num_drones < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("num_drones must be >= 1, got ", num_drones));
  }
  if (id < 1 || id > num_drones) {
    return absl::InvalidArgumentError(
        absl::StrCat("id must be in [1, ", num_drones, "], got ", id));
  }
  if (k < 1 || k > 8) {
    return absl::InvalidArgumentError(
        absl::StrCat("k must be in [1, 8], got ", k));
  }
  if (!(area_max_m.x() > area_min_m.x() && area_max_m.y() > area_min_m.y())) {
    return absl::InvalidArgumentError(absl::StrCat(
        "area_max_m must exceed area_min_m, got min (", area_min_m.x(), ", ",
        area_min_m.y(), ") max (", area_max_m.x(), ", ", area_max_m.y(), ")"));
  }
  if (perceive_period_ticks < 1) {
    return absl::InvalidArgumentError(absl::StrCat(
        "perceive_period_ticks must be >= 1, got ", perceive_period_ticks));
  }
  if (min_detection_pixels < 0) {
    return absl::InvalidArgumentError(absl::StrCat(
        "min_detection_pixels must be >= 0, got ", min_detection_pixels));
  }
  struct Named {
    const char* name;
    double value;
  };
  const Named positives[] = {
      {"tick_s", tick_s},
      {"border_margin_m", border_margin_m},
      {"min_leg_m", min_leg_m},
      {"t_r_s", t_r_s},
      {"t_a_s", t_a_s},
      {"t_c_s", t_c_s},
      {"message_period_s", message_period_s},
      {"role_reply_window_s", role_reply_window_s},
      {"ack_timeout_s", ack_timeout_s},
      {"replan_timeout_s", replan_timeout_s},
      {"lease_s", lease_s},
      {"member_timeout_s", member_timeout_s},
      {"capture_lead_s", capture_lead_s},
      {"cruise_altitude_m", cruise_altitude_m},
      {"cruise_speed_mps", cruise_speed_mps},
      {"climb_speed_mps", climb_speed_mps},
      {"transit_climb_speed_mps", transit_climb_speed_mps},
      {"max_altitude_m", max_altitude_m},
      {"min_separation_m", min_separation_m},
      {"obstacle_stop_m", obstacle_stop_m},
      {"point_obstacle_radius_m", point_obstacle_radius_m},
      {"arrive_tolerance_m", arrive_tolerance_m},
      {"arrive_speed_mps", arrive_speed_mps},
      {"yaw_tolerance_rad", yaw_tolerance_rad},
      {"camera_focal_px", camera_focal_px},
      {"detection_range_m", detection_range_m},
      {"wall_distance_m", wall_distance_m},
      {"follow_speed_mps", follow_speed_mps},
      {"loop_close_m", loop_close_m},
      {"association_margin_m", association_margin_m},
      {"observe_timeout_s", observe_timeout_s},
      {"service_retry_s", service_retry_s},
      {"item_timeout_s", item_timeout_s},
      {"stuck_s", stuck_s},
      {"capture_check_timeout_s", capture_check_timeout_s},
      {"explored_cell_m", explored_cell_m},
      {"camera_width_px", camera_width_px},
      {"camera_height_px", camera_height_px},
      {"camera_range_m", camera_range_m},
  };
  for (const Named& n : positives) {
    if (absl::Status s = Positive(n.name, n.value); !s.ok()) return s;
  }
  if (separation_margin_m < 0 || load_per_item_s < 0) {
    return absl::InvalidArgumentError(absl::StrCat(
        "separation_margin_m and load_per_item_s must be >= 0, got ",
        separation_margin_m, " and ", load_per_item_s));
  }
  if (object_count < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("object_count must be >= 0, got ", object_count));
  }
  if (!(explored_fraction_done >= 0 && explored_fraction_done <= 1)) {
    return absl::InvalidArgumentError(
        absl::StrCat("explored_fraction_done must be in [0, 1], got ",
                     explored_fraction_done));
  }
  if (max_capture_attempts < 1) {
    return absl::InvalidArgumentError(absl::StrCat(
        "max_capture_attempts must be >= 1, got ", max_capture_attempts));
  }
  if (share_min_items < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("share_min_items must be >= 0, got ", share_min_items));
  }
  if (wall_distance_m < min_separation_m) {
    return absl::InvalidArgumentError(
        absl::StrCat("wall_distance_m must be >= min_separation_m (",
                     min_separation_m, "), got ", wall_distance_m));
  }
  if (role_reply_window_s > t_r_s) {
    return absl::InvalidArgumentError(
        absl::StrCat("role_reply_window_s must be <= t_r_s (", t_r_s, "), got ",
                     role_reply_window_s));
  }
  if (t_a_s + ack_timeout_s + replan_timeout_s >= t_c_s + lease_s) {
    return absl::InvalidArgumentError(absl::StrCat(
        "t_a_s + ack_timeout_s + replan_timeout_s must be < t_c_s + lease_s, "
        "got ",
        t_a_s + ack_timeout_s + replan_timeout_s));
  }
  if (member_timeout_s <= 2 * message_period_s) {
    return absl::InvalidArgumentError(
        absl::StrCat("member_timeout_s must be > 2 * message_period_s, got ",
                     member_timeout_s));
  }
  if (lease_s <= 2 * message_period_s) {
    return absl::InvalidArgumentError(
        absl::StrCat("lease_s must be > 2 * message_period_s, got ", lease_s));
  }
  if (variant == Variant::kFP && num_drones < k) {
    return absl::InvalidArgumentError(
        absl::StrCat("FP needs num_drones >= k (", k, "), got ", num_drones));
  }
  return absl::OkStatus();
}

}  // namespace simcov::agent
