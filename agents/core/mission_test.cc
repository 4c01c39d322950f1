// Whole missions of several agents in the fake world: every variant
// completes, and no constellation is ever held by two teams at once, over
// many seeds, with message loss and with a failing drone.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <ostream>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "agents/core/fake_world_test_util.h"

namespace simcov::agent {
namespace {

using testing::Box;
using testing::FakeWorld;
using testing::WorldOptions;

Config SmallArea(Variant variant, int k, uint64_t seed) {
  Config c;
  c.variant = variant;
  c.k = k;
  c.seed = seed;
  c.area_min_m = geo::Vec2(-50, -50);
  c.area_max_m = geo::Vec2(50, 50);
  return c;
}

std::vector<Box> TwoBuildings() {
  return {Box{geo::Vec2(15, 10), geo::Vec2(30, 22), 12},
          Box{geo::Vec2(-35, -30), geo::Vec2(-20, -18), 9}};
}

// A capture of the south wall of TwoBuildings()'s first building (y = 10).
bool OnTheFirstBuildingsSouthWall(DroneId, const CaptureCommand& capture) {
  for (const geo::Vec3& corner : capture.corners_m) {
    if (std::abs(corner.y() - 10) > 0.5) return false;
  }
  return true;
}

// Runs until every building is covered or `max_s` simulated seconds.
double RunMission(FakeWorld& world, double max_s) {
  while (world.time_s() < max_s && !world.AllCovered()) world.Step();
  return world.time_s();
}

struct Case {
  Variant variant;
  int k;
  int drones;
};

class MissionTest : public ::testing::TestWithParam<Case> {};

TEST_P(MissionTest, CompletesWithoutDoubleHoldingOrCollision) {
  const Case c = GetParam();
  FakeWorld world(WorldOptions{}, TwoBuildings(), SmallArea(c.variant, c.k, 7),
                  c.drones, c.drones);
  const double t = RunMission(world, 1500);
  EXPECT_TRUE(world.AllCovered())
      << "covered " << world.covered_boxes() << " of 2 after " << t << " s";
  EXPECT_EQ(world.double_holdings(), 0);
  EXPECT_EQ(world.collisions(), 0);
  EXPECT_GT(world.successful_captures(), 0);
}

INSTANTIATE_TEST_SUITE_P(
    Variants, MissionTest,
    ::testing::Values(Case{Variant::kAD, 2, 4}, Case{Variant::kOB, 2, 4},
                      Case{Variant::kSB, 2, 4}, Case{Variant::kFP, 2, 4},
                      Case{Variant::kAD, 1, 2}, Case{Variant::kAD, 3, 4},
                      Case{Variant::kOB, 1, 2}, Case{Variant::kFP, 1, 2},
                      // m = k = 2: both drones become auctioneers at once.
                      Case{Variant::kSB, 2, 2}, Case{Variant::kAD, 2, 2},
                      Case{Variant::kFP, 3, 6}, Case{Variant::kSB, 3, 6}));

// The invariant over many seeds, with 30 % message loss and 3 ticks of
// latency: no constellation is ever held by two teams at once, and the
// missions still complete.
TEST(MissionInvariantTest, NoConstellationHeldTwiceOverManySeeds) {
  int completed = 0, runs = 0;
  int64_t holding_ticks = 0;
  for (Variant variant : {Variant::kAD, Variant::kOB, Variant::kSB}) {
    for (uint64_t seed = 1; seed <= 8; ++seed) {
      WorldOptions options;
      options.loss = 0.3;
      options.latency_ticks = 3;
      options.seed = seed;
      FakeWorld world(options, TwoBuildings(), SmallArea(variant, 2, seed), 4,
                      4);
      RunMission(world, 1500);
      ++runs;
      completed += world.AllCovered();
      holding_ticks += world.holding_ticks();
      EXPECT_EQ(world.double_holdings(), 0)
          << VariantName(variant) << " seed " << seed;
    }
  }
  EXPECT_GT(holding_ticks, 1000);  // teams did hold constellations
  EXPECT_GE(completed, runs - 1) << completed << " of " << runs;
}

// Scripted losses: every Confirm and half of the Decisions never arrive.
// Members confirm from the lease in the auctioneer's heartbeat, repeated
// decisions reach the rest, and the missions complete.
TEST(MissionLossTest, LostConfirmsAndDecisions) {
  for (Variant variant : {Variant::kAD, Variant::kOB, Variant::kSB}) {
    FakeWorld world(WorldOptions{}, TwoBuildings(), SmallArea(variant, 2, 4), 4,
                    4);
    world.drop = [](const Envelope& e, DroneId) {
      return std::holds_alternative<Confirm>(e.payload) ||
             (std::holds_alternative<Decision>(e.payload) &&
              e.sent_tick % 2 == 0);
    };
    RunMission(world, 1500);
    EXPECT_TRUE(world.AllCovered()) << VariantName(variant);
    EXPECT_EQ(world.double_holdings(), 0);
  }
}

// The checker itself: two auctions handing the same constellations to two
// one-drone teams are reported.
TEST(MissionInvariantTest, CheckerReportsADoubleHolding) {
  Config c = SmallArea(Variant::kOB, 1, 1);
  FakeWorld world(WorldOptions{}, {}, c, 2, 3);
  for (int i = 0; i < 10; ++i) world.Step();
  for (int64_t seq : {1, 2}) {
    ConstellationOffer o;
    o.auction_id = 3 * kAuctionIdStride + seq;
    o.object_id = 3 * kObjectIdStride + 1;
    o.k = 1;
    o.items = {{0, 0, geo::Vec3(5, 0, 6)}};
    world.Inject(3, 0, o);
    for (int i = 0; i < 3; ++i) world.Step();
    Decision d;
    d.auction_id = o.auction_id;
    d.object_id = o.object_id;
    Partition p;
    p.id = 0;
    p.viewpoints = {{geo::Vec3(5, 0, 6), 0, 0}};
    d.teams = {{o.auction_id * kMaxTeamsPerAuction,
                {static_cast<DroneId>(seq)},
                {p},
                100}};
    world.Inject(3, 0, d);
    for (int i = 0; i < 3; ++i) world.Step();
    world.Inject(3, static_cast<DroneId>(seq),
                 Confirm{o.auction_id, d.teams[0].team_id, world.tick() + 100});
    for (int i = 0; i < 3; ++i) world.Step();
  }
  ASSERT_TRUE(world.agent(1).holding().has_value());
  ASSERT_TRUE(world.agent(2).holding().has_value());
  EXPECT_GT(world.double_holdings(), 0);
}

// A drone fails while it is in a team: its teammate releases, the lease
// runs out, the rest is auctioned again and the mission completes.
TEST(MissionFailureTest, DroneFailingMidTeamIsReplaced) {
  for (Variant variant : {Variant::kAD, Variant::kOB}) {
    FakeWorld world(WorldOptions{}, TwoBuildings(), SmallArea(variant, 2, 3), 4,
                    4);
    DroneId victim = 0;
    while (world.time_s() < 600 && victim == 0) {
      world.Step();
      for (DroneId id = 1; id <= 4 && victim == 0; ++id) {
        const auto h = world.agent(id).holding();
        // A member that auctions nothing itself: the auctioneer's book is
        // what re-auctions the rest, so it must survive.
        if (h && h->partition_ids.size() >= 2 &&
            world.agent(id).captures() >= 1 &&
            world.agent(id).own_objects() == 0) {
          victim = id;
        }
      }
    }
    ASSERT_NE(victim, 0) << VariantName(variant);
    world.Kill(victim);
    RunMission(world, 2000);
    EXPECT_TRUE(world.AllCovered())
        << VariantName(variant) << ": covered " << world.covered_boxes();
    EXPECT_EQ(world.double_holdings(), 0);
    EXPECT_EQ(world.collisions(), 0);
  }
}

// Which drone a failure takes.
enum class Victim {
  kAuctioneer,  // owns an object whose capture has begun
  kMember,      // in a team, mid-capture, owning nothing
  kExplorer,    // exploring, in no team, owning nothing
};

std::string VictimName(Victim v) {
  switch (v) {
    case Victim::kAuctioneer:
      return "auctioneer";
    case Victim::kMember:
      return "member";
    case Victim::kExplorer:
      return "explorer";
  }
  return "?";
}

struct FailureCase {
  Variant variant;
  Victim victim;
};

void PrintTo(const FailureCase& c, std::ostream* os) {
  *os << VariantName(c.variant) << " " << VictimName(c.victim);
}

bool IsVictim(FakeWorld& world, DroneId id, Victim kind) {
  Agent& a = world.agent(id);
  const auto h = a.holding();
  switch (kind) {
    case Victim::kAuctioneer:
      return a.own_objects() > 0 && world.successful_captures() >= 1;
    case Victim::kMember:
      return h && h->partition_ids.size() >= 2 && a.captures() >= 1 &&
             a.own_objects() == 0;
    case Victim::kExplorer:
      return world.time_s() > 60 && a.role() == Role::kExplore && !h &&
             a.own_objects() == 0;
  }
  return false;
}

class EveryVariantSurvivesAFailureTest
    : public ::testing::TestWithParam<FailureCase> {};

// k = 2 and six drones (FP: three fixed teams). The first drone that is
// what the case names fails; every object is covered all the same, never
// by two teams at once.
TEST_P(EveryVariantSurvivesAFailureTest, EveryObjectIsCovered) {
  const FailureCase c = GetParam();
  const std::string name =
      std::string(VariantName(c.variant)) + " " + VictimName(c.victim);
  FakeWorld world(WorldOptions{}, TwoBuildings(), SmallArea(c.variant, 2, 3), 6,
                  6);
  DroneId victim = 0;
  while (world.time_s() < 900 && victim == 0 && !world.AllCovered()) {
    world.Step();
    for (DroneId id = 1; id <= 6 && victim == 0; ++id) {
      if (IsVictim(world, id, c.victim)) victim = id;
    }
  }
  ASSERT_NE(victim, 0) << name;
  const double killed_s = world.time_s();
  world.Kill(victim);
  const double end_s = RunMission(world, killed_s + 3000);
  std::printf("[ %s ] drone %d failed at %.1f s; covered %d of 2 by %.1f s\n",
              name.c_str(), victim, killed_s, world.covered_boxes(), end_s);
  EXPECT_TRUE(world.AllCovered())
      << name << ": drone " << victim << " failed at " << killed_s << " s";
  EXPECT_EQ(world.double_holdings(), 0) << name;
  EXPECT_EQ(world.collisions(), 0) << name;
}

std::vector<FailureCase> EveryVariantAndVictim() {
  std::vector<FailureCase> cases;
  for (Variant v : {Variant::kAD, Variant::kOB, Variant::kSB, Variant::kFP}) {
    for (Victim w : {Victim::kAuctioneer, Victim::kMember, Victim::kExplorer}) {
      cases.push_back({v, w});
    }
  }
  return cases;
}

INSTANTIATE_TEST_SUITE_P(Failures, EveryVariantSurvivesAFailureTest,
                         ::testing::ValuesIn(EveryVariantAndVictim()),
                         [](const ::testing::TestParamInfo<FailureCase>& info) {
                           return std::string(VariantName(info.param.variant)) +
                                  "_" + VictimName(info.param.victim);
                         });

// FP: the leader fails. Its follower stops flying in formation and, once
// the leader has been silent for member_timeout_s, explores on alone (the
// team cannot cover without it) instead of hovering where it was.
TEST(MissionFailureTest, FpFollowerOfAFailedLeaderExploresOn) {
  const Config c = SmallArea(Variant::kFP, 2, 3);
  FakeWorld world(WorldOptions{}, {}, c, 2, 2);
  for (int i = 0; i < 200; ++i) world.Step();
  world.Kill(1);
  const int timeout_ticks = static_cast<int>(c.member_timeout_s / c.tick_s);
  for (int i = 0; i < timeout_ticks + 40; ++i) world.Step();
  const geo::Vec3 from = world.state(2).position_m;
  double flown = 0;
  geo::Vec3 last = from;
  for (int i = 0; i < 200; ++i) {  // 10 s
    world.Step();
    flown += (world.state(2).position_m - last).norm();
    last = world.state(2).position_m;
  }
  EXPECT_GT(flown, 20) << "from " << from.transpose();
  EXPECT_EQ(world.agent(2).role(), Role::kExplore);
  EXPECT_EQ(world.collisions(), 0);
}

// The drones end the mission themselves: each reports done once its book
// shows every object (object_count, known a priori) covered, from its own
// teams' checks and peers' announcements, never before the fake world's
// truth says so, and all of them do.
TEST(SelfJudgedMissionTest, DronesReportDoneOnceEveryObjectIsCovered) {
  for (Variant variant :
       {Variant::kAD, Variant::kOB, Variant::kSB, Variant::kFP}) {
    Config c = SmallArea(variant, 2, 5);
    c.object_count = 2;
    FakeWorld world(WorldOptions{}, TwoBuildings(), c, 4, 4);
    int early = 0;
    while (world.time_s() < 1500 && !world.AllDone()) {
      world.Step();
      for (DroneId id = 1; id <= 4; ++id) {
        early += world.done(id) && !world.AllCovered();
      }
    }
    EXPECT_TRUE(world.AllDone()) << VariantName(variant);
    EXPECT_TRUE(world.AllCovered()) << VariantName(variant);
    EXPECT_EQ(early, 0) << VariantName(variant);
    EXPECT_EQ(world.failed_checks(), 0) << VariantName(variant);
    for (DroneId id = 1; id <= 4; ++id) {
      EXPECT_EQ(world.agent(id).covered_objects(), 2) << "drone " << id;
    }
  }
}

// Without the object count a drone never says done.
TEST(SelfJudgedMissionTest, UnknownObjectCountNeverEnds) {
  FakeWorld world(WorldOptions{}, TwoBuildings(), SmallArea(Variant::kOB, 2, 5),
                  4, 4);
  RunMission(world, 1500);
  ASSERT_TRUE(world.AllCovered());
  for (int i = 0; i < 100; ++i) world.Step();
  EXPECT_FALSE(world.AllDone());
}

// A member whose own image does not show the partition fails the attempt;
// the leader asks for another one and the constellation is captured then.
TEST(SelfJudgedMissionTest, AFailedOwnCheckIsRetried) {
  Config c = SmallArea(Variant::kOB, 2, 5);
  c.object_count = 2;
  FakeWorld world(WorldOptions{}, TwoBuildings(), c, 4, 4);
  // The first attempt of every constellation fails at every member (group
  // ids count attempts in their last 6 bits, MakeGroupId).
  world.fail_check = [](DroneId, const CaptureCommand& capture) {
    return capture.group_id % 64 == 1;
  };
  while (world.time_s() < 2000 && !world.AllDone()) world.Step();
  // No first attempt was taken for captured, and later ones were.
  int captured_first = 0, captured_later = 0;
  for (const Envelope& e : world.sent()) {
    const auto* at = std::get_if<CaptureAt>(&e.payload);
    if (at == nullptr || !at->captured) continue;
    (at->attempt == 1 ? captured_first : captured_later) += 1;
  }
  EXPECT_EQ(captured_first, 0);
  EXPECT_GT(captured_later, 0);
  EXPECT_TRUE(world.AllDone());
  EXPECT_TRUE(world.AllCovered());
  EXPECT_GT(world.failed_checks(), 0);
  EXPECT_EQ(world.double_holdings(), 0);
}

// The images of one wall never pass (say its surface is not where the
// plan put it): its constellations are given up after max_capture_attempts
// attempts and planned again, and in the end given up for good. Its object
// is then not covered as the drones know it, and they never say done.
TEST(SelfJudgedMissionTest, AWallWhoseImagesNeverPassIsNotClaimed) {
  Config c = SmallArea(Variant::kOB, 2, 5);
  c.object_count = 2;
  c.max_capture_attempts = 2;
  FakeWorld world(WorldOptions{}, TwoBuildings(), c, 4, 4);
  world.fail_check = OnTheFirstBuildingsSouthWall;
  int done_ticks = 0;
  while (world.time_s() < 1500) {
    world.Step();
    done_ticks += world.AllDone();
  }
  EXPECT_GT(world.failed_checks(), 0);
  EXPECT_EQ(done_ticks, 0);
  for (DroneId id = 1; id <= 4; ++id) {
    EXPECT_EQ(world.agent(id).covered_objects(), 1) << "drone " << id;
  }
}

// The same, with every skip notice lost: the auctioneers learn what was
// given up from the leaders' heartbeats, and take a team's progress from
// its leader only, so no given-up constellation counts as captured.
TEST(SelfJudgedMissionTest, LostSkipNoticesDoNotMakeAWallCovered) {
  Config c = SmallArea(Variant::kOB, 2, 5);
  c.object_count = 2;
  c.max_capture_attempts = 2;
  FakeWorld world(WorldOptions{}, TwoBuildings(), c, 4, 4);
  world.fail_check = OnTheFirstBuildingsSouthWall;
  int dropped = 0;
  world.drop = [&](const Envelope& e, DroneId) {
    const auto* at = std::get_if<CaptureAt>(&e.payload);
    dropped += at != nullptr && at->skip;
    return at != nullptr && at->skip;
  };
  int done_ticks = 0;
  while (world.time_s() < 1500) {
    world.Step();
    done_ticks += world.AllDone();
  }
  EXPECT_GT(dropped, 0);
  EXPECT_EQ(done_ticks, 0);
  for (DroneId id = 1; id <= 4; ++id) {
    EXPECT_LE(world.agent(id).covered_objects(), 1) << "drone " << id;
  }
}

// Every member's check is lost the first time it is sent: members repeat
// their checks and the mission still completes and ends.
TEST(SelfJudgedMissionTest, LostChecksAreRepeated) {
  Config c = SmallArea(Variant::kSB, 2, 5);
  c.object_count = 2;
  FakeWorld world(WorldOptions{}, TwoBuildings(), c, 4, 4);
  std::set<std::tuple<DroneId, TeamId, int, int>> seen;
  int dropped = 0;
  world.drop = [&](const Envelope& e, DroneId) {
    const auto* check = std::get_if<CaptureCheck>(&e.payload);
    if (!check) return false;
    const bool first =
        seen.insert({e.from, check->team_id, check->item_index, check->attempt})
            .second;
    dropped += first;
    return first;
  };
  while (world.time_s() < 1500 && !world.AllDone()) world.Step();
  EXPECT_GT(dropped, 0);
  EXPECT_TRUE(world.AllDone());
  EXPECT_TRUE(world.AllCovered());
}

// The explored end: a drone also needs the area explored as far as it
// knows (its own camera's views and its peers' heartbeats) before it says
// done.
TEST(SelfJudgedMissionTest, ExploredEndWaitsForTheAreaAsTheDronesKnowIt) {
  Config c = SmallArea(Variant::kAD, 2, 5);
  c.object_count = 2;
  c.end_explored = true;
  FakeWorld world(WorldOptions{}, TwoBuildings(), c, 4, 4);
  while (world.time_s() < 3000 && !world.AllDone()) world.Step();
  ASSERT_TRUE(world.AllDone());
  EXPECT_TRUE(world.AllCovered());
  for (DroneId id = 1; id <= 4; ++id) {
    EXPECT_GE(world.agent(id).explored_fraction(), c.explored_fraction_done)
        << "drone " << id;
  }
  // Without the explored end the same mission ends no later.
  Config covered_only = c;
  covered_only.end_explored = false;
  FakeWorld again(WorldOptions{}, TwoBuildings(), covered_only, 4, 4);
  while (again.time_s() < 3000 && !again.AllDone()) again.Step();
  EXPECT_TRUE(again.AllDone());
  EXPECT_LE(again.time_s(), world.time_s());
}

}  // namespace
}  // namespace simcov::agent
