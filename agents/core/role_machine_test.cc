#include "agents/core/role_machine.h"

#include <gtest/gtest.h>

#include <vector>

#include "agents/core/agent_context.h"

namespace simcov::agent {
namespace {

using Activity = RoleMachine::Activity;

Config WithVariant(Variant variant, int id = 1) {
  Config c;
  c.variant = variant;
  c.id = id;
  c.k = 2;
  c.num_drones = 5;
  return c;
}

// A role machine whose activity the test sets.
struct Fixture {
  explicit Fixture(const Config& config)
      : roles(config, [this] { return activity; }) {}
  Activity activity;
  RoleMachine roles;
};

TEST(RoleMachineTest, AllowsExactlyTheTransitionsOfTheTable) {
  const Role kAll[] = {Role::kExplore, Role::kObserve, Role::kAuction,
                       Role::kCover};
  // [from][to], in the order of Role.
  const bool kAllowed[4][4] = {
      /*explore*/ {true, true, true, true},
      /*observe*/ {true, true, false, false},
      /*auction*/ {true, false, true, true},
      /*cover*/ {true, false, true, true},
  };
  for (Role from : kAll) {
    for (Role to : kAll) {
      EXPECT_EQ(RoleMachine::Allowed(from, to),
                kAllowed[static_cast<int>(from)][static_cast<int>(to)])
          << RoleName(from) << " -> " << RoleName(to);
    }
  }
}

TEST(RoleMachineTest, RecordsEachChangeWithItsTick) {
  Fixture f(WithVariant(Variant::kAD));
  std::vector<RoleChange> changes;
  EXPECT_EQ(f.roles.role(), Role::kExplore);
  f.roles.Set(Role::kObserve, 10, &changes);
  f.roles.Set(Role::kObserve, 11, &changes);  // no change
  f.roles.Set(Role::kExplore, 12, &changes);
  f.roles.Set(Role::kAuction, 13, nullptr);  // not recorded
  f.roles.Set(Role::kCover, 14, &changes);
  ASSERT_EQ(changes.size(), 3u);
  EXPECT_EQ(changes[0].tick, 10);
  EXPECT_EQ(changes[0].from, Role::kExplore);
  EXPECT_EQ(changes[0].to, Role::kObserve);
  EXPECT_EQ(changes[1].tick, 12);
  EXPECT_EQ(changes[1].to, Role::kExplore);
  EXPECT_EQ(changes[2].tick, 14);
  EXPECT_EQ(changes[2].from, Role::kAuction);
  EXPECT_EQ(changes[2].to, Role::kCover);
  EXPECT_EQ(f.roles.role(), Role::kCover);
}

TEST(RoleMachineDeathTest, AnIllegalTransitionAborts) {
  Fixture f(WithVariant(Variant::kAD));
  f.roles.Set(Role::kObserve, 1, nullptr);
  EXPECT_DEATH(f.roles.Set(Role::kCover, 2, nullptr),
               "illegal transition observe -> cover at tick 2");
  EXPECT_DEATH(f.roles.Set(Role::kAuction, 2, nullptr),
               "illegal transition observe -> auction");
  EXPECT_EQ(f.roles.role(), Role::kObserve);
}

TEST(RoleMachineTest, CountsTimeToTheCurrentRole) {
  Fixture f(WithVariant(Variant::kAD));
  f.roles.Advance(1.5);
  f.roles.Set(Role::kObserve, 1, nullptr);
  f.roles.Advance(2.0);
  f.roles.Advance(0.25);
  f.roles.Set(Role::kExplore, 2, nullptr);
  f.roles.Advance(1.0);
  EXPECT_DOUBLE_EQ(f.roles.seconds()[static_cast<int>(Role::kExplore)], 2.5);
  EXPECT_DOUBLE_EQ(f.roles.seconds()[static_cast<int>(Role::kObserve)], 2.25);
  EXPECT_DOUBLE_EQ(f.roles.seconds()[static_cast<int>(Role::kAuction)], 0);
  EXPECT_DOUBLE_EQ(f.roles.seconds()[static_cast<int>(Role::kCover)], 0);
}

TEST(RoleMachineTest, OnlyAFreeExplorerBids) {
  Fixture f(WithVariant(Variant::kOB));
  EXPECT_TRUE(f.roles.CanBid());
  for (bool Activity::*flag : {&Activity::observing, &Activity::in_team,
                               &Activity::bidding, &Activity::auctioning}) {
    f.activity = Activity{};
    f.activity.*flag = true;
    EXPECT_FALSE(f.roles.CanBid());
  }
  f.activity = Activity{};
  f.roles.Set(Role::kAuction, 1, nullptr);
  EXPECT_FALSE(f.roles.CanBid());
  f.roles.Set(Role::kExplore, 2, nullptr);
  EXPECT_TRUE(f.roles.CanBid());
  // FP has no auctions to bid in.
  Fixture fp(WithVariant(Variant::kFP));
  EXPECT_FALSE(fp.roles.CanBid());
}

TEST(RoleMachineTest, InFpOnlyATeamsLeaderObserves) {
  Fixture fp(WithVariant(Variant::kFP, 2));
  EXPECT_FALSE(fp.roles.CanStartObserving());
  fp.activity.fp_leader = true;
  EXPECT_TRUE(fp.roles.CanStartObserving());
  EXPECT_TRUE(Fixture(WithVariant(Variant::kSB, 5)).roles.CanStartObserving());
}

using Teams = std::vector<std::vector<DroneId>>;

TEST(FpTeamsTest, FixedTeamsWhileNobodyFailed) {
  // k = 2, m = 5: teams {1, 2} and {3, 4}; drone 5 is left over.
  const Config c = WithVariant(Variant::kFP);
  EXPECT_EQ(FpTeams(c, {}), (Teams{{1, 2}, {3, 4}}));
  for (DroneId id : {1, 2}) {
    Config d = c;
    d.id = id;
    EXPECT_EQ(FpTeam(d), (std::vector<DroneId>{1, 2})) << id;
    EXPECT_EQ(FpLeader(d), 1) << id;
  }
  Config left = c;
  left.id = 5;
  EXPECT_TRUE(FpTeam(left).empty());
  EXPECT_EQ(FpLeader(left), 0);
}

TEST(FpTeamsTest, TheSurvivorsOfBrokenTeamsFormNewOnes) {
  const Config c = WithVariant(Variant::kFP);
  // A follower fails: its leader and the drone left over.
  EXPECT_EQ(FpTeams(c, {2}), (Teams{{1, 5}, {3, 4}}));
  // A leader fails: its follower leads the new team.
  EXPECT_EQ(FpTeams(c, {1}), (Teams{{2, 5}, {3, 4}}));
  // One of each team: the two survivors; drone 5 explores alone.
  EXPECT_EQ(FpTeams(c, {1, 4}), (Teams{{2, 3}}));
  Config five = c;
  five.id = 5;
  EXPECT_TRUE(FpTeam(five, {1, 4}).empty());
  // The drone left over fails: nothing changes.
  EXPECT_EQ(FpTeams(c, {5}), (Teams{{1, 2}, {3, 4}}));
  // Fewer than k alive outside the standing teams.
  EXPECT_EQ(FpTeams(c, {1, 5}), (Teams{{3, 4}}));
  EXPECT_TRUE(FpTeams(c, {1, 2, 3, 4}).empty());
  // Both teams broken: their survivors.
  EXPECT_EQ(FpTeams(c, {1, 3, 5}), (Teams{{2, 4}}));
  // k = 3, m = 7: {1, 2, 3} and {4, 5, 6}, drone 7 left over.
  Config k3 = c;
  k3.k = 3;
  k3.num_drones = 7;
  EXPECT_EQ(FpTeams(k3, {5}), (Teams{{1, 2, 3}, {4, 6, 7}}));
  k3.id = 6;
  EXPECT_EQ(FpLeader(k3, {5}), 4);
  EXPECT_EQ(FpLeader(k3, {4}), 5);
}

TEST(RoleMachineTest, AnExplorerWithNothingUnderWayStartsObserving) {
  Fixture f(WithVariant(Variant::kAD));
  EXPECT_TRUE(f.roles.CanStartObserving());
  f.activity.bidding = true;
  EXPECT_FALSE(f.roles.CanStartObserving());
  f.activity = Activity{.in_team = true, .team_confirmed = true};
  EXPECT_FALSE(f.roles.CanStartObserving());
  f.activity = Activity{};
  f.roles.Set(Role::kCover, 1, nullptr);
  EXPECT_FALSE(f.roles.CanStartObserving());
}

TEST(RoleMachineTest, AlgorithmOneRunsBesideATeamOnlyInAd) {
  Fixture ad(WithVariant(Variant::kAD));
  EXPECT_TRUE(ad.roles.AuctionProcessMayRun());
  ad.activity = Activity{.in_team = true};  // not confirmed yet
  EXPECT_FALSE(ad.roles.AuctionProcessMayRun());
  ad.activity.team_confirmed = true;
  ad.roles.Set(Role::kCover, 1, nullptr);
  EXPECT_TRUE(ad.roles.AuctionProcessMayRun());
  ad.activity = Activity{.observing = true};
  EXPECT_FALSE(ad.roles.AuctionProcessMayRun());
  ad.activity = Activity{.bidding = true};
  EXPECT_FALSE(ad.roles.AuctionProcessMayRun());

  Fixture ob(WithVariant(Variant::kOB));
  ob.activity = Activity{.in_team = true, .team_confirmed = true};
  EXPECT_FALSE(ob.roles.AuctionProcessMayRun());
  ob.activity = Activity{.auctioning = true};
  ob.roles.Set(Role::kAuction, 1, nullptr);
  EXPECT_TRUE(ob.roles.AuctionProcessMayRun());
  // A coverer without a team (its team just ended) waits for the role
  // machine to take it back to explore.
  ob.activity = Activity{};
  ob.roles.Set(Role::kCover, 2, nullptr);
  EXPECT_FALSE(ob.roles.AuctionProcessMayRun());

  EXPECT_FALSE(Fixture(WithVariant(Variant::kFP)).roles.AuctionProcessMayRun());
}

}  // namespace
}  // namespace simcov::agent
