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
  r.status = seed % 7 == 3   ? MissionStatus::kTimeLimit
             : seed % 7 == 6 ? MissionStatus::kIncompleteCoverage
                             : MissionStatus::kCompleted;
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
  // The fields added later draw from their own generator, so that every
  // other value stays what it was for the seed.
  std::mt19937_64 later(seed * 0x5851f42d4c957f2dull + 7);
  auto later_uniform = [&](double lo, double hi) {
    return lo + (hi - lo) * std::uniform_real_distribution<double>(0, 1)(later);
  };
  r.planned_delta_px_per_m = later_uniform(180, 554.2562584220407);
  // Agents done ends an incomplete-coverage mission, and most completed ones.
  if (r.status == MissionStatus::kIncompleteCoverage ||
      (r.completed && seed % 3 != 0)) {
    r.agents_done_at_s = r.mission_time_s;
  }
  if (seed % 5 == 2) {
    r.collisions = 2;
    r.collision_s = later_uniform(0.05, 4);
  }
  r.object_distance_violations = static_cast<int64_t>(seed % 4);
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

std::string OldFormatMissionJson() {
  // Keys as mission_json.cc wrote them up to schema version 2.
  return R"({"captures":[{"drone_ids":[1,2],"group_id":1,"object_id":"block-1",)"
         R"("partition_corners_m":[[0.0,0.0,2.0],[6.5,0.0,2.0],[6.5,0.0,7.0],)"
         R"([0.0,0.0,7.0]],"reason":"","tick":2410,"valid":true}],)"
         R"("collisions":1,"completed":true,"config":{"k":2,"m":2,)"
         R"("tick_s":0.05},"coverage_fraction":0.995,"drone_stats":[{)"
         R"("auction_s":12.0,"cover_s":80.5,"distance_m":640.25,"explore_s":)"
         R"(60.0,"id":1,"observe_s":30.0},{"auction_s":10.0,"cover_s":82.5,)"
         R"("distance_m":610.75,"explore_s":62.0,"id":2,"observe_s":28.0}],)"
         R"("drones":2,"ended_at":"2026-12-01T08:00:09.500000Z","id":17,"k":2,)"
         R"("mean_delta_px_per_m":312.5,"messages":{"by_type":{"bid":{)"
         R"("delivered":40,"dropped":2,"sent":42}},"delivered":40,"dropped":2,)"
         R"("sent":42},"mission_time_s":182.5,"objects":[{"covered_at_s":150.0,)"
         R"("detected_at_s":20.5,"id":"block-1","ready_at_s":45.0}],)"
         R"("role_intervals":[{"drone_id":1,"end_s":60.0,"role":"explore",)"
         R"("start_s":0.0}],"run_index":0,"scenario":"scenario-a",)"
         R"("scenario_hash":"00000000000000aa","seed":7,)"
         R"("separation_violations":3,"sim_speed_factor":19.2,)"
         R"("software_version":"0.1.0","started_at":)"
         R"("2026-12-01T08:00:00.000000Z","status":"completed","study":)"
         R"("old-study","trajectories":[{"drone_id":1,"t_s":0.0,"x_m":0.0,)"
         R"("y_m":0.0,"yaw_rad":0.0,"z_m":0.0}],)"
         R"("uid":"3f0b6c1e-8d2a-4c55-9e7b-0a1d2c3e4f50","variant":"AD",)"
         R"("wall_time_s":9.5})";
}

}  // namespace simcov::storage::testing
