#include "agents/core/explorer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "agents/core/config.h"

namespace simcov::agent {
namespace {

ExplorerOptions Area() {
  ExplorerOptions o;
  o.area_min_m = geo::Vec2(-120, -120);
  o.area_max_m = geo::Vec2(120, 120);
  return o;
}

// Flies the heuristic at 5 m/s for `seconds` and returns the position
// farthest outside the area (m), 0 when always inside.
double WorstExcursion(uint64_t seed, double seconds, int* turns) {
  Explorer e(Area(), seed);
  geo::Vec2 p(0, 0);
  const double dt = 0.05, speed = 5;
  double worst = 0;
  for (double t = 0; t < seconds; t += dt) {
    const double h = e.Heading(p, 2 * speed);
    p += geo::Vec2(std::cos(h), std::sin(h)) * speed * dt;
    worst = std::max({worst, std::abs(p.x()) - 120, std::abs(p.y()) - 120});
  }
  *turns = e.turns();
  return worst;
}

TEST(ExplorerTest, StaysInsideTheAreaAndTurnsAtTheBorder) {
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    int turns = 0;
    EXPECT_LE(WorstExcursion(seed, 1200, &turns), 0) << "seed " << seed;
    // 6000 m of flight in a 240 m square: many border turns.
    EXPECT_GT(turns, 10) << "seed " << seed;
  }
}

TEST(ExplorerTest, DepthIsTheDistanceInsideTheNearestBorder) {
  const ExplorerOptions o = Area();
  Explorer e(o, 1);
  const geo::Vec2 c = 0.5 * (o.area_min_m + o.area_max_m);
  EXPECT_DOUBLE_EQ(e.Depth(geo::Vec2(o.area_min_m.x() + 3, c.y())), 3);
  EXPECT_DOUBLE_EQ(e.Depth(geo::Vec2(c.x(), o.area_max_m.y() + 2)), -2);
  EXPECT_TRUE(e.Inside(geo::Vec2(o.area_min_m.x() + 3, c.y()), 2.5));
  EXPECT_FALSE(e.Inside(geo::Vec2(o.area_min_m.x() + 3, c.y()), 3.5));
}

TEST(ExplorerTest, SameSeedSameFlightOtherSeedOtherStart) {
  Explorer a(Area(), 42), b(Area(), 42), c(Area(), 43);
  EXPECT_EQ(a.heading_rad(), b.heading_rad());
  EXPECT_NE(a.heading_rad(), c.heading_rad());
}

TEST(ExplorerTest, FirstHeadingsCoverAllDirections) {
  // Leaving the ground station in a random direction: headings of many
  // seeds fall into every quadrant.
  int quadrant[4] = {0, 0, 0, 0};
  for (uint64_t seed = 1; seed <= 200; ++seed) {
    const double h = Explorer(Area(), seed).heading_rad();
    ++quadrant[static_cast<int>(h / (std::numbers::pi / 2)) % 4];
  }
  for (int q : quadrant) EXPECT_GT(q, 25);
}

TEST(ExplorerTest, BlockedTurnsAwayFromTheObstacleAndStaysInside) {
  for (uint64_t seed = 1; seed <= 50; ++seed) {
    Explorer e(Area(), seed);
    const geo::Vec2 p(100, 0);
    const double blocked = 0;  // obstacle due east
    const double h = e.OnBlocked(p, blocked);
    EXPECT_GE(std::abs(std::remainder(h - blocked, 2 * std::numbers::pi)),
              std::numbers::pi / 3 - 1e-9);
    const geo::Vec2 end = p + 20 * geo::Vec2(std::cos(h), std::sin(h));
    EXPECT_TRUE(e.Inside(end, 5)) << "seed " << seed;
  }
}

TEST(ExplorerTest, CornerFallsBackTowardsTheCentre) {
  ExplorerOptions o = Area();
  o.min_leg_m = 400;  // no leg of this length fits anywhere
  Explorer e(o, 3);
  const double h = e.OnBlocked(geo::Vec2(118, 118), 0);
  EXPECT_NEAR(h, -3 * std::numbers::pi / 4, 1e-9);
}

TEST(ConfigTest, DefaultsValidateAndErrorsNameTheField) {
  Config c;
  EXPECT_TRUE(c.Validate().ok());
  EXPECT_EQ(c.Ticks(c.t_r_s), 60);
  c.k = 0;
  EXPECT_NE(c.Validate().message().find("k must be"), std::string::npos);
  c = Config();
  c.id = 3;  // num_drones = 1
  EXPECT_NE(c.Validate().message().find("id must be in [1, 1], got 3"),
            std::string::npos);
  c = Config();
  c.t_c_s = -1;
  EXPECT_NE(c.Validate().message().find("t_c_s must be > 0, got -1"),
            std::string::npos);
  c = Config();
  c.wall_distance_m = 2;
  EXPECT_FALSE(c.Validate().ok());
  c = Config();
  c.variant = Variant::kFP;
  c.k = 3;
  c.num_drones = 2;
  c.id = 1;
  EXPECT_NE(c.Validate().message().find("FP needs"), std::string::npos);
}

}  // namespace
}  // namespace simcov::agent
