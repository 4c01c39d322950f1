#include "agents/core/motion.h"

#include <gtest/gtest.h>

#include <cmath>

#include "agents/core/nav/testing/synthetic_frames.h"

namespace simcov::agent {
namespace {

using nav::testing::Prism;

Config Base() {
  Config c;
  c.id = 1;
  c.area_min_m = geo::Vec2(-100, -100);
  c.area_max_m = geo::Vec2(100, 100);
  return c;
}

struct Fixture {
  explicit Fixture(const Config& c = Base()) : ctx(c), motion(ctx) {
    ctx.tick = 100;
    ctx.self.position_m = geo::Vec3(0, 0, 6);
  }
  // Frames looking down over the square around the origin of half-edge
  // `half_m`: everything in it is seen.
  void Survey(const std::vector<Prism>& scene, double half_m) {
    for (const nav::MapFrame& f :
         nav::testing::Survey(scene, geo::Vec2(-half_m, -half_m),
                              geo::Vec2(half_m, half_m), 30)) {
      motion.OnFrame(f);
    }
  }
  // A point mass that follows `sp` for one tick.
  void Follow(const MotionSetpoint& sp) {
    ctx.self.velocity_mps = sp.velocity_mps;
    ctx.self.position_m += sp.velocity_mps * ctx.config.tick_s;
    ctx.self.yaw_rad = sp.yaw_rad;
    ctx.tick += 1;
  }
  AgentContext ctx;
  Motion motion;
};

TEST(MotionTest, FliesTowardsAClearGoalOnWhatItsMapShows) {
  Fixture f;
  f.Survey({}, 60);
  MotionSetpoint sp;
  for (int i = 0; i < 40; ++i) {  // the yaw turns, then it flies
    sp = f.motion.GoTo({.position_m = geo::Vec3(40, 30, 6), .yaw_rad = 1.0});
    f.ctx.self.yaw_rad = sp.yaw_rad;
    f.ctx.tick += 1;
  }
  EXPECT_EQ(sp.mode, MotionSetpoint::Mode::kVelocity);
  EXPECT_EQ(f.motion.status(), nav::NavStatus::kEnRoute);
  EXPECT_GT(sp.velocity_mps.head<2>().dot(geo::Vec2(0.8, 0.6)), 0.5);
  EXPECT_EQ(f.motion.target(), geo::Vec3(40, 30, 6));
}

TEST(MotionTest, AGoalInsideASeenBuildingIsUnreachable) {
  Fixture f;
  const std::vector<Prism> scene = {nav::testing::Box(15, -10, 25, 10, 12)};
  f.Survey(scene, 60);
  const geo::Vec3 inside(20, 0, 6);
  EXPECT_TRUE(f.motion.SeenBlocks(inside));
  EXPECT_FALSE(f.motion.ViewpointFits(inside));
  f.motion.GoTo({.position_m = inside, .hold = true});
  EXPECT_TRUE(f.motion.Unreachable());
  EXPECT_EQ(f.motion.status(), nav::NavStatus::kGoalBlocked);
  // The points that block it lie in the building, nearest first.
  const std::vector<geo::Vec2> points = f.motion.BlockingPoints(inside);
  ASSERT_FALSE(points.empty());
  EXPECT_LE((points.front() - geo::Vec2(20, 0)).norm(), 1.0);
  for (const geo::Vec2& p : points) {
    EXPECT_GE(p.x(), 14);
    EXPECT_LE(p.x(), 26);
  }
  // Clear of it by the clearance and a column: fits.
  EXPECT_FALSE(f.motion.SeenBlocks(geo::Vec3(10, 0, 6)));
  EXPECT_TRUE(f.motion.ViewpointFits(geo::Vec3(10, 0, 6)));
}

TEST(MotionTest, UnseenSpaceDoesNotBlockAViewpointButDoesNotFitEither) {
  Fixture f;
  const geo::Vec3 far(50, 50, 6);  // no frame has shown it
  EXPECT_FALSE(f.motion.SeenBlocks(far));
  EXPECT_FALSE(f.motion.ViewpointFits(far));
  EXPECT_TRUE(f.motion.BlockingPoints(far).empty());
}

TEST(MotionTest, AViewpointInsideAKnownBuildingIsReportedBlocked) {
  Fixture f;
  f.motion.SetFootprint(7, {{15, -10}, {25, -10}, {25, 10}, {15, 10}}, 12);
  EXPECT_TRUE(f.motion.InsideKnownBuilding(geo::Vec3(20, 0, 6)));
  EXPECT_TRUE(f.motion.InsideKnownBuilding(geo::Vec3(14.5, 0, 6)));  // < 1 m
  EXPECT_FALSE(f.motion.InsideKnownBuilding(geo::Vec3(13.5, 0, 6)));
  EXPECT_FALSE(f.motion.InsideKnownBuilding(geo::Vec3(20, 0, 14)));  // above
  f.motion.ForgetFootprint(7);
  EXPECT_FALSE(f.motion.InsideKnownBuilding(geo::Vec3(20, 0, 6)));
}

TEST(MotionTest, SeenAroundGivesTheNeighboursButNotTheObject) {
  Fixture f;
  const geo::Polygon object = {{-5, -5}, {5, -5}, {5, 5}, {-5, 5}};
  const std::vector<Prism> scene = {nav::testing::Box(-5, -5, 5, 5, 10),
                                    nav::testing::Box(20, -4, 28, 4, 15)};
  f.Survey(scene, 50);
  const std::vector<geo::ObjectModel> seen =
      f.motion.SeenAround(geo::Vec2::Zero(), 40, object);
  ASSERT_EQ(seen.size(), 1u);
  for (const geo::Vec2& p : seen[0].footprint) {
    EXPECT_GE(p.x(), 19);
    EXPECT_LE(p.x(), 29);
  }
  EXPECT_NEAR(seen[0].height_m, 15, 1.0);
  EXPECT_FALSE(seen[0].walls.empty());
}

TEST(MotionTest, SteerStopsShortOfASeenWallAndMovesAwayFromIt) {
  Fixture f;
  const std::vector<Prism> scene = {nav::testing::Box(8, -20, 12, 20, 15)};
  f.Survey(scene, 40);
  // 4.5 m from the wall, towards it at 2 m/s: the stopping distance would
  // bring it within the clearance.
  f.ctx.self.position_m = geo::Vec3(3.5, 0, 6);
  const MotionSetpoint towards = f.motion.Steer(geo::Vec3(2, 0, 0), 0);
  EXPECT_LT(towards.velocity_mps.x(), 2);
  EXPECT_EQ(f.motion.status(), nav::NavStatus::kSteering);
  const MotionSetpoint along = f.motion.Steer(geo::Vec3(0, 2, 0), 0);
  EXPECT_NEAR(along.velocity_mps.y(), 2, 1e-6);
  const MotionSetpoint away = f.motion.Steer(geo::Vec3(-2, 0, 0), 0);
  EXPECT_NEAR(away.velocity_mps.x(), -2, 1e-6);
}

TEST(MotionTest, SteerKeepsClearOfANearPeer) {
  Fixture f;
  f.Survey({}, 40);
  Peer p;
  p.position_m = geo::Vec3(2.5, 0, 6);
  p.heard_tick = f.ctx.tick;
  p.state_tick = f.ctx.tick;
  f.ctx.peers[2] = p;
  const MotionSetpoint sp = f.motion.Steer(geo::Vec3(2, 0, 0), 0);
  EXPECT_LT(sp.velocity_mps.x(), 0);  // overlapping discs part
  // A peer silent for longer than member_timeout_s is not kept clear of.
  f.ctx.peers[2].heard_tick = f.ctx.tick - 1000;
  EXPECT_NEAR(f.motion.Steer(geo::Vec3(2, 0, 0), 0).velocity_mps.x(), 2, 1e-9);
}

TEST(MotionTest, AnExplorerFliesLegsAndTurnsFromAWallAcrossItsWay) {
  Fixture f;
  // Walls all round at 15 m: every leg of 30 m ends in or beyond one.
  const std::vector<Prism> scene = {nav::testing::Box(15, -40, 18, 40, 15),
                                    nav::testing::Box(-18, -40, -15, 40, 15),
                                    nav::testing::Box(-15, 15, 15, 18, 15),
                                    nav::testing::Box(-15, -18, 15, -15, 15)};
  f.Survey(scene, 40);
  double max_abs = 0;
  double first_heading = 0;
  int turns = 0;
  double last = 0;
  for (int i = 0; i < 2000; ++i) {
    const MotionSetpoint sp = f.motion.Explore();
    if (i == 0)
      first_heading = std::atan2(f.motion.target().y(), f.motion.target().x());
    const geo::Vec2 t = Xy(f.motion.target());
    const double heading = std::atan2(t.y() - f.ctx.self.position_m.y(),
                                      t.x() - f.ctx.self.position_m.x());
    if (i > 0 && std::abs(Wrap(heading - last)) > 0.5) ++turns;
    last = heading;
    EXPECT_NEAR(f.motion.target().z(), Base().cruise_altitude_m, 1e-9);
    f.Follow(sp);
    max_abs = std::max({max_abs, std::abs(f.ctx.self.position_m.x()),
                        std::abs(f.ctx.self.position_m.y())});
  }
  (void)first_heading;
  // It flew, turned away from the walls, and kept the clearance of them.
  EXPECT_GT(turns, 0);
  EXPECT_LE(max_abs, 15 - 3.0);
  EXPECT_GT(f.ctx.self.position_m.head<2>().norm() + max_abs, 3);
}

TEST(MotionTest, AnExplorerAboveARoofFliesOffItAndDownToCruise) {
  // Back from a high viewpoint over a 10 m roof, 40 m across: at cruise
  // altitude every way from here starts inside the building.
  Fixture f;
  f.ctx.self.position_m = geo::Vec3(0, 0, 15);
  f.Survey({nav::testing::Box(-20, -20, 20, 20, 10)}, 60);
  for (int i = 0; i < 1500; ++i) {
    f.Follow(f.motion.Explore());
    // Never into the roof.
    const geo::Vec3& p = f.ctx.self.position_m;
    if (std::abs(p.x()) < 20 && std::abs(p.y()) < 20) {
      ASSERT_GT(p.z(), 10) << "tick " << i;
    }
  }
  const geo::Vec3& p = f.ctx.self.position_m;
  EXPECT_GT(std::max(std::abs(p.x()), std::abs(p.y())), 20 + 3.0);
  EXPECT_NEAR(p.z(), Base().cruise_altitude_m, 1.0);
}

TEST(MotionTest, AnExplorerOnTheBorderFliesBackInside) {
  // Pushed onto the area's edge: every way from here starts in the
  // border's margin.
  Fixture f;
  f.ctx.self.position_m = geo::Vec3(30, -100, 6);
  f.Survey({}, 100);
  for (int i = 0; i < 600; ++i) {
    f.Follow(f.motion.Explore());
  }
  EXPECT_GT(f.ctx.self.position_m.y(), -100 + Base().border_margin_m);
}

TEST(MotionTest, APeerIsInAvoidanceRangeByDistanceSpeedAndHeight) {
  Fixture f;
  Peer p;
  p.heard_tick = p.state_tick = f.ctx.tick;
  p.position_m = geo::Vec3(10, 0, 6);
  f.ctx.peers[2] = p;
  // Both still: only within the two discs (3.5 m).
  EXPECT_FALSE(f.motion.PeerInAvoidanceRange());
  f.ctx.peers[2].position_m = geo::Vec3(3, 0, 6);
  EXPECT_TRUE(f.motion.PeerInAvoidanceRange());
  // 10 m off, but closing at 5 m/s within the 4 s look-ahead.
  f.ctx.peers[2].position_m = geo::Vec3(10, 0, 6);
  f.ctx.self.velocity_mps = geo::Vec3(5, 0, 0);
  EXPECT_TRUE(f.motion.PeerInAvoidanceRange());
  // Far above: left out, as the avoidance leaves it out.
  f.ctx.peers[2].position_m = geo::Vec3(10, 0, 16);
  EXPECT_FALSE(f.motion.PeerInAvoidanceRange());
  // Silent: left out.
  f.ctx.peers[2].position_m = geo::Vec3(3, 0, 6);
  f.ctx.peers[2].heard_tick = f.ctx.tick - 1000;
  EXPECT_FALSE(f.motion.PeerInAvoidanceRange());
}

TEST(MotionTest, AnFpFollowerTakesItsSlotBesideTheLeader) {
  Config c = Base();
  c.variant = Variant::kFP;
  c.k = 2;
  c.num_drones = 2;
  c.id = 2;
  Fixture f(c);
  f.Survey({}, 40);
  Peer leader;
  leader.position_m = geo::Vec3(0, 10, 6);
  leader.velocity_mps = geo::Vec3(5, 0, 0);
  leader.heard_tick = f.ctx.tick;
  leader.state_tick = f.ctx.tick;
  f.ctx.peers[1] = leader;
  f.motion.FollowLeader();
  // 7 m (min_separation + 2 margin) beside the leader, on the side the
  // follower is on (its right).
  EXPECT_NEAR((f.motion.target() - geo::Vec3(0, 3, 6)).norm(), 0, 1e-9);
  // The leader turns back: the follower keeps to its side rather than
  // cross to the slot on the leader's new right.
  f.ctx.peers[1].velocity_mps = geo::Vec3(-5, 0, 0);
  f.motion.FollowLeader();
  EXPECT_NEAR((f.motion.target() - geo::Vec3(0, 3, 6)).norm(), 0, 1e-9);
  // Right behind it (no side yet): slot 1 is on the leader's left.
  f.ctx.self.position_m = geo::Vec3(5, 10, 6);
  f.motion.FollowLeader();
  EXPECT_NEAR((f.motion.target() - geo::Vec3(0, 3, 6)).norm(), 0, 1e-9);
  f.ctx.self.position_m = geo::Vec3(0, 0, 6);
  // A leader that no longer explores: hover at the cruise altitude, 10 m
  // or more from it.
  f.ctx.peers[1].role = Role::kCover;
  f.ctx.self.position_m.z() = 5;
  const MotionSetpoint sp = f.motion.FollowLeader();
  EXPECT_EQ(Xy(sp.velocity_mps).norm(), 0);
  EXPECT_NEAR(sp.velocity_mps.z(), 1, 1e-9);
  // Nearer than 10 m it moves out of the leader's way.
  f.ctx.self.position_m = geo::Vec3(0, 6, 6);
  EXPECT_LT(f.motion.FollowLeader().velocity_mps.y(), -1);
}

}  // namespace
}  // namespace simcov::agent
