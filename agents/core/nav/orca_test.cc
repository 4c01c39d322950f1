#include "agents/core/nav/orca.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace simcov::agent::nav {
namespace {

using ::testing::HasSubstr;

constexpr double kTickS = 0.05;
constexpr double kAltitudeM = 30;
// Required separation between two drones (m); OrcaOptions keeps 3.5 m.
constexpr double kSeparationM = 3.0;
constexpr double kArriveM = 0.5;
// How fast a drone at rest may go along x (or y) while a neighbour
// constrains it: the inner radius of the 16-sided polygon inscribed in the
// circle of OrcaOptions::velocity_reach_mps.
const double kReachAlongSideMps =
    OrcaOptions{}.velocity_reach_mps * std::cos(std::acos(-1.0) / 16);

// Preferred velocity: straight at the goal at the maximum speed, slowing
// down linearly within `slow_m` of it.
geo::Vec2 Preferred(const geo::Vec2& position_m, const geo::Vec2& goal_m,
                    double max_speed_mps, double slow_m = 3) {
  const geo::Vec2 to_goal = goal_m - position_m;
  const double distance = to_goal.norm();
  if (distance < 1e-9) return geo::Vec2::Zero();
  return to_goal / distance * max_speed_mps * std::min(1.0, distance / slow_m);
}

struct Drone {
  geo::Vec2 position_m;
  geo::Vec2 goal_m;
  geo::Vec2 velocity_mps = geo::Vec2::Zero();
};

struct SimResult {
  // Least horizontal distance between any two drones over the run, taken
  // on the straight motion within each tick, not only at its ends (m).
  double min_distance_m = std::numeric_limits<double>::infinity();
  // First time each drone was within kArriveM of its goal; infinity when
  // never (s).
  std::vector<double> arrival_s;
  // Farthest each drone got from the straight segment start-goal (m).
  std::vector<double> max_detour_m;
  double max_speed_mps = 0;  // fastest setpoint any drone was given
  std::vector<Drone> final;
  std::vector<geo::Vec2> trajectory;  // every position at every tick
};

// How a drone follows its setpoint: exactly when both are 0; with a
// first-order lag of time constant `lag_s` (v += (setpoint - v) tick /
// lag_s); or, like the world's airframes, changing its velocity by at most
// accel_mps2 x tick per tick.
struct Follow {
  double lag_s = 0;
  double accel_mps2 = 0;
};

std::string Name(const Follow& follow) {
  char name[64];
  if (follow.accel_mps2 > 0) {
    std::snprintf(name, sizeof name, "acceleration %.1f m/s^2",
                  follow.accel_mps2);
  } else {
    std::snprintf(name, sizeof name, "lag %.1f s", follow.lag_s);
  }
  return name;
}

// Every drone runs OrcaVelocity on the positions and velocities of the
// others at the start of each tick (all at once, as if broadcast), then
// follows the setpoint as `follow` says and moves at its new velocity for
// one tick.
SimResult Simulate(std::vector<Drone> drones, double duration_s,
                   const Follow& follow, const OrcaOptions& options = {}) {
  SimResult result;
  const std::size_t n = drones.size();
  result.arrival_s.assign(n, std::numeric_limits<double>::infinity());
  result.max_detour_m.assign(n, 0);
  std::vector<geo::Vec2> starts;
  for (const Drone& d : drones) starts.push_back(d.position_m);
  const int ticks = static_cast<int>(std::lround(duration_s / kTickS));
  for (int tick = 0; tick < ticks; ++tick) {
    std::vector<OrcaPeer> broadcast(n);
    for (std::size_t i = 0; i < n; ++i) {
      broadcast[i].position_m << drones[i].position_m, kAltitudeM;
      broadcast[i].velocity_mps << drones[i].velocity_mps, 0;
    }
    std::vector<geo::Vec2> setpoints(n);
    for (std::size_t i = 0; i < n; ++i) {
      std::vector<OrcaPeer> peers;
      for (std::size_t j = 0; j < n; ++j) {
        if (j != i) peers.push_back(broadcast[j]);
      }
      setpoints[i] =
          OrcaVelocity(broadcast[i].position_m, drones[i].velocity_mps,
                       Preferred(drones[i].position_m, drones[i].goal_m,
                                 options.max_speed_mps),
                       peers, options);
      result.max_speed_mps =
          std::max(result.max_speed_mps, setpoints[i].norm());
    }
    std::vector<geo::Vec2> before(n);
    for (std::size_t i = 0; i < n; ++i) {
      Drone& d = drones[i];
      before[i] = d.position_m;
      if (follow.accel_mps2 > 0) {
        geo::Vec2 change = setpoints[i] - d.velocity_mps;
        const double most = follow.accel_mps2 * kTickS;
        if (change.norm() > most) change *= most / change.norm();
        d.velocity_mps += change;
      } else if (follow.lag_s > 0) {
        d.velocity_mps +=
            (setpoints[i] - d.velocity_mps) * (kTickS / follow.lag_s);
      } else {
        d.velocity_mps = setpoints[i];
      }
      d.position_m += d.velocity_mps * kTickS;
      result.trajectory.push_back(d.position_m);
      const double t = (tick + 1) * kTickS;
      if ((d.position_m - d.goal_m).norm() <= kArriveM &&
          result.arrival_s[i] == std::numeric_limits<double>::infinity()) {
        result.arrival_s[i] = t;
      }
      result.max_detour_m[i] =
          std::max(result.max_detour_m[i],
                   geo::DistanceToSegment(starts[i], d.goal_m, d.position_m));
    }
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = i + 1; j < n; ++j) {
        result.min_distance_m = std::min(
            result.min_distance_m,
            geo::DistanceToSegment(before[j] - before[i],
                                   drones[j].position_m - drones[i].position_m,
                                   geo::Vec2::Zero()));
      }
    }
  }
  result.final = drones;
  return result;
}

std::string Report(const SimResult& r) {
  std::string out =
      "min distance " + std::to_string(r.min_distance_m) + " m; arrivals (s):";
  for (double t : r.arrival_s) out += " " + std::to_string(t);
  out += "; max detour (m):";
  for (double m : r.max_detour_m) out += " " + std::to_string(m);
  return out;
}

// The airframes' acceleration limit in the world (WorldConfig).
constexpr double kAccelMps2 = 4;

// Runs `drones` for `duration_s` with exact following, with a 0.5 s lag and
// limited to kAccelMps2; every drone must come within kArriveM of its goal
// before `arrive_by_s` and be there at the end, and no two may come closer
// than kSeparationM. With exact following ORCA's own guarantee, 2 x
// radius_m, must hold too, up to what a discrete step lets through.
void ExpectSafeArrival(const std::string& name,
                       const std::vector<Drone>& drones, double arrive_by_s,
                       double duration_s) {
  for (const Follow& follow :
       {Follow{}, Follow{.lag_s = 0.5}, Follow{.accel_mps2 = kAccelMps2}}) {
    SCOPED_TRACE(name + ", " + Name(follow));
    const SimResult r = Simulate(drones, duration_s, follow);
    std::printf("[ %s, %s ] %s\n", name.c_str(), Name(follow).c_str(),
                Report(r).c_str());
    EXPECT_GE(r.min_distance_m, kSeparationM) << Report(r);
    if (follow.lag_s == 0 && follow.accel_mps2 == 0) {
      EXPECT_GE(r.min_distance_m, 2 * OrcaOptions{}.radius_m - 0.05);
    }
    for (std::size_t i = 0; i < drones.size(); ++i) {
      EXPECT_LT(r.arrival_s[i], arrive_by_s) << "drone " << i;
      EXPECT_LE((r.final[i].position_m - r.final[i].goal_m).norm(), kArriveM)
          << "drone " << i << " " << Report(r);
    }
    EXPECT_LE(r.max_speed_mps, OrcaOptions{}.max_speed_mps + 1e-12);
  }
}

TEST(OrcaTest, HeadOnAtFullSpeedBothArriveApart) {
  // 60 m apart, already flying at 5 m/s towards each other on one line.
  std::vector<Drone> drones = {{{-30, 0}, {30, 0}, {5, 0}},
                               {{30, 0}, {-30, 0}, {-5, 0}}};
  ExpectSafeArrival("head-on", drones, 15, 40);
}

TEST(OrcaTest, HeadOnWithSmallOffsetBothArriveApart) {
  std::vector<Drone> drones = {{{-30, 0}, {30, 0.5}, {5, 0}},
                               {{30, 0.5}, {-30, 0}, {-5, 0}}};
  ExpectSafeArrival("head-on offset 0.5 m", drones, 15, 40);
}

// Viewpoints 4 m apart on a line, for four team members coming from 40 m
// away.
const std::vector<geo::Vec2> kViewpoints = {{0, 0}, {4, 0}, {8, 0}, {12, 0}};

TEST(OrcaTest, FourConvergeOnNeighbouringViewpointsFromSpreadStarts) {
  std::vector<Drone> drones;
  for (int i = 0; i < 4; ++i) {
    drones.push_back({{-9 + 10 * i, 40}, kViewpoints[i]});
  }
  ExpectSafeArrival("four, parallel approach", drones, 30, 60);
}

TEST(OrcaTest, FourConvergeOnNeighbouringViewpointsCrossing) {
  // Start order reversed with respect to the viewpoints: every path crosses
  // every other.
  std::vector<Drone> drones;
  for (int i = 0; i < 4; ++i) {
    drones.push_back({{-9 + 10 * i, 40}, kViewpoints[3 - i]});
  }
  ExpectSafeArrival("four, crossing", drones, 30, 60);
}

TEST(OrcaTest, FourConvergeOnNeighbouringViewpointsFromBothSides) {
  // Two from the north, two from the south, each going to the far end.
  std::vector<Drone> drones = {{{-9, 40}, kViewpoints[3]},
                               {{21, 40}, kViewpoints[0]},
                               {{-9, -40}, kViewpoints[2]},
                               {{21, -40}, kViewpoints[1]}};
  ExpectSafeArrival("four, both sides", drones, 30, 60);
}

TEST(OrcaTest, HoveringDroneYieldsToPassingPeer) {
  // A drone hovers at its viewpoint; a peer flies past 1 m to the side.
  std::vector<Drone> drones = {{{0, 0}, {0, 0}}, {{-30, 1}, {30, 1}, {5, 0}}};
  for (const Follow& follow :
       {Follow{}, Follow{.lag_s = 0.5}, Follow{.accel_mps2 = kAccelMps2}}) {
    SCOPED_TRACE(Name(follow));
    const SimResult r = Simulate(drones, 40, follow);
    std::printf("[ hover and pass, %s ] %s\n", Name(follow).c_str(),
                Report(r).c_str());
    EXPECT_GE(r.min_distance_m, kSeparationM);
    // The hovering drone took its share: it left its viewpoint by more than
    // half a metre, and came back.
    EXPECT_GT(r.max_detour_m[0], 0.5);
    EXPECT_LE((r.final[0].position_m - r.final[0].goal_m).norm(), kArriveM);
    EXPECT_LT(r.arrival_s[1], 40);
    EXPECT_LE((r.final[1].position_m - r.final[1].goal_m).norm(), kArriveM);
  }
}

TEST(OrcaTest, OverlappingDronesSeparateWithinATick) {
  // Already 2 m apart (closer than 2 x radius_m), both wanting to stay.
  std::vector<Drone> drones = {{{0, 0}, {0, 0}}, {{2, 0}, {2, 0}}};
  const SimResult r = Simulate(drones, 0.05, Follow{});
  const double gap = (r.final[1].position_m - r.final[0].position_m).norm();
  std::printf("[ overlap ] gap after one tick %.3f m\n", gap);
  // Each moves away as fast as its reach from rest lets it: 2 + 2 x 0.05 s
  // x the reach polygon's inner radius along x.
  EXPECT_NEAR(gap, 2 + 2 * kTickS * kReachAlongSideMps, 1e-9);
  EXPECT_LT(r.final[0].position_m.x(), 0);
  EXPECT_GT(r.final[1].position_m.x(), 2);
  // With every velocity within reach, at the maximum speed: 2 + 2 x 5 m/s x
  // 0.05 s.
  OrcaOptions unbounded;
  unbounded.velocity_reach_mps = 100;
  const SimResult fast = Simulate(drones, 0.05, Follow{}, unbounded);
  EXPECT_NEAR((fast.final[1].position_m - fast.final[0].position_m).norm(), 2.5,
              1e-9);
  const SimResult later = Simulate(drones, 2, Follow{});
  EXPECT_GE((later.final[1].position_m - later.final[0].position_m).norm(),
            2 * OrcaOptions{}.radius_m - 1e-6);
}

OrcaPeer Peer(double x, double y, double z, double vx, double vy) {
  OrcaPeer peer;
  peer.position_m = {x, y, z};
  peer.velocity_mps = {vx, vy, 0};
  return peer;
}

TEST(OrcaTest, PeerFarAboveOrBelowIsIgnored) {
  const OrcaOptions options;
  const geo::Vec3 self(0, 0, kAltitudeM);
  const geo::Vec2 velocity(5, 0);
  // Head-on 10 m away, closing at 10 m/s.
  for (double dz : {options.vertical_clear_m, -options.vertical_clear_m,
                    options.vertical_clear_m + 10}) {
    const geo::Vec2 v =
        OrcaVelocity(self, velocity, velocity,
                     {Peer(10, 0, kAltitudeM + dz, -5, 0)}, options);
    EXPECT_EQ(v, velocity) << "dz " << dz;
  }
  // The same peer a little lower is avoided.
  const geo::Vec2 v = OrcaVelocity(
      self, velocity, velocity,
      {Peer(10, 0, kAltitudeM + options.vertical_clear_m - 0.5, -5, 0)},
      options);
  EXPECT_GT((v - velocity).norm(), 0.5);
}

TEST(OrcaTest, APeerAboveNeedsLessRoomTheHigherItIs) {
  const OrcaOptions options;
  const geo::Vec3 self(0, 0, kAltitudeM);
  const geo::Vec2 zero = geo::Vec2::Zero();
  // 0.9 m to the side and 3.4 m up: 3.52 m apart in space, no push.
  EXPECT_EQ(OrcaVelocity(self, zero, zero,
                         {Peer(0.9, 0, kAltitudeM + 3.4, 0, 0)}, options),
            zero);
  // The same 1 m up: the discs overlap, and the two part.
  EXPECT_LT(OrcaVelocity(self, zero, zero, {Peer(0.9, 0, kAltitudeM + 1, 0, 0)},
                         options)
                .x(),
            -0.5);
  // A teammate hovering 4 m north at the same height, and a drone passing
  // 0.9 m south and 3.45 m above: nothing pushes this drone north.
  const geo::Vec2 v = OrcaVelocity(
      self, zero, zero,
      {Peer(0, 4, kAltitudeM, 0, 0), Peer(0, -0.9, kAltitudeM + 3.45, 0, 2.4)},
      options);
  EXPECT_LE(v.y(), 0.1);
}

TEST(OrcaTest, PeerBeyondNeighbourRangeIsIgnored) {
  const OrcaOptions options;
  const geo::Vec3 self(0, 0, kAltitudeM);
  const geo::Vec2 velocity(5, 0);
  // Closing at 10 m/s: contact in (25.5 - 3.5) / 10 = 2.2 s, well within
  // time_horizon_s, yet out of range.
  const double far = options.neighbour_range_m + 0.5;
  EXPECT_EQ(OrcaVelocity(self, velocity, velocity,
                         {Peer(far, 0, kAltitudeM, -5, 0),
                          Peer(0, -far, kAltitudeM, 0, 5)},
                         options),
            velocity);
  const double near = options.neighbour_range_m - 0.5;
  const geo::Vec2 v = OrcaVelocity(self, velocity, velocity,
                                   {Peer(near, 0, kAltitudeM, -5, 0)}, options);
  EXPECT_GT((v - velocity).norm(), 0.1);
}

TEST(OrcaTest, ResultNeverExceedsMaxSpeed) {
  OrcaOptions options;
  options.max_speed_mps = 4;
  std::mt19937 rng(20240611);
  std::uniform_real_distribution<double> unit(-1, 1);
  std::uniform_int_distribution<int> count(0, 12);
  for (int trial = 0; trial < 5000; ++trial) {
    const geo::Vec3 self(unit(rng) * 5, unit(rng) * 5, kAltitudeM);
    const geo::Vec2 velocity(unit(rng) * 4, unit(rng) * 4);
    const geo::Vec2 preferred(unit(rng) * 15, unit(rng) * 15);
    std::vector<OrcaPeer> peers;
    const int k = count(rng);
    for (int i = 0; i < k; ++i) {
      // Many within 2 x radius_m: crowded, often infeasible.
      peers.push_back(Peer(unit(rng) * 6, unit(rng) * 6,
                           kAltitudeM + unit(rng) * 2, unit(rng) * 6,
                           unit(rng) * 6));
    }
    const geo::Vec2 v = OrcaVelocity(self, velocity, preferred, peers, options);
    ASSERT_TRUE(v.allFinite()) << "trial " << trial;
    ASSERT_LE(v.norm(), options.max_speed_mps) << "trial " << trial;
  }
}

TEST(OrcaTest, CrowdedTakesLeastViolation) {
  const OrcaOptions options;
  const geo::Vec3 self(0, 0, kAltitudeM);
  const geo::Vec2 zero = geo::Vec2::Zero();
  // Overlapping peers on both sides at 2 m: each asks for 15 m/s away from
  // it, more than max_speed_mps; standing still violates both equally.
  const geo::Vec2 v = OrcaVelocity(
      self, zero, zero,
      {Peer(2, 0, kAltitudeM, 0, 0), Peer(-2, 0, kAltitudeM, 0, 0)}, options);
  EXPECT_LT(v.norm(), 1e-9);
  // Peers at 2 m (asks 15 m/s away) and 3 m (asks 5 m/s away): the least
  // worst violation is as fast away from the nearer one as the drone's
  // reach from rest allows, and full speed when every velocity is in reach.
  const std::vector<OrcaPeer> two_sides = {Peer(2, 0, kAltitudeM, 0, 0),
                                           Peer(-3, 0, kAltitudeM, 0, 0)};
  const geo::Vec2 w = OrcaVelocity(self, zero, zero, two_sides, options);
  EXPECT_NEAR(w.x(), -kReachAlongSideMps, 1e-9);
  EXPECT_NEAR(w.y(), 0, 1e-9);
  OrcaOptions unbounded = options;
  unbounded.velocity_reach_mps = 100;
  const geo::Vec2 w_fast = OrcaVelocity(self, zero, zero, two_sides, unbounded);
  EXPECT_NEAR(w_fast.x(), -options.max_speed_mps, 1e-9);
  EXPECT_NEAR(w_fast.y(), 0, 1e-9);
  // Same place, same velocity: still a finite velocity within the limit.
  const geo::Vec2 u =
      OrcaVelocity(self, zero, zero, {Peer(0, 0, kAltitudeM, 0, 0)}, options);
  EXPECT_TRUE(u.allFinite());
  EXPECT_LE(u.norm(), options.max_speed_mps);
}

TEST(OrcaTest, AVelocityAPeerConstrainsStaysWithinReachOfThePresentOne) {
  OrcaOptions options;
  const geo::Vec3 self(0, 0, kAltitudeM);
  const geo::Vec2 velocity(5, 0);
  // Head-on 8 m away, 0.5 m to the side, closing at 10 m/s.
  const std::vector<OrcaPeer> peers = {Peer(8, 0.5, kAltitudeM, -5, 0)};
  const geo::Vec2 v = OrcaVelocity(self, velocity, velocity, peers, options);
  EXPECT_LE((v - velocity).norm(), options.velocity_reach_mps + 1e-9);
  EXPECT_LT(v.y(), -0.1);  // away from the peer's side
  // Without the bound ORCA asks for a change the airframe needs longer than
  // a control period or two to make.
  options.velocity_reach_mps = 100;
  const geo::Vec2 wide = OrcaVelocity(self, velocity, velocity, peers, options);
  EXPECT_GT((wide - velocity).norm(), OrcaOptions{}.velocity_reach_mps);
  EXPECT_LT(wide.y(), -0.1);
}

TEST(OrcaTest, AVelocityNoPeerConstrainsIsThePreferredOneHoweverFar) {
  const OrcaOptions options;
  const geo::Vec3 self(0, 0, kAltitudeM);
  // A peer in range, flying away: its half-plane admits the preferred
  // velocity, 5 m/s from the present one.
  const geo::Vec2 v = OrcaVelocity(self, geo::Vec2::Zero(), geo::Vec2(5, 0),
                                   {Peer(10, 10, kAltitudeM, 0, 5)}, options);
  EXPECT_EQ(v, geo::Vec2(5, 0));
}

TEST(OrcaTest, NoPeersReturnsPreferredCapped) {
  const OrcaOptions options;
  const geo::Vec3 self(3, 4, kAltitudeM);
  const geo::Vec2 velocity(1, 2);
  EXPECT_EQ(OrcaVelocity(self, velocity, geo::Vec2(3, -1), {}, options),
            geo::Vec2(3, -1));
  EXPECT_EQ(OrcaVelocity(self, velocity, geo::Vec2::Zero(), {}, options),
            geo::Vec2::Zero());
  const geo::Vec2 capped =
      OrcaVelocity(self, velocity, geo::Vec2(12, -9), {}, options);
  EXPECT_NEAR(capped.x(), 4, 1e-12);
  EXPECT_NEAR(capped.y(), -3, 1e-12);
  EXPECT_LE(capped.norm(), options.max_speed_mps);
  // A peer moving away, out of reach within the horizon, changes nothing.
  EXPECT_EQ(OrcaVelocity(self, velocity, geo::Vec2(3, -1),
                         {Peer(-7, 4, kAltitudeM, -5, 0)}, options),
            geo::Vec2(3, -1));
}

TEST(OrcaTest, ValidateNamesFieldAndValue) {
  EXPECT_TRUE(OrcaOptions{}.Validate().ok());
  struct Field {
    const char* name;
    double OrcaOptions::*member;
  };
  const Field fields[] = {
      {"radius_m", &OrcaOptions::radius_m},
      {"time_horizon_s", &OrcaOptions::time_horizon_s},
      {"max_speed_mps", &OrcaOptions::max_speed_mps},
      {"vertical_clear_m", &OrcaOptions::vertical_clear_m},
      {"neighbour_range_m", &OrcaOptions::neighbour_range_m},
      {"tick_s", &OrcaOptions::tick_s},
      {"velocity_reach_mps", &OrcaOptions::velocity_reach_mps}};
  const struct {
    double value;
    const char* text;
  } bad[] = {{-1, "-1"},
             {0, "0"},
             {std::numeric_limits<double>::quiet_NaN(), "nan"},
             {std::numeric_limits<double>::infinity(), "inf"}};
  for (const Field& field : fields) {
    for (const auto& [value, text] : bad) {
      OrcaOptions options;
      options.*field.member = value;
      const absl::Status status = options.Validate();
      EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument)
          << field.name << " = " << text;
      EXPECT_THAT(status.message(), HasSubstr(field.name));
      EXPECT_THAT(status.message(), HasSubstr(std::string("got ") + text));
    }
  }
}

TEST(OrcaTest, Deterministic) {
  std::vector<Drone> drones;
  for (int i = 0; i < 4; ++i) {
    drones.push_back({{-9 + 10 * i, 40}, kViewpoints[3 - i]});
  }
  const SimResult a = Simulate(drones, 30, Follow{.lag_s = 0.5});
  const SimResult b = Simulate(drones, 30, Follow{.lag_s = 0.5});
  ASSERT_EQ(a.trajectory.size(), b.trajectory.size());
  for (std::size_t i = 0; i < a.trajectory.size(); ++i) {
    ASSERT_EQ(a.trajectory[i], b.trajectory[i]) << "sample " << i;
  }
  // The order peers arrive in does not matter either.
  const OrcaOptions options;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(-1, 1);
  for (int trial = 0; trial < 500; ++trial) {
    std::vector<OrcaPeer> peers;
    for (int i = 0; i < 6; ++i) {
      peers.push_back(Peer(unit(rng) * 8, unit(rng) * 8, kAltitudeM,
                           unit(rng) * 5, unit(rng) * 5));
    }
    const geo::Vec3 self(0, 0, kAltitudeM);
    const geo::Vec2 velocity(unit(rng) * 3, unit(rng) * 3);
    const geo::Vec2 preferred(unit(rng) * 5, unit(rng) * 5);
    const geo::Vec2 v = OrcaVelocity(self, velocity, preferred, peers, options);
    std::reverse(peers.begin(), peers.end());
    ASSERT_EQ(OrcaVelocity(self, velocity, preferred, peers, options), v)
        << "trial " << trial;
  }
}

}  // namespace
}  // namespace simcov::agent::nav
