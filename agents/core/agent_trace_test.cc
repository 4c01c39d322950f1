// The agent's decisions, tick by tick, over whole fake-world missions: each
// mission's trace (a hash of every agent's TickOutput and of what its
// public accessors say, at every tick) must equal the recorded one. Any
// change of any decision changes the hash; a deliberate behaviour change
// updates the constants below and says why in its commit.
//
// To find where two versions part, run both with
// SIMCOV_AGENT_TRACE_DIR=<dir>: each mission writes <dir>/<name>.trace,
// one line per tick and agent with the hash of its output, and `diff`
// shows the first tick that differs.
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "agents/core/fake_world_test_util.h"

namespace simcov::agent {
namespace {

using testing::Box;
using testing::FakeWorld;
using testing::WorldOptions;

// FNV-1a over the exact bits of every field (doubles included: the agent
// is deterministic, so a refactor that keeps its arithmetic keeps them).
class Hasher {
 public:
  uint64_t value() const { return h_; }

  void Bytes(uint64_t v) {
    for (int i = 0; i < 8; ++i) {
      h_ ^= (v >> (8 * i)) & 0xff;
      h_ *= 0x100000001b3ULL;
    }
  }
  void Add(double v) { Bytes(std::bit_cast<uint64_t>(v)); }
  void Add(int64_t v) { Bytes(static_cast<uint64_t>(v)); }
  void Add(int v) { Add(static_cast<int64_t>(v)); }
  void Add(size_t v) { Add(static_cast<int64_t>(v)); }
  void Add(bool v) { Add(static_cast<int64_t>(v)); }
  void Add(const std::string& s) {
    Add(s.size());
    for (char c : s) Bytes(static_cast<unsigned char>(c));
  }
  template <typename E>
  requires std::is_enum_v<E>
  void Add(E e) { Add(static_cast<int64_t>(e)); }
  void Add(const geo::Vec2& v) {
    Add(v.x());
    Add(v.y());
  }
  void Add(const geo::Vec3& v) {
    Add(v.x());
    Add(v.y());
    Add(v.z());
  }
  template <typename T>
  void Add(const std::vector<T>& v) {
    Add(v.size());
    for (const T& x : v) Add(x);
  }
  template <typename T, size_t N>
  void Add(const std::array<T, N>& v) {
    for (const T& x : v) Add(x);
  }
  template <typename T>
  void Add(const std::optional<T>& v) {
    Add(v.has_value());
    if (v) Add(*v);
  }

  void Add(const geo::Wall& w) {
    Add(w.start);
    Add(w.end);
    Add(w.base_z_m);
    Add(w.height_m);
  }
  void Add(const geo::ObjectModel& m) {
    Add(m.footprint);
    Add(m.height_m);
    Add(m.walls);
  }
  void Add(const Viewpoint& v) {
    Add(v.position_m);
    Add(v.yaw_rad);
    Add(v.pitch_rad);
  }
  void Add(const Partition& p) {
    Add(p.id);
    Add(p.surface_index);
    Add(p.kind);
    Add(p.corners_m);
    Add(p.corner_vertex_m);
    Add(p.viewpoints);
  }
  void Add(const DepthSample& s) {
    Add(s.camera_position_m);
    Add(s.surface_point_m);
  }
  void Add(const MotionSetpoint& s) {
    Add(s.mode);
    Add(s.velocity_mps);
    Add(s.position_m);
    Add(s.yaw_rad);
    Add(s.camera_pitch_rad);
  }
  void Add(const AbstractRequest& r) {
    Add(r.request_id);
    Add(r.object_id);
    Add(r.samples);
  }
  void Add(const ComputeRequest& r) {
    Add(r.request_id);
    Add(r.object_id);
    Add(r.model);
    Add(r.k);
    Add(r.parallel_teams);
    Add(r.others);
    Add(r.wall_indices);
    Add(r.fixed_delta_px_per_m);
  }
  void Add(const CaptureCommand& c) {
    Add(c.group_id);
    Add(c.object_id);
    Add(c.partition_id);
    Add(c.corners_m);
    Add(c.planned_delta_px_per_m);
    Add(c.corner_vertex_m);
    Add(c.viewpoint);
  }
  void Add(const CaptureCheckRequest& r) {
    Add(r.request_id);
    Add(r.group_id);
    Add(r.tick);
    Add(r.corners_m);
    Add(r.corner_vertex_m);
  }
  void Add(const RoleChange& c) {
    Add(c.tick);
    Add(c.from);
    Add(c.to);
  }

  // Payloads.
  void Add(const RoleRequest& m) { Add(m.object_id); }
  void Add(const RoleReply& m) {
    Add(m.role);
    Add(m.position_m);
    Add(m.load_s);
  }
  void Add(const OfferedItem& m) {
    Add(m.partition_id);
    Add(m.surface_index);
    Add(m.first_viewpoint_m);
  }
  void Add(const ConstellationOffer& m) {
    Add(m.auction_id);
    Add(m.object_id);
    Add(m.variant);
    Add(m.k);
    Add(m.start_tick);
    Add(m.items);
  }
  void Add(const Bid& m) {
    Add(m.auction_id);
    Add(m.eta_s);
    Add(m.load_s);
    Add(m.cost_s);
    Add(m.position_m);
  }
  void Add(const TeamAssignment& m) {
    Add(m.team_id);
    Add(m.members);
    Add(m.partitions);
    Add(m.delta_px_per_m);
  }
  void Add(const Decision& m) {
    Add(m.auction_id);
    Add(m.object_id);
    Add(m.teams);
    Add(m.object_footprint);
    Add(m.object_height_m);
  }
  void Add(const Ack& m) {
    Add(m.auction_id);
    Add(m.team_id);
  }
  void Add(const Confirm& m) {
    Add(m.auction_id);
    Add(m.team_id);
    Add(m.lease_expiry_tick);
  }
  void Add(const Cancel& m) {
    Add(m.auction_id);
    Add(m.team_id);
  }
  void Add(const Release& m) {
    Add(m.team_id);
    Add(m.progress);
    Add(m.skipped);
  }
  void Add(const ObjectAnnouncement& m) {
    Add(m.object_id);
    Add(m.detected_tick);
    Add(m.center_m);
    Add(m.radius_m);
    Add(m.model);
    Add(m.withdrawn);
    Add(m.covered);
  }
  void Add(const Lease& m) {
    Add(m.team_id);
    Add(m.expiry_tick);
    Add(m.keep_items);
  }
  void Add(const Heartbeat& m) {
    Add(m.position_m);
    Add(m.velocity_mps);
    Add(m.role);
    Add(m.team_id);
    Add(m.team_progress);
    Add(m.in_team);
    Add(m.team_items);
    Add(m.leases);
    Add(m.explored);
    Add(m.team_skipped);
  }
  void Add(const Ready& m) {
    Add(m.team_id);
    Add(m.item_index);
    Add(m.blocked);
    Add(m.seen_points_m);
  }
  void Add(const CaptureAt& m) {
    Add(m.team_id);
    Add(m.item_index);
    Add(m.attempt);
    Add(m.capture_tick);
    Add(m.skip);
    Add(m.seen_points_m);
    Add(m.captured);
  }
  void Add(const CaptureCheck& m) {
    Add(m.team_id);
    Add(m.item_index);
    Add(m.attempt);
    Add(m.ok);
    Add(m.matched_fraction);
  }
  void Add(const Envelope& e) {
    Add(e.from);
    Add(e.to);
    Add(e.sent_tick);
    Add(e.payload.index());
    std::visit([this](const auto& m) { Add(m); }, e.payload);
  }

  void Add(const TickOutput& o) {
    Add(o.setpoint);
    Add(o.outbox);
    Add(o.perceive);
    Add(o.abstract_requests);
    Add(o.compute_requests);
    Add(o.capture);
    Add(o.capture_check_requests);
    Add(o.role_changes);
    Add(o.done);
  }
  // What the agent's accessors say after its step.
  void Add(const Agent& a) {
    Add(a.role());
    Add(a.role_seconds());
    const std::optional<Agent::Holding> h = a.holding();
    Add(h.has_value());
    if (h) {
      Add(h->team_id);
      Add(h->object_id);
      Add(h->partition_ids);
    }
    Add(a.own_objects());
    Add(a.captures());
    Add(a.covered_objects());
    Add(a.explored_fraction());
    Add(a.nav_target());
    Add(a.tick());
  }

 private:
  uint64_t h_ = 0xcbf29ce484222325ULL;
};

struct Mission {
  std::string name;
  Variant variant = Variant::kAD;
  int k = 2;
  int drones = 4;
  uint64_t seed = 1;
  double max_s = 1500;
  // Variations.
  double loss = 0;
  int latency_ticks = 1;
  bool end_explored = false;
  DroneId kill = 0;  // fails at kill_s
  double kill_s = 0;
  bool fail_south_wall = false;  // every image of one wall fails
  bool crowded = false;          // the scenario with more buildings
  uint64_t expected = 0;         // recorded final hash
};

std::vector<Box> Buildings(bool crowded) {
  std::vector<Box> boxes = {Box{geo::Vec2(15, 10), geo::Vec2(30, 22), 12},
                            Box{geo::Vec2(-35, -30), geo::Vec2(-20, -18), 9},
                            // An obstacle: avoided, never covered.
                            Box{geo::Vec2(-5, 25), geo::Vec2(-1, 29), 15,
                                /*obstacle=*/true}};
  if (crowded) {
    // A low building beside the tall one (viewpoints of one planned while
    // the other is unknown lie at or over it).
    boxes.push_back(Box{geo::Vec2(15, -4), geo::Vec2(27, 4), 5});
    boxes.push_back(Box{geo::Vec2(-30, 15), geo::Vec2(-22, 30), 18});
  }
  return boxes;
}

int Objects(const std::vector<Box>& boxes) {
  int n = 0;
  for (const Box& b : boxes) n += !b.obstacle;
  return n;
}

struct Trace {
  uint64_t hash = 0;
  int64_t ticks = 0;
  bool all_done = false;
};

Trace Fly(const Mission& m) {
  Config c;
  c.variant = m.variant;
  c.k = m.k;
  c.seed = m.seed;
  c.area_min_m = geo::Vec2(-50, -50);
  c.area_max_m = geo::Vec2(50, 50);
  const std::vector<Box> boxes = Buildings(m.crowded);
  c.object_count = Objects(boxes);
  c.end_explored = m.end_explored;
  if (m.fail_south_wall) c.max_capture_attempts = 2;
  WorldOptions options;
  options.seed = m.seed;
  options.loss = m.loss;
  options.latency_ticks = m.latency_ticks;
  FakeWorld world(options, boxes, c, m.drones, m.drones);
  if (m.fail_south_wall) {
    world.fail_check = [](DroneId, const CaptureCommand& capture) {
      for (const geo::Vec3& corner : capture.corners_m) {
        if (std::abs(corner.y() - 10) > 0.5) return false;
      }
      return true;
    };
  }
  std::ofstream dump;
  if (const char* dir = std::getenv("SIMCOV_AGENT_TRACE_DIR")) {
    dump.open(std::string(dir) + "/" + m.name + ".trace");
  }
  Hasher mission;
  world.on_output = [&](DroneId id, const TickOutput& out) {
    Hasher h;
    h.Add(id);
    h.Add(out);
    h.Add(world.agent(id));
    mission.Bytes(h.value());
    if (dump.is_open()) {
      dump << world.tick() << ' ' << id << ' ' << std::hex << h.value()
           << std::dec << '\n';
    }
  };
  bool killed = false;
  while (world.time_s() < m.max_s && !world.AllDone()) {
    if (m.kill != 0 && !killed && world.time_s() >= m.kill_s) {
      world.Kill(m.kill);
      killed = true;
    }
    world.Step();
  }
  mission.Add(world.tick());
  return Trace{mission.value(), world.tick(), world.AllDone()};
}

// The recorded traces. Seeds 1 and 2 of every variant for k = 1, 2, 3
// (2, 4 and 6 drones), then missions that take the rarer paths: loss and
// latency, a failing member and a failing FP leader, the explored end, a
// wall whose images never pass (given up, planned again), and a denser
// scenario.
std::vector<Mission> Missions() {
  std::vector<Mission> out;
  const std::vector<uint64_t> hashes = {
      // AD, OB, SB, FP; each k = 1, 2, 3; each seed 1, 2.
      // AD
      0x0939b4d9d0dd3dd5ULL,
      0x668f6a4f3c925850ULL,
      0x851aa97a3da724a7ULL,
      0xd3f3d0c94ff8a320ULL,
      0xc855ac0aafbd529eULL,
      0x32d68af625d46e81ULL,
      // OB
      0x3f0f8c90adcd67caULL,
      0x16d6c62d107a053fULL,
      0x511b4cb9df08184eULL,
      0xd6fba20e82cfc928ULL,
      0xc9be31334b03d74aULL,
      0x107f6e2730bf34d8ULL,
      // SB
      0xc57fcb47436254f3ULL,
      0x21f6a99d32a8a002ULL,
      0xc1a207ca00620c25ULL,
      0x2a859f7d17807b28ULL,
      0x528aadc12b101f18ULL,
      0x1e94df54ba4b95a8ULL,
      // FP
      0xf6ef09a665540425ULL,
      0x58da0df2ef4449abULL,
      0x082b42794c47d89dULL,
      0xd50615410da70704ULL,
      0xab6928db8eebe49eULL,
      0x351b5e0d48a6c16cULL,
  };
  size_t next = 0;
  for (Variant v : {Variant::kAD, Variant::kOB, Variant::kSB, Variant::kFP}) {
    for (int k = 1; k <= 3; ++k) {
      for (uint64_t seed = 1; seed <= 2; ++seed) {
        Mission m;
        m.name = std::string(VariantName(v)) + "_k" + std::to_string(k) +
                 "_seed" + std::to_string(seed);
        m.variant = v;
        m.k = k;
        m.drones = 2 * k;
        m.seed = seed;
        m.expected = hashes[next++];
        out.push_back(m);
      }
    }
  }
  auto add = [&](Mission m) { out.push_back(std::move(m)); };
  add({.name = "AD_k2_loss",
       .seed = 3,
       .loss = 0.3,
       .latency_ticks = 3,
       .expected = 0x3a7c4965b4c6e6bfULL});
  add({.name = "OB_k2_loss",
       .variant = Variant::kOB,
       .seed = 4,
       .loss = 0.3,
       .latency_ticks = 3,
       .expected = 0x5b7df6d86675aeadULL});
  add({.name = "SB_k3_loss",
       .variant = Variant::kSB,
       .k = 3,
       .drones = 6,
       .seed = 5,
       .loss = 0.2,
       .latency_ticks = 2,
       .expected = 0x8f9f821218206e18ULL});
  add({.name = "AD_k2_member_fails",
       .seed = 3,
       .kill = 2,
       .kill_s = 150,
       .expected = 0x06943d8d26043685ULL});
  add({.name = "FP_k2_leader_fails",
       .variant = Variant::kFP,
       .seed = 3,
       .kill = 1,
       .kill_s = 60,
       .expected = 0x6f1831a19edf0aafULL});
  add({.name = "AD_k2_explored_end",
       .seed = 5,
       .max_s = 3000,
       .end_explored = true,
       .expected = 0x6e369b97e0405d1eULL});
  add({.name = "OB_k2_wall_never_passes",
       .variant = Variant::kOB,
       .seed = 5,
       .fail_south_wall = true,
       .expected = 0xc57e0716ddabe263ULL});
  add({.name = "AD_k3_crowded",
       .k = 3,
       .drones = 8,
       .seed = 6,
       .crowded = true,
       .expected = 0x79aa37814ab95187ULL});
  add({.name = "SB_k2_crowded",
       .variant = Variant::kSB,
       .seed = 7,
       .crowded = true,
       .expected = 0xb55eb02ffe3e4987ULL});
  return out;
}

class AgentTraceTest : public ::testing::TestWithParam<Mission> {};

TEST_P(AgentTraceTest, FliesTheRecordedMission) {
  const Mission& m = GetParam();
  const Trace t = Fly(m);
  EXPECT_EQ(t.hash, m.expected)
      << m.name << ": 0x" << std::hex << t.hash << std::dec << " after "
      << t.ticks << " ticks" << (t.all_done ? " (all done)" : "");
}

INSTANTIATE_TEST_SUITE_P(Missions, AgentTraceTest,
                         ::testing::ValuesIn(Missions()),
                         [](const ::testing::TestParamInfo<Mission>& info) {
                           return info.param.name;
                         });

}  // namespace
}  // namespace simcov::agent
