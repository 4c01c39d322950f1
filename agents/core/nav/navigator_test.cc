#include "agents/core/nav/navigator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

#include "agents/core/nav/testing/synthetic_frames.h"

namespace simcov::agent::nav {
namespace {

using testing::Box;
using testing::Prism;

constexpr double kInf = std::numeric_limits<double>::infinity();
// The world's drone: a point mass under velocity setpoints, 4 m/s^2, 3 m/s
// vertically, 90 deg/s of yaw (and of gimbal pitch), at 0.05 s ticks; two
// depth frames per second.
constexpr double kTickS = 0.05;
constexpr double kAccelMps2 = 4;
constexpr double kMaxSpeedMps = 10;
constexpr double kMaxVerticalMps = 3;
constexpr double kYawRate = 1.5707963267948966;
constexpr int kTicksPerFrame = 10;
// Violation threshold between a drone and anything else.
constexpr double kViolationM = 3.0;

// Faces sit 0.3 m off the 1 m column edges, as in the planner's tests.
const Prism kBlock = Box(-9.7, -9.7, 10.3, 10.3, 15);  // 20 m square, 15 m

double Wrap(double a) {
  a = std::remainder(a, 2 * M_PI);
  if (a <= -M_PI) a += 2 * M_PI;
  return a;
}

NavigatorOptions Options() {
  NavigatorOptions o;
  o.map.min_m = geo::Vec2(-80, -80);
  o.map.max_m = geo::Vec2(80, 80);
  return o;
}

// True 3-D distance from `p` to the nearest prism of `scene`, m.
double DistanceToScene(const std::vector<Prism>& scene, const geo::Vec3& p) {
  double best = kInf;
  for (const Prism& prism : scene) {
    const geo::Vec2 xy = p.head<2>();
    const double dh = geo::PointInPolygon(prism.footprint, xy)
                          ? 0
                          : geo::DistanceToBoundary(prism.footprint, xy);
    const double dv = std::max(0.0, p.z() - prism.height_m);
    best = std::min(best, std::hypot(dh, dv));
  }
  return best;
}

struct Drone {
  geo::Vec3 position_m = geo::Vec3::Zero();
  geo::Vec3 velocity_mps = geo::Vec3::Zero();
  double yaw_rad = 0;
  double pitch_rad = 0;
};

// One tick of the world's motion model under `sp`.
void Move(const NavSetpoint& sp, Drone* d) {
  geo::Vec3 target = sp.velocity_mps;
  const double h = target.head<2>().norm();
  if (h > kMaxSpeedMps) target.head<2>() *= kMaxSpeedMps / h;
  target.z() = std::clamp(target.z(), -kMaxVerticalMps, kMaxVerticalMps);
  geo::Vec3 dv = target - d->velocity_mps;
  const double max_dv = kAccelMps2 * kTickS;
  if (dv.norm() > max_dv) dv *= max_dv / dv.norm();
  d->velocity_mps += dv;
  d->position_m += d->velocity_mps * kTickS;
  const double step = kYawRate * kTickS;
  d->yaw_rad =
      Wrap(d->yaw_rad + std::clamp(Wrap(sp.yaw_rad - d->yaw_rad), -step, step));
  d->pitch_rad += std::clamp(sp.pitch_rad - d->pitch_rad, -step, step);
}

struct Sample {
  double t_s = 0;
  Drone drone;
  NavSetpoint setpoint;
  NavStatus status = NavStatus::kIdle;
  PlanStatus plan = PlanStatus::kNoPath;
  bool unknown = false;  // the path counts unseen columns free
};

struct Flight {
  explicit Flight(const Drone& start, const NavGoal& g,
                  const NavigatorOptions& o = Options())
      : nav(o), drone(start), goal(g) {}
  Navigator nav;
  Drone drone;
  std::optional<NavGoal> goal;
  std::vector<Sample> trace;
  double arrival_s = kInf;  // first kArrived
  double min_scene_m = kInf;
};

struct RunResult {
  double min_separation_m = kInf;  // between any two drones, 3-D
  double end_s = 0;
};

// Flies every drone with its own navigator and frames of `scene` until all
// have been kArrived for `settle_s`, or `duration_s` has passed.
RunResult Fly(const std::vector<Prism>& scene, std::vector<Flight>* flights,
              double duration_s, double settle_s = 1.0) {
  RunResult r;
  const testing::Camera camera;
  const int ticks = static_cast<int>(std::lround(duration_s / kTickS));
  std::vector<double> arrived_since(flights->size(), kInf);
  for (int k = 0; k < ticks; ++k) {
    const double t = k * kTickS;
    if (k % kTicksPerFrame == 0) {
      for (Flight& f : *flights) {
        f.nav.OnFrame(testing::Render(
            scene, {f.drone.position_m, f.drone.yaw_rad, f.drone.pitch_rad},
            camera, k));
      }
    }
    std::vector<NavPeer> all;
    for (const Flight& f : *flights) {
      all.push_back({f.drone.position_m, f.drone.velocity_mps});
    }
    std::vector<NavSetpoint> setpoints;
    for (size_t i = 0; i < flights->size(); ++i) {
      Flight& f = (*flights)[i];
      std::vector<NavPeer> peers;
      for (size_t j = 0; j < all.size(); ++j) {
        if (j != i) peers.push_back(all[j]);
      }
      setpoints.push_back(f.nav.Step(t, f.drone.position_m,
                                     f.drone.velocity_mps, f.drone.yaw_rad,
                                     f.goal, peers));
    }
    bool all_settled = true;
    for (size_t i = 0; i < flights->size(); ++i) {
      Flight& f = (*flights)[i];
      f.trace.push_back({t, f.drone, setpoints[i], f.nav.status(),
                         f.nav.last_plan(), f.nav.path_through_unknown()});
      if (f.nav.status() == NavStatus::kArrived) {
        f.arrival_s = std::min(f.arrival_s, t);
        arrived_since[i] = std::min(arrived_since[i], t);
      } else {
        arrived_since[i] = kInf;
      }
      all_settled = all_settled && t - arrived_since[i] >= settle_s;
      Move(setpoints[i], &f.drone);
      f.min_scene_m =
          std::min(f.min_scene_m, DistanceToScene(scene, f.drone.position_m));
    }
    for (size_t i = 0; i < flights->size(); ++i) {
      for (size_t j = i + 1; j < flights->size(); ++j) {
        r.min_separation_m = std::min(
            r.min_separation_m,
            ((*flights)[i].drone.position_m - (*flights)[j].drone.position_m)
                .norm());
      }
    }
    r.end_s = t;
    if (all_settled) break;
  }
  return r;
}

Drone At(const geo::Vec3& p, double yaw_rad = 0) {
  Drone d;
  d.position_m = p;
  d.yaw_rad = yaw_rad;
  return d;
}

NavGoal Hold(const geo::Vec3& p, double yaw_rad = 0, double pitch_rad = 0) {
  NavGoal g;
  g.position_m = p;
  g.yaw_rad = yaw_rad;
  g.pitch_rad = pitch_rad;
  g.hold = true;
  return g;
}

NavGoal PassThrough(const geo::Vec3& p) {
  NavGoal g;
  g.position_m = p;
  g.hold = false;
  return g;
}

// First time the status was `s`, or +inf.
double FirstStatus(const Flight& f, NavStatus s) {
  for (const Sample& x : f.trace) {
    if (x.status == s) return x.t_s;
  }
  return kInf;
}

int CountStatus(const Flight& f, NavStatus s) {
  int n = 0;
  for (const Sample& x : f.trace) n += x.status == s;
  return n;
}

// Horizontal path length flown, m.
double Flown(const Flight& f) {
  double len = 0;
  for (size_t i = 1; i < f.trace.size(); ++i) {
    len += (f.trace[i].drone.position_m - f.trace[i - 1].drone.position_m)
               .head<2>()
               .norm();
  }
  return len;
}

// First time the drone was farther than `m` from where it started.
double Departure(const Flight& f, double m = 0.5) {
  const geo::Vec3 p0 = f.trace.front().drone.position_m;
  for (const Sample& x : f.trace) {
    if ((x.drone.position_m - p0).norm() > m) return x.t_s;
  }
  return kInf;
}

std::string Report(const Flight& f) {
  char buf[256];
  std::snprintf(buf, sizeof(buf),
                "arrived %.2f s, departed %.2f s, flown %.1f m, min distance "
                "to scene %.2f m, plans %lld, looking %.2f s, status %s",
                f.arrival_s, Departure(f), Flown(f), f.min_scene_m,
                static_cast<long long>(f.nav.plans()),
                CountStatus(f, NavStatus::kLooking) * kTickS,
                std::string(NavStatusName(f.nav.status())).c_str());
  return buf;
}

TEST(NavigatorTest, AroundABuildingToAViewpointBehindIt) {
  // 6 m from the far (east) wall, facing it.
  std::vector<Flight> flights;
  flights.emplace_back(At({-25, 0.5, 6}), Hold({16.3, 0.5, 6}, M_PI));
  Fly({kBlock}, &flights, 120);
  const Flight& f = flights[0];
  std::printf("[ around a building ] %s\n", Report(f).c_str());
  EXPECT_LT(f.arrival_s, 120);
  EXPECT_EQ(f.nav.status(), NavStatus::kArrived);
  EXPECT_GE(f.min_scene_m, kViolationM);
  const Drone& end = f.trace.back().drone;
  EXPECT_LT((end.position_m - geo::Vec3(16.3, 0.5, 6)).norm(), 0.5);
  EXPECT_LT(std::abs(Wrap(end.yaw_rad - M_PI)), 0.1);
}

// Prints the trace every half second (for looking into a failure).
void Dump(const Flight& f) {
  if (std::getenv("NAV_TRACE") == nullptr) return;
  for (size_t i = 0; i < f.trace.size(); i += 10) {
    const Sample& x = f.trace[i];
    std::printf(
        "  t %5.2f p (%6.2f %6.2f %5.2f) v (%5.2f %5.2f %5.2f) yaw %5.2f "
        "pitch %5.2f sp (%5.2f %5.2f %5.2f) %s plan %s%s\n",
        x.t_s, x.drone.position_m.x(), x.drone.position_m.y(),
        x.drone.position_m.z(), x.drone.velocity_mps.x(),
        x.drone.velocity_mps.y(), x.drone.velocity_mps.z(), x.drone.yaw_rad,
        x.drone.pitch_rad, x.setpoint.velocity_mps.x(),
        x.setpoint.velocity_mps.y(), x.setpoint.velocity_mps.z(),
        std::string(NavStatusName(x.status)).c_str(),
        std::string(PlanStatusName(x.plan)).c_str(),
        x.unknown ? " unseen" : "");
  }
}

void DumpAll(const std::vector<Flight>& flights) {
  if (std::getenv("NAV_TRACE") == nullptr) return;
  for (size_t i = 0; i < flights[0].trace.size(); i += 10) {
    std::printf("  t %5.2f", flights[0].trace[i].t_s);
    for (const Flight& f : flights) {
      if (i >= f.trace.size()) continue;
      const Sample& x = f.trace[i];
      std::printf(" | (%6.2f %6.2f) v (%5.2f %5.2f) sp (%5.2f %5.2f) %.3s",
                  x.drone.position_m.x(), x.drone.position_m.y(),
                  x.drone.velocity_mps.x(), x.drone.velocity_mps.y(),
                  x.setpoint.velocity_mps.x(), x.setpoint.velocity_mps.y(),
                  std::string(NavStatusName(x.status)).c_str());
    }
    std::printf("\n");
  }
}

TEST(NavigatorTest, ExplorerFliesStraightIntoWhatItSees) {
  // A pass-through goal 100 m ahead in open space.
  std::vector<Flight> flights;
  flights.emplace_back(At({-50, 0.5, 6}), PassThrough({50, 0.5, 6}));
  Fly({}, &flights, 60, 0);
  const Flight& f = flights[0];
  Dump(f);
  const double departed = Departure(f);
  const double avg = (f.trace.front().drone.position_m.head<2>() -
                      flights[0].goal->position_m.head<2>())
                         .norm() -
                     Options().pass_radius_m;
  // Least speed once at cruise, up to the goal: no stop-and-go.
  double cruise_from = kInf, least = kInf;
  for (const Sample& x : f.trace) {
    const double v = x.drone.velocity_mps.head<2>().norm();
    if (x.t_s >= f.arrival_s) break;
    if (cruise_from == kInf && v >= 4.5) cruise_from = x.t_s;
    if (cruise_from < kInf) least = std::min(least, v);
  }
  const double speed = avg / (f.arrival_s - departed);
  std::printf(
      "[ explorer ] %s; average speed from departure %.2f m/s (%.2f m/s "
      "from t = 0), least speed once at cruise %.2f m/s\n",
      Report(f).c_str(), speed, avg / f.arrival_s, least);
  EXPECT_LT(f.arrival_s, 30);
  EXPECT_GE(speed, 4.0);
  EXPECT_GE(least, 4.0);
}

TEST(NavigatorTest, TurnsToLookBeforeFlyingTowardsUnseenSpace) {
  // The goal is behind the drone, in space it has not seen.
  std::vector<Flight> flights;
  flights.emplace_back(At({0, 0.5, 6}, 0), Hold({-40, 0.5, 6}, M_PI));
  Fly({}, &flights, 60);
  const Flight& f = flights[0];
  Dump(f);
  const NavigatorOptions o = Options();
  // Whether it looked before it moved towards the goal, and where it faced
  // when it first moved that way at 1 m/s.
  double looked = kInf, moved = kInf, yaw_then = 0;
  int unseen = 0;  // ticks whose stopping distance left the seen space
  HeightMap map(o.map);
  for (const Sample& x : f.trace) {
    if (x.status == NavStatus::kLooking) looked = std::min(looked, x.t_s);
    if (moved == kInf && x.drone.velocity_mps.x() < -1) {
      moved = x.t_s;
      yaw_then = x.drone.yaw_rad;
    }
  }
  // Replays the frames to check that, at every tick, the drone could stop
  // within the space its map held clear (frames are only ever added).
  {
    Navigator replay(o);
    const testing::Camera camera;
    for (size_t k = 0; k < f.trace.size(); ++k) {
      const Sample& x = f.trace[k];
      if (k % kTicksPerFrame == 0) {
        replay.OnFrame(testing::Render(
            {}, {x.drone.position_m, x.drone.yaw_rad, x.drone.pitch_rad},
            camera, static_cast<int64_t>(k)));
      }
      const geo::Vec2 v = x.drone.velocity_mps.head<2>();
      const double speed = v.norm();
      if (speed < 0.3) continue;
      const geo::Vec3 p = x.drone.position_m;
      geo::Vec3 stop = p;
      stop.head<2>() += v / speed * (speed * speed / (2 * kAccelMps2));
      unseen += !SegmentClear(replay.map(), p, stop, p, o.planner);
    }
  }
  std::printf(
      "[ goal behind ] %s; first looking %.2f s, first moving towards the "
      "goal %.2f s facing %.2f rad; ticks stopping outside seen space %d\n",
      Report(f).c_str(), looked, moved, yaw_then, unseen);
  EXPECT_LT(looked, moved);
  EXPECT_LT(std::abs(Wrap(yaw_then - M_PI)), 0.5);
  EXPECT_EQ(unseen, 0);
  EXPECT_LT(f.arrival_s, 60);
}

// Four walls 12 m tall around a 36 m yard, seen from above.
std::vector<Prism> Courtyard() {
  return {Box(-19.7, -19.7, 20.3, -17.7, 12), Box(-19.7, 18.3, 20.3, 20.3, 12),
          Box(-19.7, -17.7, -17.7, 18.3, 12), Box(18.3, -17.7, 20.3, 18.3, 12)};
}

// `nav` after surveying [min, max] looking straight down from 20 m.
void Survey(const std::vector<Prism>& scene, Navigator* nav,
            const geo::Vec2& min_m = geo::Vec2(-55, -55),
            const geo::Vec2& max_m = geo::Vec2(55, 55)) {
  testing::Camera camera;
  camera.stride_px = 2;
  for (const MapFrame& f : testing::Survey(scene, min_m, max_m, 20, camera)) {
    nav->OnFrame(f);
  }
}

TEST(NavigatorTest, NoPathIntoAClosedCourtyardHovers) {
  std::vector<Flight> flights;
  flights.emplace_back(At({-35, 0.5, 6}), Hold({0.5, 0.5, 6}));
  Survey(Courtyard(), &flights[0].nav);
  Fly(Courtyard(), &flights, 20);
  const Flight& f = flights[0];
  Dump(f);
  double moved = 0;
  for (const Sample& x : f.trace) {
    moved =
        std::max(moved, (x.drone.position_m - geo::Vec3(-35, 0.5, 6)).norm());
  }
  std::printf("[ courtyard ] %s; moved %.3f m, no path from %.2f s\n",
              Report(f).c_str(), moved, FirstStatus(f, NavStatus::kNoPath));
  EXPECT_EQ(f.nav.status(), NavStatus::kNoPath);
  EXPECT_EQ(f.nav.last_plan(), PlanStatus::kNoPath);
  EXPECT_LT(FirstStatus(f, NavStatus::kNoPath), 0.5);
  EXPECT_LT(moved, 1.0);
  EXPECT_TRUE(f.nav.path().empty());
}

TEST(NavigatorTest, GoalInsideABuildingIsBlocked) {
  {
    // 1.5 m inside the face the drone looks at.
    std::vector<Flight> flights;
    flights.emplace_back(At({-30, 0.5, 6}), Hold({-8.2, 0.5, 6}));
    Fly({kBlock}, &flights, 15);
    const Flight& f = flights[0];
    double moved = 0;
    for (const Sample& x : f.trace) {
      moved =
          std::max(moved, (x.drone.position_m - geo::Vec3(-30, 0.5, 6)).norm());
    }
    std::printf(
        "[ goal inside, near face ] %s; moved %.3f m, blocked from %.2f s\n",
        Report(f).c_str(), moved, FirstStatus(f, NavStatus::kGoalBlocked));
    EXPECT_EQ(f.nav.status(), NavStatus::kGoalBlocked);
    EXPECT_LT(moved, 1.0);
  }
  {
    // Its middle, the roof seen from above.
    std::vector<Flight> flights;
    flights.emplace_back(At({-30, 0.5, 6}), Hold({0.3, 0.3, 6}));
    Survey({kBlock}, &flights[0].nav);
    Fly({kBlock}, &flights, 15);
    const Flight& f = flights[0];
    std::printf("[ goal inside, middle ] %s; blocked from %.2f s\n",
                Report(f).c_str(), FirstStatus(f, NavStatus::kGoalBlocked));
    EXPECT_EQ(f.nav.status(), NavStatus::kGoalBlocked);
    EXPECT_EQ(f.nav.last_plan(), PlanStatus::kGoalBlocked);
    EXPECT_LT(FirstStatus(f, NavStatus::kGoalBlocked), 0.5);
    EXPECT_LT(Flown(f), 1.0);
  }
}

TEST(NavigatorTest, PassesAThinPoleAtAClearance) {
  const std::vector<Prism> scene = {Box(24.7, 0.2, 25.3, 0.8, 20)};
  std::vector<Flight> flights;
  flights.emplace_back(At({0, 0.5, 6}), Hold({50, 0.5, 6}));
  Fly(scene, &flights, 60);
  const Flight& f = flights[0];
  Dump(f);
  std::printf("[ thin pole ] %s\n", Report(f).c_str());
  EXPECT_LT(f.arrival_s, 60);
  EXPECT_GE(f.min_scene_m, kViolationM);
}

TEST(NavigatorTest, ThroughAnEightMetreGapButNotAFiveMetreOne) {
  {
    // Faces at x = -3.7 and 4.3: 8 m apart, 4 m each side of x = 0.5.
    const std::vector<Prism> scene = {Box(-20, -10, -3.7, 10, 15),
                                      Box(4.3, -10, 20, 10, 15)};
    std::vector<Flight> flights;
    flights.emplace_back(At({0.5, -25, 6}, M_PI / 2),
                         Hold({0.5, 25, 6}, M_PI / 2));
    Fly(scene, &flights, 60);
    const Flight& f = flights[0];
    Dump(f);
    double off = 0;  // from the gap's centre line, inside it
    for (const Sample& x : f.trace) {
      const geo::Vec3& p = x.drone.position_m;
      if (std::abs(p.y()) < 10) off = std::max(off, std::abs(p.x() - 0.5));
    }
    std::printf("[ 8 m gap ] %s; widest off the centre line %.3f m\n",
                Report(f).c_str(), off);
    EXPECT_LT(f.arrival_s, 60);
    EXPECT_LT(Flown(f), 55);  // straight through
    EXPECT_GE(f.min_scene_m, kViolationM);
  }
  {
    // Faces at x = -2.2 and 2.8: 5 m apart.
    const std::vector<Prism> scene = {Box(-20, -10, -2.2, 10, 15),
                                      Box(2.8, -10, 20, 10, 15)};
    std::vector<Flight> flights;
    flights.emplace_back(At({0.5, -25, 6}, M_PI / 2),
                         Hold({0.5, 25, 6}, M_PI / 2));
    Fly(scene, &flights, 150);
    const Flight& f = flights[0];
    Dump(f);
    bool in_gap = false;
    for (const Sample& x : f.trace) {
      const geo::Vec3& p = x.drone.position_m;
      in_gap = in_gap ||
               (p.x() > -2.2 && p.x() < 2.8 && p.y() > -10.5 && p.y() < 10.5);
    }
    std::printf("[ 5 m gap ] %s; entered the gap %d\n", Report(f).c_str(),
                in_gap);
    EXPECT_FALSE(in_gap);
    EXPECT_GE(f.min_scene_m, kViolationM);
    EXPECT_LT(f.arrival_s, 150);  // around the pair
    EXPECT_GT(Flown(f), 60);
  }
}

TEST(NavigatorTest, HeadOnAndConvergingDronesKeepApart) {
  {
    std::vector<Flight> flights;
    flights.emplace_back(At({-20, 0.5, 6}, 0), Hold({20, 0.5, 6}, 0));
    flights.emplace_back(At({20, 0.5, 6}, M_PI), Hold({-20, 0.5, 6}, M_PI));
    const RunResult r = Fly({}, &flights, 90);
    Dump(flights[0]);
    std::printf("[ head-on ] min separation %.2f m\n", r.min_separation_m);
    for (const Flight& f : flights) {
      std::printf("  %s\n", Report(f).c_str());
      EXPECT_LT(f.arrival_s, 90);
    }
    EXPECT_GE(r.min_separation_m, kViolationM);
  }
  {
    // Viewpoints on a 4 m square, each drone coming in along a diagonal.
    std::vector<Flight> flights;
    for (int k = 0; k < 4; ++k) {
      const double a = M_PI / 4 + k * M_PI / 2;
      const geo::Vec2 d(std::cos(a), std::sin(a));
      flights.emplace_back(
          At({25 * d.x(), 25 * d.y(), 6}, a + M_PI),
          Hold({2 * std::sqrt(2) * d.x(), 2 * std::sqrt(2) * d.y(), 6},
               a + M_PI));
    }
    const RunResult r = Fly({}, &flights, 90);
    DumpAll(flights);
    std::printf("[ four converging ] min separation %.2f m\n",
                r.min_separation_m);
    for (const Flight& f : flights) {
      std::printf("  %s\n", Report(f).c_str());
      EXPECT_LT(f.arrival_s, 90);
    }
    EXPECT_GE(r.min_separation_m, kViolationM);
  }
}

TEST(NavigatorTest, FourCrossingToTheOppositeViewpointsKeepApart) {
  // As above, but each drone's viewpoint is across the square: all four
  // cross its middle.
  std::vector<Flight> flights;
  for (int k = 0; k < 4; ++k) {
    const double a = M_PI / 4 + k * M_PI / 2;
    const geo::Vec2 d(std::cos(a), std::sin(a));
    flights.emplace_back(
        At({25 * d.x(), 25 * d.y(), 6}, a + M_PI),
        Hold({-2 * std::sqrt(2) * d.x(), -2 * std::sqrt(2) * d.y(), 6},
             a + M_PI));
  }
  const RunResult r = Fly({}, &flights, 120);
  DumpAll(flights);
  std::printf("[ four crossing ] min separation %.2f m\n", r.min_separation_m);
  for (const Flight& f : flights) {
    std::printf("  %s\n", Report(f).c_str());
    EXPECT_LT(f.arrival_s, 120);
  }
  EXPECT_GE(r.min_separation_m, kViolationM);
}

TEST(NavigatorTest, FourCrossingFromUnevenStartsAllArrive) {
  // Starts off the diagonals and at different ranges: ORCA pushes some
  // drones beside the end of their last leg, from where they must still
  // fly in.
  std::vector<Flight> flights;
  for (int k = 0; k < 4; ++k) {
    const double a = M_PI / 4 + k * M_PI / 2 + 0.1 * (k + 1);
    const geo::Vec2 d(std::cos(a), std::sin(a));
    const double b = M_PI / 4 + k * M_PI / 2;
    const geo::Vec2 e(std::cos(b), std::sin(b));
    flights.emplace_back(
        At({22 * d.x(), 22 * d.y(), 6}, a + M_PI),
        Hold({-2 * std::sqrt(2) * e.x(), -2 * std::sqrt(2) * e.y(), 6},
             a + M_PI));
  }
  const RunResult r = Fly({}, &flights, 120);
  DumpAll(flights);
  std::printf("[ four crossing, uneven ] min separation %.2f m\n",
              r.min_separation_m);
  for (const Flight& f : flights) {
    std::printf("  %s\n", Report(f).c_str());
    EXPECT_LT(f.arrival_s, 120);
  }
  EXPECT_GE(r.min_separation_m, kViolationM);
}

TEST(NavigatorTest, EightLeavingAGroundStationThroughEachOtherDisperse) {
  // Eight drones 4 m apart just after take-off, each leaving on its own
  // heading: most of the ways out run through a neighbour (the middle one
  // and its eastern neighbour want each other's place).
  const std::vector<std::pair<geo::Vec2, geo::Vec2>> ways = {
      {{-4, -4}, {25.2, -10.7}}, {{0, -4}, {4.2, -33.7}},
      {{4, -4}, {-5.2, 24.6}},   {{-4, 0}, {23.8, -11.2}},
      {{0, 0}, {29.8, 3.2}},     {{4, 0}, {-24.7, 8.6}},
      {{-4, 4}, {-16.9, 31.1}},  {{0, 4}, {-30.0, 2.3}}};
  std::vector<Flight> flights;
  for (const auto& [from, to] : ways) {
    const geo::Vec2 d = to - from;
    flights.emplace_back(At({from.x(), from.y(), 6}, std::atan2(d.y(), d.x())),
                         PassThrough({to.x(), to.y(), 6}));
  }
  const RunResult r = Fly({}, &flights, 40);
  std::printf("[ ground station ] min separation %.2f m\n", r.min_separation_m);
  for (const Flight& f : flights) {
    std::printf("  %s\n", Report(f).c_str());
    EXPECT_LT(Departure(f, 10), 20) << Report(f);
  }
  EXPECT_GE(r.min_separation_m, kViolationM);
}

TEST(NavigatorTest, TurnsSlowlyWhereAWallIsOnTheOutsideOfTheTurn) {
  // Through the 10 m gap between two blocks, then left along the second
  // one's west face: the turn's overshoot would be towards the face.
  const std::vector<Prism> scene = {kBlock, Box(20.3, -30.3, 30.3, 5.3, 18)};
  std::vector<Flight> flights;
  flights.emplace_back(At({-25, -22.1, 6}, 2.2), Hold({40, -1.1, 6}));
  Fly(scene, &flights, 90);
  const Flight& f = flights[0];
  Dump(f);
  std::printf("[ turn along a wall ] %s\n", Report(f).c_str());
  EXPECT_LT(f.arrival_s, 90);
  // The clearance less a small overshoot (0.3 x corner_deviation_m).
  EXPECT_GE(f.min_scene_m, 3.5);
}

TEST(NavigatorTest, LooksDownBeforeDescendingToALowViewpoint) {
  // 6 m from the west face at 2.5 m, facing it.
  const geo::Vec3 goal(-15.7, 0.5, 2.5);
  std::vector<Flight> flights;
  flights.emplace_back(At({-40, 0.5, 6}), Hold(goal, 0, 0));
  Fly({kBlock}, &flights, 60);
  const Flight& f = flights[0];
  Dump(f);
  // The descent starts where the drone first goes 0.3 m below 6 m; the
  // camera's lowest pitch in the 3 s before.
  double descent = kInf, lowest_pitch = kInf;
  for (const Sample& x : f.trace) {
    if (x.drone.position_m.z() < 5.7) {
      descent = x.t_s;
      break;
    }
  }
  for (const Sample& x : f.trace) {
    if (x.t_s < descent && x.t_s >= descent - 3) {
      lowest_pitch = std::min(lowest_pitch, x.drone.pitch_rad);
    }
  }
  std::printf(
      "[ low viewpoint ] %s; descent from %.2f s, lowest camera pitch in "
      "the 3 s before %.2f rad\n",
      Report(f).c_str(), descent, lowest_pitch);
  EXPECT_LT(f.arrival_s, 60);
  EXPECT_LT(lowest_pitch, -0.5);
  EXPECT_GE(f.min_scene_m, kViolationM);
  EXPECT_LT((f.trace.back().drone.position_m - goal).norm(), 0.5);
}

TEST(NavigatorTest, ClimbsFirstToAGoalAboveARoof) {
  const geo::Vec3 goal(0.5, 0.5, 20);
  std::vector<Flight> flights;
  flights.emplace_back(At({-30, 0.5, 6}), Hold(goal));
  Fly({kBlock}, &flights, 60);
  const Flight& f = flights[0];
  Dump(f);
  double drift_low = 0;  // horizontal motion below 19.5 m
  for (const Sample& x : f.trace) {
    if (x.drone.position_m.z() < 19.5) {
      drift_low =
          std::max(drift_low,
                   (x.drone.position_m.head<2>() - geo::Vec2(-30, 0.5)).norm());
    }
  }
  std::printf("[ above a roof ] %s; horizontal motion below 19.5 m %.3f m\n",
              Report(f).c_str(), drift_low);
  EXPECT_LT(f.arrival_s, 60);
  EXPECT_LT(drift_low, 1.0);
  EXPECT_GE(f.min_scene_m, kViolationM);
}

TEST(NavigatorTest, BacksOffFromAWallItStartsTooNear) {
  // 2 m from the west face, the block seen from above.
  const geo::Vec3 start(-11.7, 0.5, 6);
  std::vector<Flight> flights;
  flights.emplace_back(At(start, M_PI), Hold({-30, 0.5, 6}, M_PI));
  Survey({kBlock}, &flights[0].nav);
  Fly({kBlock}, &flights, 40);
  const Flight& f = flights[0];
  Dump(f);
  std::printf("[ backing off ] %s; backing off %.2f s\n", Report(f).c_str(),
              CountStatus(f, NavStatus::kBackingOff) * kTickS);
  EXPECT_EQ(f.trace.front().status, NavStatus::kBackingOff);
  EXPECT_LT(f.arrival_s, 40);
  // It never came nearer to the wall than it started.
  EXPECT_GE(f.min_scene_m, 2.0 - 1e-6);
}

TEST(NavigatorTest, BacksOffFromAWallWhileAPeerIsAvoided) {
  // As above, with a peer hovering 8 m west, in the way out: avoiding it
  // alters the back-off's velocity, which must still be flown (within the
  // clearance the drone keeps), not stopped for starting inside the
  // clearance.
  const geo::Vec3 start(-11.7, 0.5, 6);
  std::vector<Flight> flights;
  flights.emplace_back(At(start, M_PI), Hold({-11.7, -20, 6}, M_PI));
  flights.emplace_back(At({-19.7, 1.5, 6}, M_PI), Hold({-19.7, 1.5, 6}, M_PI));
  Survey({kBlock}, &flights[0].nav);
  Survey({kBlock}, &flights[1].nav);
  Fly({kBlock}, &flights, 40);
  const Flight& f = flights[0];
  Dump(f);
  const double backing_s = CountStatus(f, NavStatus::kBackingOff) * kTickS;
  std::printf("[ backing off, peer ] %s; backing off %.2f s\n",
              Report(f).c_str(), backing_s);
  EXPECT_EQ(f.trace.front().status, NavStatus::kBackingOff);
  EXPECT_LT(backing_s, 10);
  EXPECT_LT(f.arrival_s, 40);
  EXPECT_GE(f.min_scene_m, 2.0 - 1e-6);
}

TEST(NavigatorTest, GoesRoundAPeerHoldingTheViewpointBesideItsOwn) {
  // A teammate holds the viewpoint 4 m short of this drone's own; a wall
  // 8 m west of it leaves no room to pass between (3.5 m from each): the
  // drone, held behind the peer by ORCA, goes round it on the open side.
  const std::vector<Prism> scene = {testing::Box(15, 10, 30, 22, 12)};
  std::vector<Flight> flights;
  flights.emplace_back(At({34, 0, 6}, M_PI / 2), Hold({38, 18, 6}, M_PI));
  flights.emplace_back(At({38, 14, 6}, M_PI), Hold({38, 14, 6}, M_PI));
  const RunResult r = Fly(scene, &flights, 120);
  DumpAll(flights);
  std::printf("[ round a holder ] min separation %.2f m\n", r.min_separation_m);
  for (const Flight& f : flights) {
    std::printf("  %s\n", Report(f).c_str());
    EXPECT_LT(f.arrival_s, 120);
    EXPECT_GE(f.min_scene_m, kViolationM);
  }
  EXPECT_GE(r.min_separation_m, kViolationM);
}

TEST(NavigatorTest, PlansRoundAStillPeerInTheWay) {
  // A peer hovering on the straight way, far from both ends: the plan goes
  // round it instead of leaving ORCA to push past.
  Navigator nav(Options());
  for (const MapFrame& f :
       testing::Survey({}, geo::Vec2(-40, -40), geo::Vec2(40, 40), 30)) {
    nav.OnFrame(f);
  }
  const std::vector<NavPeer> peers = {{geo::Vec3(0, 0, 6), geo::Vec3::Zero()}};
  nav.Step(0, {-20, 0, 6}, geo::Vec3::Zero(), 0, Hold({20, 0, 6}), peers);
  ASSERT_GE(nav.path().size(), 3u);
  double nearest = kInf;
  for (size_t i = 0; i + 1 < nav.path().size(); ++i) {
    const geo::Vec2 a = nav.path()[i].head<2>(),
                    b = nav.path()[i + 1].head<2>();
    const geo::Vec2 ab = b - a;
    const double t =
        std::clamp(-a.dot(ab) / std::max(ab.squaredNorm(), 1e-9), 0.0, 1.0);
    nearest = std::min(nearest, (a + t * ab).norm());
  }
  EXPECT_GE(nearest, Options().planner.clearance_m);
  // The map itself is left as it was: nothing stands there.
  EXPECT_TRUE(nav.ViewpointFits({0, 0, 6}));
}

TEST(NavigatorTest, SteerKeepsAManoeuvreOffSeenWallsAndPeers) {
  Navigator nav(Options());
  const std::vector<Prism> scene = {testing::Box(8, -20, 12, 20, 15),
                                    testing::Box(-30, -30, -22, -22, 4)};
  for (const MapFrame& f :
       testing::Survey(scene, geo::Vec2(-40, -40), geo::Vec2(40, 40), 30)) {
    nav.OnFrame(f);
  }
  const geo::Vec3 p(3.5, 0, 6);  // 4.5 m from the wall
  NavSetpoint sp = nav.Steer(0, p, geo::Vec3::Zero(), {2, 0, 0}, 0, 0, {});
  EXPECT_EQ(nav.status(), NavStatus::kSteering);
  EXPECT_LT(sp.velocity_mps.x(), 2);  // would stop within the clearance
  EXPECT_NEAR(
      nav.Steer(0, p, geo::Vec3::Zero(), {0, 2, 0}, 0, 0, {}).velocity_mps.y(),
      2, 1e-6);  // along the wall
  EXPECT_NEAR(
      nav.Steer(0, p, geo::Vec3::Zero(), {-2, 0, 0}, 0, 0, {}).velocity_mps.x(),
      -2, 1e-6);  // away from it
  // Unseen space does not hold it back (a fresh map).
  Navigator fresh(Options());
  EXPECT_NEAR(fresh.Steer(0, p, geo::Vec3::Zero(), {2, 0, 0}, 0, 0, {})
                  .velocity_mps.x(),
              2, 1e-6);
  // A descent onto a seen roof stops above it; beside it, it goes on.
  EXPECT_EQ(nav.Steer(0, {-26, -26, 8}, geo::Vec3::Zero(), {0, 0, -1}, 0, 0, {})
                .velocity_mps.z(),
            0);
  EXPECT_EQ(nav.Steer(0, {-10, -26, 8}, geo::Vec3::Zero(), {0, 0, -1}, 0, 0, {})
                .velocity_mps.z(),
            -1);
  // ORCA parts it from a peer it overlaps, and the goal is dropped.
  sp = nav.Steer(0, {0, 0, 6}, geo::Vec3::Zero(), {2, 0, 0}, 0, 0,
                 {{geo::Vec3(2.5, 0, 6), geo::Vec3::Zero()}});
  EXPECT_LT(sp.velocity_mps.x(), 0);
  EXPECT_TRUE(nav.path().empty());
}

TEST(NavigatorTest, ViewpointFitsOnlyWhereEverythingAroundIsSeen) {
  Navigator nav(Options());
  EXPECT_FALSE(nav.ViewpointFits({-15.7, 0.5, 6}));  // nothing seen yet
  Survey({kBlock}, &nav);
  EXPECT_TRUE(nav.ViewpointFits({-15.7, 0.5, 6}));   // 6 m from a face
  EXPECT_FALSE(nav.ViewpointFits({-11.7, 0.5, 6}));  // 2 m from it
  EXPECT_FALSE(nav.ViewpointFits({0.3, 0.3, 6}));    // inside
  EXPECT_FALSE(nav.ViewpointFits({70, 70, 6}));      // not surveyed
  // Above the roof: looking straight down, rays cross the roof for a few
  // metres only, so its columns are hit but not bounded; oblique views from
  // around the block bound them.
  EXPECT_FALSE(nav.ViewpointFits({0.3, 0.3, 20}));
  for (int k = 0; k < 8; ++k) {
    const double a = k * M_PI / 4;
    const geo::Vec3 eye(0.3 + 18 * std::cos(a), 0.3 + 18 * std::sin(a), 24);
    nav.OnFrame(testing::LookAt({kBlock}, eye, {0.3, 0.3, 15}));
  }
  EXPECT_TRUE(nav.ViewpointFits({0.3, 0.3, 20}));
  EXPECT_FALSE(nav.ViewpointFits({0.3, 0.3, 17}));  // 2 m above it
}

TEST(NavigatorTest, IdleWithoutAGoalAndTheSameFlightTwice) {
  auto run = [] {
    std::vector<Flight> flights;
    flights.emplace_back(At({-25, 0.5, 6}), Hold({16.3, 0.5, 6}, M_PI));
    Fly({kBlock}, &flights, 120);
    return std::move(flights[0]);
  };
  Flight a = run();
  const Flight b = run();
  ASSERT_EQ(a.trace.size(), b.trace.size());
  for (size_t i = 0; i < a.trace.size(); ++i) {
    ASSERT_EQ(a.trace[i].drone.position_m, b.trace[i].drone.position_m) << i;
    ASSERT_EQ(a.trace[i].setpoint.yaw_rad, b.trace[i].setpoint.yaw_rad) << i;
    ASSERT_EQ(a.trace[i].status, b.trace[i].status) << i;
  }
  EXPECT_EQ(a.nav.plans(), b.nav.plans());
  // Without a goal the drone hovers.
  const geo::Vec3 p = a.drone.position_m;
  const NavSetpoint sp =
      a.nav.Step(200, p, geo::Vec3::Zero(), a.drone.yaw_rad, std::nullopt, {});
  EXPECT_EQ(a.nav.status(), NavStatus::kIdle);
  EXPECT_EQ(sp.velocity_mps, geo::Vec3::Zero());
  EXPECT_TRUE(a.nav.path().empty());
}

TEST(NavigatorTest, OptionsValidateNamesTheFieldAndValue) {
  EXPECT_TRUE(NavigatorOptions{}.Validate().ok());
  auto message = [](const NavigatorOptions& o) {
    return std::string(o.Validate().message());
  };
  NavigatorOptions o;
  o.cruise_speed_mps = -1;
  EXPECT_EQ(o.Validate().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(message(o), "cruise_speed_mps must be finite and > 0, got -1");
  o = NavigatorOptions{};
  o.replan_period_s = 0;
  EXPECT_EQ(message(o), "replan_period_s must be finite and > 0, got 0");
  o = NavigatorOptions{};
  o.arrive_tolerance_m = std::nan("");
  EXPECT_NE(message(o).find("arrive_tolerance_m"), std::string::npos);
  o = NavigatorOptions{};
  o.brake_accel_mps2 = 5;
  EXPECT_EQ(message(o),
            "brake_accel_mps2 must be <= max_accel_mps2 = 4, got 5");
  o = NavigatorOptions{};
  o.look_pitch_rad = 2;
  EXPECT_EQ(message(o),
            "look_pitch_rad must be finite and in [-pi/2, pi/2], got 2");
  o = NavigatorOptions{};
  o.map.cell_m = 0;
  EXPECT_EQ(message(o), "map.cell_m must be > 0, got 0");
  o = NavigatorOptions{};
  o.planner.clearance_m = -2;
  EXPECT_EQ(message(o), "planner.clearance_m must be finite and > 0, got -2");
  o = NavigatorOptions{};
  o.orca.radius_m = 0;
  EXPECT_NE(message(o).find("orca.radius_m"), std::string::npos);

  EXPECT_EQ(NavStatusName(NavStatus::kIdle), "idle");
  EXPECT_EQ(NavStatusName(NavStatus::kEnRoute), "en_route");
  EXPECT_EQ(NavStatusName(NavStatus::kArrived), "arrived");
  EXPECT_EQ(NavStatusName(NavStatus::kLooking), "looking");
  EXPECT_EQ(NavStatusName(NavStatus::kNoPath), "no_path");
  EXPECT_EQ(NavStatusName(NavStatus::kGoalBlocked), "goal_blocked");
  EXPECT_EQ(NavStatusName(NavStatus::kBackingOff), "backing_off");
}

}  // namespace
}  // namespace simcov::agent::nav
