#include "storage/testing/sample_mission.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "nlohmann/json.hpp"

namespace simcov::storage::testing {
namespace {

// Scenario-style object names; the third one holds the characters that need
// quoting in a PostgreSQL array literal and non-ASCII text.
std::string ObjectName(int index) {
  if (index == 3) return "hall \"north\", {\\ø}";
  return absl::StrCat("block-", index);
}

}  // namespace

MissionRecord MakeSampleMission(uint64_t seed, const SampleShape& shape) {
  std::mt19937_64 rng(seed * 0x9e3779b97f4a7c15ull + 1);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto uniform = [&](double lo, double hi) {
    return lo + (hi - lo) * unit(rng);
  };

  MissionRecord r;
  const uint64_t a = rng(), b = rng();
  r.uid = absl::StrFormat("%08x-%04x-4%03x-%04x-%012x", a >> 32,
                          (a >> 16) & 0xffff, a & 0xfff,
                          0x8000 | ((b >> 48) & 0x3fff), b & 0xffffffffffffull);
  r.scenario = seed % 2 == 0 ? "A" : "B";
  r.scenario_hash = absl::StrFormat("%016x", rng());
  r.software_version = "0.1.0";
  // Canonical JSON text (what FromJson produces), so records round-trip.
  r.config_json = nlohmann::json{
      {"broker", {{"latency_ticks", 1}, {"loss", uniform(0, 0.3)}}},
      {"k", shape.k},
      {"m", shape.drones},
      {"seed", seed},
      {"tick_s",
       0.05}}.dump();
  r.started_at = Timestamp(std::chrono::microseconds(
      1765670400000000LL + static_cast<int64_t>(seed) * 977000123LL));
  r.wall_time_s = uniform(2, 9);
  r.ended_at = r.started_at + std::chrono::microseconds(
                                  static_cast<int64_t>(r.wall_time_s * 1e6));
  constexpr Variant kVariants[] = {Variant::kAD, Variant::kOB, Variant::kSB,
                                   Variant::kFP};
  r.variant = kVariants[seed % 4];
  r.k = shape.k;
  r.drones = shape.drones;
  r.seed = seed;
  r.status =
      seed % 7 == 3 ? MissionStatus::kTimeLimit : MissionStatus::kCompleted;
  r.completed = r.status == MissionStatus::kCompleted;
  r.mission_time_s = shape.duration_s * uniform(0.8, 1.0);
  r.coverage_fraction = r.completed ? uniform(0.99, 1.0) : uniform(0.4, 0.9);
  r.mean_delta_px_per_m = uniform(180, 554.2562584220407);
  r.sim_speed_factor = r.mission_time_s / r.wall_time_s;

  for (int o = 1; o <= shape.objects; ++o) {
    ObjectTimes t;
    t.id = ObjectName(o);
    t.detected_at_s = uniform(5, r.mission_time_s / 2);
    t.ready_at_s = *t.detected_at_s + uniform(10, 40);
    if (r.completed || o % 2 == 0) {
      t.covered_at_s =
          std::min(r.mission_time_s, *t.ready_at_s + uniform(20, 200));
    }
    r.objects.push_back(t);
  }
  for (int d = 1; d <= shape.drones; ++d) {
    DroneStats s;
    s.id = d;
    const double w0 = unit(rng), w1 = unit(rng), w2 = unit(rng), w3 = unit(rng);
    const double sum = w0 + w1 + w2 + w3;
    s.explore_s = r.mission_time_s * w0 / sum;
    s.observe_s = r.mission_time_s * w1 / sum;
    s.auction_s = r.mission_time_s * w2 / sum;
    s.cover_s = r.mission_time_s * w3 / sum;
    s.distance_m = uniform(300, 2400);
    r.drone_stats.push_back(s);
  }
  const char* kTypes[] = {"ack", "announce", "bid", "decision", "role_request"};
  for (const char* type : kTypes) {
    MessageCounts c;
    c.sent = static_cast<int64_t>(uniform(50, 5000));
    c.dropped = static_cast<int64_t>(c.sent * uniform(0, 0.3));
    c.delivered = (c.sent - c.dropped) * (shape.drones - 1);
    r.messages.sent += c.sent;
    r.messages.delivered += c.delivered;
    r.messages.dropped += c.dropped;
    r.messages_by_type[type] = c;
  }
  r.collisions = 0;
  r.separation_violations = static_cast<int64_t>(seed % 3);
  if (!shape.timelines) return r;

  constexpr Role kRoles[] = {Role::kExplore, Role::kObserve, Role::kAuction,
                             Role::kCover};
  for (int d = 1; d <= shape.drones; ++d) {
    double t = 0;
    int role = 0;
    while (t < r.mission_time_s) {
      const double end = std::min(r.mission_time_s, t + uniform(3, 60));
      r.role_intervals.push_back({d, kRoles[role], t, end});
      t = end;
      role = (role + 1 + static_cast<int>(unit(rng) * 3)) % 4;
    }
  }
  const int captures = shape.objects * 12;
  for (int c = 0; c < captures; ++c) {
    Capture cap;
    cap.group_id = c / 3 + 1;
    for (int j = 0; j < shape.k; ++j) {
      cap.drone_ids.push_back((c + j) % shape.drones + 1);
    }
    cap.object_id = ObjectName(c % shape.objects + 1);
    const double x = uniform(-100, 100), y = uniform(-100, 100);
    const double z = uniform(0, 10), length = uniform(4, 12),
                 height = uniform(3, 8);
    cap.partition_corners_m = {{{x, y, z},
                                {x + length, y, z},
                                {x + length, y, z + height},
                                {x, y, z + height}}};
    cap.tick = static_cast<int64_t>(uniform(100, r.mission_time_s / 0.05));
    cap.valid = c % 11 != 5;
    cap.reason = cap.valid ? "" : "drone 3 not at its viewpoint (0.61 m off)";
    r.captures.push_back(std::move(cap));
  }
  const int samples =
      static_cast<int>(std::floor(shape.duration_s * shape.sample_rate_hz));
  for (int d = 1; d <= shape.drones; ++d) {
    double x = uniform(-3, 3), y = uniform(-3, 3), z = 0, yaw = uniform(-3, 3);
    for (int i = 0; i < samples; ++i) {
      const double t = i / shape.sample_rate_hz;
      x += uniform(-4, 4);
      y += uniform(-4, 4);
      z = std::clamp(z + uniform(-1, 1.5), 0.0, 40.0);
      yaw = std::remainder(yaw + uniform(-0.4, 0.4), 2 * std::numbers::pi);
      r.trajectories.push_back({d, t, x, y, z, yaw});
    }
  }
  return r;
}

}  // namespace simcov::storage::testing
