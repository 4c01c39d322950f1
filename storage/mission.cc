#include "storage/mission.h"

#include <cmath>
#include <random>
#include <set>

#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "nlohmann/json.hpp"

namespace simcov::storage {
namespace {

constexpr std::array<absl::string_view, 4> kVariantNames = {"AD", "OB", "SB",
                                                            "FP"};
constexpr std::array<absl::string_view, 4> kRoleNames = {"explore", "observe",
                                                         "auction", "cover"};
constexpr std::array<absl::string_view, 5> kStatusNames = {
    "completed", "time_limit", "incomplete_coverage", "failed", "interrupted"};

template <class Enum, size_t N>
absl::StatusOr<Enum> ParseName(const std::array<absl::string_view, N>& names,
                               absl::string_view what, absl::string_view name) {
  for (size_t i = 0; i < N; ++i) {
    if (names[i] == name) return static_cast<Enum>(i);
  }
  std::string known;
  for (size_t i = 0; i < N; ++i)
    absl::StrAppend(&known, i ? ", " : "", names[i]);
  return absl::InvalidArgumentError(
      absl::StrCat("unknown ", what, " '", name, "' (known: ", known, ")"));
}

absl::Status CheckFinite(const std::string& field, double value) {
  if (std::isfinite(value)) return absl::OkStatus();
  return absl::InvalidArgumentError(
      absl::StrCat(field, " must be finite, got ", value));
}

absl::Status CheckNonNegative(const std::string& field, double value) {
  if (std::isfinite(value) && value >= 0) return absl::OkStatus();
  return absl::InvalidArgumentError(
      absl::StrCat(field, " must be >= 0, got ", value));
}

absl::Status CheckDrone(const std::string& field, int drone_id, int drones) {
  if (drone_id >= 1 && drone_id <= drones) return absl::OkStatus();
  return absl::InvalidArgumentError(absl::StrCat(
      field, " must be a drone id in 1..", drones, ", got ", drone_id));
}

// Object ids are the scenario's names ("block-1"): non-empty text that
// PostgreSQL can hold (no NUL byte).
absl::Status CheckObjectId(const std::string& field, const std::string& id) {
  if (id.empty()) {
    return absl::InvalidArgumentError(field + " must not be empty");
  }
  if (id.find('\0') != std::string::npos) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, " must not contain a NUL byte, got '",
                     absl::CHexEscape(id), "'"));
  }
  return absl::OkStatus();
}

bool IsUuid(absl::string_view s) {
  if (s.size() != 36) return false;
  for (size_t i = 0; i < s.size(); ++i) {
    const bool dash = i == 8 || i == 13 || i == 18 || i == 23;
    if (dash != (s[i] == '-')) return false;
    const bool hex =
        (s[i] >= '0' && s[i] <= '9') || (s[i] >= 'a' && s[i] <= 'f');
    if (!dash && !hex) return false;
  }
  return true;
}

}  // namespace

absl::string_view VariantName(Variant variant) {
  return kVariantNames[static_cast<size_t>(variant)];
}
absl::StatusOr<Variant> ParseVariant(absl::string_view name) {
  return ParseName<Variant>(kVariantNames, "variant", name);
}
absl::string_view RoleName(Role role) {
  return kRoleNames[static_cast<size_t>(role)];
}
absl::StatusOr<Role> ParseRole(absl::string_view name) {
  return ParseName<Role>(kRoleNames, "role", name);
}
absl::string_view MissionStatusName(MissionStatus status) {
  return kStatusNames[static_cast<size_t>(status)];
}
absl::StatusOr<MissionStatus> ParseMissionStatus(absl::string_view name) {
  return ParseName<MissionStatus>(kStatusNames, "status", name);
}

absl::Status Validate(const MissionRecord& r) {
  if (!IsUuid(r.uid)) {
    return absl::InvalidArgumentError(
        absl::StrCat("uid must be a lowercase UUID, got '", r.uid, "'"));
  }
  if (r.scenario.empty()) {
    return absl::InvalidArgumentError("scenario must not be empty");
  }
  if (!nlohmann::json::accept(r.config_json)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "config_json must be JSON text, got '", r.config_json.substr(0, 40),
        r.config_json.size() > 40 ? "...'" : "'"));
  }
  if (r.study.has_value() && r.study->empty()) {
    return absl::InvalidArgumentError("study must not be empty when set");
  }
  if (r.run_index.has_value() && *r.run_index < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("run_index must be >= 0, got ", *r.run_index));
  }
  if (r.ended_at < r.started_at) {
    return absl::InvalidArgumentError(
        absl::StrCat("ended_at must not be before started_at, got ",
                     r.ended_at.time_since_epoch().count(), " us < ",
                     r.started_at.time_since_epoch().count(), " us"));
  }
  if (r.k < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("k must be >= 1, got ", r.k));
  }
  if (r.drones < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("drones must be >= 1, got ", r.drones));
  }
  if (r.completed != (r.status == MissionStatus::kCompleted)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "completed must be true exactly when status is 'completed', got "
        "completed=",
        r.completed ? "true" : "false", " with status '",
        MissionStatusName(r.status), "'"));
  }
  if (auto s = CheckNonNegative("mission_time_s", r.mission_time_s); !s.ok()) {
    return s;
  }
  if (!(r.coverage_fraction >= 0 && r.coverage_fraction <= 1)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "coverage_fraction must be in [0, 1], got ", r.coverage_fraction));
  }
  for (const auto& [name, value] :
       {std::pair{"mean_delta_px_per_m", r.mean_delta_px_per_m},
        std::pair{"planned_delta_px_per_m", r.planned_delta_px_per_m},
        std::pair{"agents_done_at_s", r.agents_done_at_s}}) {
    if (!value.has_value()) continue;
    if (auto s = CheckNonNegative(name, *value); !s.ok()) return s;
  }
  const bool ended_by_agents = r.status == MissionStatus::kCompleted ||
                               r.status == MissionStatus::kIncompleteCoverage;
  if (r.agents_done_at_s.has_value() && !ended_by_agents) {
    return absl::InvalidArgumentError(absl::StrCat(
        "agents_done_at_s must be unset when the mission did not end by the "
        "agents' done reports, got ",
        *r.agents_done_at_s, " with status '", MissionStatusName(r.status),
        "'"));
  }
  if (r.status == MissionStatus::kIncompleteCoverage &&
      !r.agents_done_at_s.has_value()) {
    return absl::InvalidArgumentError(
        "agents_done_at_s must be set with status 'incomplete_coverage' (the "
        "agents ended the mission), got none");
  }
  for (const auto& [name, value] :
       {std::pair{"collision_s", r.collision_s},
        std::pair{"wall_time_s", r.wall_time_s},
        std::pair{"sim_speed_factor", r.sim_speed_factor}}) {
    if (auto s = CheckNonNegative(name, value); !s.ok()) return s;
  }
  for (const auto& [name, value] :
       {std::pair{"collisions", r.collisions},
        std::pair{"separation_violations", r.separation_violations},
        std::pair{"object_distance_violations",
                  r.object_distance_violations}}) {
    if (value < 0) {
      return absl::InvalidArgumentError(
          absl::StrCat(name, " must be >= 0, got ", value));
    }
  }

  std::set<std::string> object_ids;
  for (size_t i = 0; i < r.objects.size(); ++i) {
    const ObjectTimes& o = r.objects[i];
    const std::string f = absl::StrCat("objects[", i, "]");
    if (auto s = CheckObjectId(f + ".id", o.id); !s.ok()) return s;
    if (!object_ids.insert(o.id).second) {
      return absl::InvalidArgumentError(
          absl::StrCat(f, ".id '", o.id, "' appears twice"));
    }
    for (const auto& [name, value] :
         {std::pair{"detected_at_s", o.detected_at_s},
          std::pair{"ready_at_s", o.ready_at_s},
          std::pair{"covered_at_s", o.covered_at_s}}) {
      if (!value.has_value()) continue;
      if (auto s = CheckNonNegative(absl::StrCat(f, ".", name), *value);
          !s.ok()) {
        return s;
      }
    }
  }

  std::set<int> drone_ids;
  for (size_t i = 0; i < r.drone_stats.size(); ++i) {
    const DroneStats& d = r.drone_stats[i];
    const std::string f = absl::StrCat("drone_stats[", i, "]");
    if (auto s = CheckDrone(f + ".id", d.id, r.drones); !s.ok()) return s;
    if (!drone_ids.insert(d.id).second) {
      return absl::InvalidArgumentError(
          absl::StrCat(f, ".id ", d.id, " appears twice"));
    }
    for (const auto& [name, value] :
         {std::pair{"explore_s", d.explore_s},
          std::pair{"observe_s", d.observe_s},
          std::pair{"auction_s", d.auction_s}, std::pair{"cover_s", d.cover_s},
          std::pair{"distance_m", d.distance_m}}) {
      if (auto s = CheckNonNegative(absl::StrCat(f, ".", name), value);
          !s.ok()) {
        return s;
      }
    }
  }

  auto check_counts = [](const std::string& f,
                         const MessageCounts& c) -> absl::Status {
    if (c.sent < 0 || c.delivered < 0 || c.dropped < 0) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s counts must be >= 0, got sent=%d delivered=%d dropped=%d", f,
          c.sent, c.delivered, c.dropped));
    }
    return absl::OkStatus();
  };
  if (auto s = check_counts("messages", r.messages); !s.ok()) return s;
  for (const auto& [type, counts] : r.messages_by_type) {
    if (type.empty()) {
      return absl::InvalidArgumentError(
          "messages_by_type has an empty message type");
    }
    if (auto s = check_counts(absl::StrCat("messages_by_type['", type, "']"),
                              counts);
        !s.ok()) {
      return s;
    }
  }

  for (size_t i = 0; i < r.role_intervals.size(); ++i) {
    const RoleInterval& ri = r.role_intervals[i];
    const std::string f = absl::StrCat("role_intervals[", i, "]");
    if (auto s = CheckDrone(f + ".drone_id", ri.drone_id, r.drones); !s.ok()) {
      return s;
    }
    if (auto s = CheckNonNegative(f + ".start_s", ri.start_s); !s.ok())
      return s;
    if (auto s = CheckFinite(f + ".end_s", ri.end_s); !s.ok()) return s;
    if (ri.end_s < ri.start_s) {
      return absl::InvalidArgumentError(absl::StrCat(
          f, ".end_s must be >= start_s ", ri.start_s, ", got ", ri.end_s));
    }
  }

  for (size_t i = 0; i < r.captures.size(); ++i) {
    const Capture& c = r.captures[i];
    const std::string f = absl::StrCat("captures[", i, "]");
    if (c.drone_ids.empty()) {
      return absl::InvalidArgumentError(f + ".drone_ids must not be empty");
    }
    if (auto s = CheckObjectId(f + ".object_id", c.object_id); !s.ok()) {
      return s;
    }
    for (size_t j = 0; j < c.drone_ids.size(); ++j) {
      if (auto s = CheckDrone(absl::StrCat(f, ".drone_ids[", j, "]"),
                              c.drone_ids[j], r.drones);
          !s.ok()) {
        return s;
      }
    }
    for (size_t a = 0; a < 4; ++a) {
      for (size_t b = 0; b < 3; ++b) {
        if (auto s = CheckFinite(
                absl::StrCat(f, ".partition_corners_m[", a, "][", b, "]"),
                c.partition_corners_m[a][b]);
            !s.ok()) {
          return s;
        }
      }
    }
    if (c.tick < 0) {
      return absl::InvalidArgumentError(
          absl::StrCat(f, ".tick must be >= 0, got ", c.tick));
    }
  }

  for (size_t i = 0; i < r.trajectories.size(); ++i) {
    const TrajectorySample& t = r.trajectories[i];
    const std::string f = absl::StrCat("trajectories[", i, "]");
    if (auto s = CheckDrone(f + ".drone_id", t.drone_id, r.drones); !s.ok()) {
      return s;
    }
    for (const auto& [name, value] :
         {std::pair{"t_s", t.t_s}, std::pair{"x_m", t.x_m},
          std::pair{"y_m", t.y_m}, std::pair{"z_m", t.z_m},
          std::pair{"yaw_rad", t.yaw_rad}}) {
      if (auto s = CheckFinite(absl::StrCat(f, ".", name), value); !s.ok()) {
        return s;
      }
    }
  }
  return absl::OkStatus();
}

std::string NewUuid() {
  static thread_local std::mt19937_64 rng([] {
    std::random_device device;
    std::seed_seq seq{device(), device(), device(), device(),
                      device(), device(), device(), device()};
    return std::mt19937_64(seq);
  }());
  std::array<uint8_t, 16> bytes;
  for (size_t i = 0; i < bytes.size(); i += 8) {
    const uint64_t v = rng();
    for (size_t j = 0; j < 8; ++j) bytes[i + j] = (v >> (8 * j)) & 0xff;
  }
  bytes[6] = (bytes[6] & 0x0f) | 0x40;  // version 4
  bytes[8] = (bytes[8] & 0x3f) | 0x80;  // RFC 4122 variant
  std::string out;
  out.reserve(36);
  for (size_t i = 0; i < bytes.size(); ++i) {
    if (i == 4 || i == 6 || i == 8 || i == 10) out.push_back('-');
    absl::StrAppendFormat(&out, "%02x", bytes[i]);
  }
  return out;
}

}  // namespace simcov::storage
