#include "agents/core/allocation.h"

#include <gtest/gtest.h>

#include <set>

namespace simcov::agent {
namespace {

// A square object of side 20 m at the origin, four walls, `per_wall`
// partitions each, k viewpoints 8 m out.
ConstellationPlan SquarePlan(int per_wall, int k) {
  ConstellationPlan plan;
  plan.k = k;
  const geo::Vec2 corners[4] = {{-10, -10}, {10, -10}, {10, 10}, {-10, 10}};
  int id = 0;
  for (int w = 0; w < 4; ++w) {
    const geo::Vec2 a = corners[w], b = corners[(w + 1) % 4];
    const geo::Vec2 dir = (b - a).normalized();
    const geo::Vec2 normal(dir.y(), -dir.x());
    for (int p = 0; p < per_wall; ++p) {
      Partition part;
      part.id = id++;
      part.surface_index = w;
      const geo::Vec2 mid = a + (b - a) * ((p + 0.5) / per_wall) + 8 * normal;
      for (int i = 0; i < k; ++i) {
        const geo::Vec2 xy = mid + dir * (4.0 * (i - (k - 1) / 2.0));
        part.viewpoints.push_back({geo::Vec3(xy.x(), xy.y(), 5), 0, 0});
      }
      plan.partitions.push_back(part);
    }
  }
  return plan;
}

std::vector<int> All(const ConstellationPlan& plan) {
  std::vector<int> idx;
  for (size_t i = 0; i < plan.partitions.size(); ++i) idx.push_back(i);
  return idx;
}

TEST(AllocationTest, BestBidsAreTheCheapestWithIdTieBreak) {
  const auto best = BestBids({{3, 5, geo::Vec3::Zero()},
                              {1, 2, geo::Vec3::Zero()},
                              {2, 2, geo::Vec3::Zero()},
                              {4, 9, geo::Vec3::Zero()}},
                             2);
  ASSERT_EQ(best.size(), 2u);
  EXPECT_EQ(best[0].bidder, 1);
  EXPECT_EQ(best[1].bidder, 2);
}

TEST(AllocationTest, ObjectBasedGivesEverythingToTheKBest) {
  const ConstellationPlan plan = SquarePlan(2, 2);
  const auto items = MakeItems(plan, All(plan));
  const auto teams = AllocateSingleTeam(
      {{1, 10, {30, 0, 5}}, {2, 3, {0, -30, 5}}, {3, 4, {-2, -30, 5}}}, items,
      2);
  ASSERT_EQ(teams.size(), 1u);
  EXPECT_EQ(std::set<DroneId>(teams[0].members.begin(), teams[0].members.end()),
            (std::set<DroneId>{2, 3}));
  EXPECT_EQ(teams[0].items.size(), 8u);
  // Starts on the south wall, where the team is.
  EXPECT_EQ(plan.partitions[teams[0].items.front()].surface_index, 0);
  // Walks the cycle: consecutive items on the same or a neighbouring wall.
  for (size_t i = 1; i < teams[0].items.size(); ++i) {
    const int a = plan.partitions[teams[0].items[i - 1]].surface_index;
    const int b = plan.partitions[teams[0].items[i]].surface_index;
    EXPECT_TRUE((a - b + 4) % 4 <= 1 || (b - a + 4) % 4 <= 1) << a << " " << b;
  }
}

TEST(AllocationTest, TooFewBidsAllocateNothing) {
  const ConstellationPlan plan = SquarePlan(1, 3);
  EXPECT_TRUE(
      AllocateSingleTeam({{1, 1, geo::Vec3::Zero()}, {2, 1, geo::Vec3::Zero()}},
                         MakeItems(plan, All(plan)), 3)
          .empty());
  EXPECT_EQ(AdaptiveTeamCount(2, MakeItems(plan, All(plan)), 3), 0);
}

TEST(AllocationTest, AdaptiveFormsParallelTeamsOnNeighbouringSurfaces) {
  const ConstellationPlan plan = SquarePlan(2, 2);
  const auto items = MakeItems(plan, All(plan));
  // Five bidders, k = 2: two teams (the worst bidder is left out), one
  // pair south-east, one pair north-west.
  const std::vector<BidInfo> bids = {{1, 1, {20, -20, 5}},
                                     {2, 1, {22, -18, 5}},
                                     {3, 1, {-20, 20, 5}},
                                     {4, 1, {-18, 22, 5}},
                                     {5, 50, {0, 0, 5}}};
  EXPECT_EQ(AdaptiveTeamCount(5, items, 2), 2);
  const auto teams = AllocateAdaptive(bids, items, 2);
  ASSERT_EQ(teams.size(), 2u);
  std::set<int> seen;
  for (const auto& t : teams) {
    EXPECT_EQ(t.members.size(), 2u);
    EXPECT_EQ(t.items.size(), 4u);  // balanced
    for (int i : t.items) EXPECT_TRUE(seen.insert(i).second) << "item twice";
    std::set<int> surfaces;
    for (int i : t.items) surfaces.insert(plan.partitions[i].surface_index);
    EXPECT_EQ(surfaces.size(), 2u);  // two neighbouring walls
    const int a = *surfaces.begin(), b = *surfaces.rbegin();
    EXPECT_TRUE(b - a == 1 || (a == 0 && b == 3));
  }
  EXPECT_EQ(seen.size(), items.size());
  EXPECT_TRUE(std::find(teams[0].members.begin(), teams[0].members.end(), 5) ==
                  teams[0].members.end() &&
              std::find(teams[1].members.begin(), teams[1].members.end(), 5) ==
                  teams[1].members.end());
  // Each pair takes the arc on its side: the south-east pair the south and
  // east walls (0 and 1).
  for (const auto& t : teams) {
    std::set<int> surfaces;
    for (int i : t.items) surfaces.insert(plan.partitions[i].surface_index);
    if (t.members[0] == 1 || t.members[0] == 2) {
      EXPECT_EQ(surfaces, (std::set<int>{0, 1}));
    } else {
      EXPECT_EQ(surfaces, (std::set<int>{2, 3}));
    }
  }
}

TEST(AllocationTest, AdaptiveNeverMakesMoreTeamsThanSurfaces) {
  const ConstellationPlan plan = SquarePlan(3, 1);
  std::vector<int> two_walls;
  for (size_t i = 0; i < plan.partitions.size(); ++i) {
    if (plan.partitions[i].surface_index < 2) two_walls.push_back(i);
  }
  const auto items = MakeItems(plan, two_walls);
  std::vector<BidInfo> bids;
  for (int d = 1; d <= 6; ++d) bids.push_back({d, 1.0 * d, {0, -30, 5}});
  const auto teams = AllocateAdaptive(bids, items, 1);
  EXPECT_EQ(teams.size(), 2u);
}

TEST(AllocationTest, MembersMatchTheNearestViewpoints) {
  Partition p;
  p.viewpoints = {{geo::Vec3(0, 0, 5), 0, 0}, {geo::Vec3(10, 0, 5), 0, 0}};
  const auto order =
      MatchMembersToViewpoints({{7, 0, {11, 1, 5}}, {8, 0, {-1, 1, 5}}}, p);
  EXPECT_EQ(order, (std::vector<DroneId>{8, 7}));
}

}  // namespace
}  // namespace simcov::agent
