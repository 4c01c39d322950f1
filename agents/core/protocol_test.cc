// Algorithm 1 and the team protocol with scripted message sequences: one
// real agent (drone 1) in the fake world, its peers played by the test.
#include <gtest/gtest.h>

#include <functional>
#include <set>

#include "agents/core/fake_world_test_util.h"

namespace simcov::agent {
namespace {

using testing::Box;
using testing::FakeWorld;
using testing::WorldOptions;

constexpr int64_t kTr = 60;   // T_r = 3 s at 0.05 s per tick
constexpr int64_t kTa = 100;  // T_a = 5 s
constexpr int64_t kTc = 200;  // T_c = 10 s

Config BaseConfig(Variant variant, int k) {
  Config c;
  c.variant = variant;
  c.k = k;
  c.seed = 5;
  c.area_min_m = geo::Vec2(-30, -30);
  c.area_max_m = geo::Vec2(30, 30);
  return c;
}

template <class T>
struct Sent {
  int64_t tick;
  DroneId to;
  T payload;
};

// Payloads of type T the real agent sent since `from_tick`.
template <class T>
std::vector<Sent<T>> SentBy1(const FakeWorld& world, int64_t from_tick = 0) {
  std::vector<Sent<T>> out;
  for (const Envelope& e : world.sent()) {
    if (e.from != 1 || e.sent_tick < from_tick) continue;
    if (const T* p = std::get_if<T>(&e.payload)) {
      out.push_back({e.sent_tick, e.to, *p});
    }
  }
  return out;
}

// The envelopes of type T for scripted drone `id` since the last call.
template <class T>
std::vector<T> ReceivedBy(FakeWorld& world, DroneId id) {
  std::vector<T> out;
  for (Envelope& e : world.TakeFor(id)) {
    if (T* p = std::get_if<T>(&e.payload)) out.push_back(*p);
  }
  return out;
}

bool RunUntil(FakeWorld& world, const std::function<bool()>& done,
              double max_s) {
  const double end = world.time_s() + max_s;
  while (world.time_s() < end) {
    world.Step();
    if (done()) return true;
  }
  return false;
}

void RunTicks(FakeWorld& world, int64_t ticks) {
  for (int64_t i = 0; i < ticks; ++i) world.Step();
}

// Drone 2, at `at`, answers drone 1's role request and bids in the auction
// that follows; `offer` and the first team of drone 1's decision (within
// `decide_s`) come back. False when either never came.
bool BidAsDrone2(FakeWorld& world, const geo::Vec3& at, double decide_s,
                 ConstellationOffer& offer, TeamAssignment& team) {
  world.Inject(2, 1, RoleReply{Role::kExplore, at, 0});
  if (!RunUntil(
          world, [&] { return !SentBy1<ConstellationOffer>(world).empty(); },
          2)) {
    return false;
  }
  offer = SentBy1<ConstellationOffer>(world)[0].payload;
  world.Inject(2, 1, Bid{offer.auction_id, 0.1, 0, 0.1, at});
  if (!RunUntil(
          world, [&] { return !SentBy1<Decision>(world).empty(); }, decide_s)) {
    return false;
  }
  team = SentBy1<Decision>(world)[0].payload.teams[0];
  return true;
}

ConstellationOffer OfferFrom(DroneId auctioneer, int64_t seq,
                             const geo::Vec3& at, int64_t start_tick) {
  ConstellationOffer o;
  o.auction_id = auctioneer * kAuctionIdStride + seq;
  o.object_id = auctioneer * kObjectIdStride + 1;
  o.variant = Variant::kOB;
  o.k = 2;
  o.start_tick = start_tick;
  o.items = {{0, 0, at}, {1, 0, at + geo::Vec3(4, 0, 0)}};
  return o;
}

Decision DecisionFor(const ConstellationOffer& offer,
                     std::vector<DroneId> members) {
  Decision d;
  d.auction_id = offer.auction_id;
  d.object_id = offer.object_id;
  TeamAssignment t;
  t.team_id = offer.auction_id * kMaxTeamsPerAuction;
  t.members = members;
  for (const auto& item : offer.items) {
    Partition p;
    p.id = item.partition_id;
    for (size_t i = 0; i < members.size(); ++i) {
      p.viewpoints.push_back(
          {item.first_viewpoint_m + geo::Vec3(0, 4.0 * i, 0), 0, 0});
    }
    t.partitions.push_back(p);
  }
  t.delta_px_per_m = 200;
  d.teams.push_back(t);
  return d;
}

// --- Bidder side ------------------------------------------------------------

TEST(HeartbeatTest, FourTimesASecondAloneAndEveryTickBesideAPeer) {
  FakeWorld world(WorldOptions{}, {}, BaseConfig(Variant::kOB, 2), 1, 2);
  RunTicks(world, 20);
  // No peer heard: one heartbeat every quarter second.
  int64_t from = world.tick();
  RunTicks(world, 40);
  const Config c = BaseConfig(Variant::kOB, 2);
  const double quarter = c.Ticks(c.message_period_s / 4);
  EXPECT_NEAR(static_cast<double>(SentBy1<Heartbeat>(world, from).size()),
              40 / quarter, 1.0);
  // A peer 3 m off, still: its state is shared at the control rate.
  from = world.tick();
  for (int i = 0; i < 40; ++i) {
    Heartbeat h;
    h.position_m = world.state(1).position_m + geo::Vec3(3, 0, 0);
    world.Inject(2, 0, h);
    world.Step();
  }
  EXPECT_GE(SentBy1<Heartbeat>(world, from).size(), 38u);
}

class BidderTest : public ::testing::Test {
 protected:
  BidderTest() : world_(WorldOptions{}, {}, BaseConfig(Variant::kOB, 2), 1, 3) {
    world_.SetScriptedPosition(2, {10, 0, 6});
    world_.SetScriptedPosition(3, {-10, 0, 6});
    RunTicks(world_, 20);
  }
  // Drone 2 offers `offer`, drone 1 bids, and drone 2 puts it into a team
  // with `members` (the first leads) and confirms it with a 300-tick lease.
  TeamId JoinConfirmed(const ConstellationOffer& offer,
                       std::vector<DroneId> members) {
    world_.Inject(2, 0, offer);
    RunTicks(world_, 3);
    const Decision decision = DecisionFor(offer, std::move(members));
    world_.Inject(2, 0, decision);
    RunTicks(world_, 3);
    const TeamId team = decision.teams[0].team_id;
    world_.Inject(2, 1, Confirm{offer.auction_id, team, world_.tick() + 300});
    return team;
  }
  FakeWorld world_;
};

TEST_F(BidderTest, TwoAuctioneersAtOnceGetOneBidFromTheExplorer) {
  const int64_t t0 = world_.tick();
  const auto near = OfferFrom(2, 1, {5, 0, 6}, t0);
  const auto far = OfferFrom(3, 1, {29, 29, 6}, t0);
  world_.Inject(3, 0, far);
  world_.Inject(2, 0, near);
  RunTicks(world_, 3);
  auto bids = SentBy1<Bid>(world_, t0);
  ASSERT_EQ(bids.size(), 1u);
  EXPECT_EQ(bids[0].to, 2);  // the better (nearer) auction
  EXPECT_EQ(bids[0].payload.auction_id, near.auction_id);
  EXPECT_GT(bids[0].payload.cost_s, 0);

  // One auction at a time: no further bid, no role reply while bidding.
  world_.Inject(3, 0, OfferFrom(3, 2, {5, 5, 6}, world_.tick()));
  world_.Inject(3, 0, RoleRequest{3 * kObjectIdStride + 1});
  RunTicks(world_, 5);
  EXPECT_EQ(SentBy1<Bid>(world_, t0).size(), 1u);
  EXPECT_TRUE(SentBy1<RoleReply>(world_, t0).empty());
}

TEST_F(BidderTest, LostDecisionCancelsTheBidAfterTc) {
  const int64_t t0 = world_.tick();
  const auto offer = OfferFrom(2, 1, {5, 0, 6}, t0);
  world_.Inject(2, 0, offer);
  ASSERT_TRUE(RunUntil(
      world_, [&] { return !SentBy1<Bid>(world_, t0).empty(); }, 1));
  const int64_t bid_tick = SentBy1<Bid>(world_, t0)[0].tick;
  ASSERT_TRUE(RunUntil(
      world_, [&] { return !SentBy1<Cancel>(world_, t0).empty(); }, 12));
  const auto cancels = SentBy1<Cancel>(world_, t0);
  EXPECT_EQ(cancels[0].tick, bid_tick + kTc);
  EXPECT_EQ(cancels[0].payload.auction_id, offer.auction_id);
  EXPECT_EQ(cancels[0].payload.team_id, 0);
  // Free again: it answers the next role request.
  const int64_t t1 = world_.tick();
  world_.Inject(3, 0, RoleRequest{3 * kObjectIdStride + 1});
  RunTicks(world_, 3);
  EXPECT_EQ(SentBy1<RoleReply>(world_, t1).size(), 1u);
}

TEST_F(BidderTest, LostAcknowledgmentCancelsAfterTcAndNeverHolds) {
  const int64_t t0 = world_.tick();
  const auto offer = OfferFrom(2, 1, {5, 0, 6}, t0);
  world_.Inject(2, 0, offer);
  RunTicks(world_, 3);
  ASSERT_EQ(SentBy1<Bid>(world_, t0).size(), 1u);
  const int64_t bid_tick = SentBy1<Bid>(world_, t0)[0].tick;
  const Decision decision = DecisionFor(offer, {1, 3});
  world_.Inject(2, 0, decision);
  RunTicks(world_, 3);
  const auto acks = SentBy1<Ack>(world_, t0);
  ASSERT_EQ(acks.size(), 1u);
  EXPECT_EQ(acks[0].to, 2);
  EXPECT_EQ(acks[0].payload.team_id, decision.teams[0].team_id);
  // No Confirm, no lease: never holds, cancels at T_c after the bid.
  bool held = false;
  RunUntil(
      world_,
      [&] {
        held = held || world_.agent(1).holding().has_value();
        return !SentBy1<Cancel>(world_, t0).empty();
      },
      12);
  EXPECT_FALSE(held);
  const auto cancels = SentBy1<Cancel>(world_, t0);
  ASSERT_EQ(cancels.size(), 1u);
  EXPECT_EQ(cancels[0].tick, bid_tick + kTc);
  EXPECT_EQ(cancels[0].to, 0);  // teammates learn it too
  EXPECT_EQ(cancels[0].payload.team_id, decision.teams[0].team_id);
  EXPECT_EQ(world_.agent(1).role(), Role::kExplore);
  // A late Confirm is answered with a Cancel, and does not make it hold.
  const int64_t t1 = world_.tick();
  world_.Inject(2, 1,
                Confirm{offer.auction_id, decision.teams[0].team_id,
                        world_.tick() + 300});
  RunTicks(world_, 3);
  EXPECT_FALSE(world_.agent(1).holding().has_value());
  EXPECT_EQ(SentBy1<Cancel>(world_, t1).size(), 1u);
}

TEST_F(BidderTest, ConfirmedMemberHoldsUntilTheLeaseLapses) {
  const int64_t t0 = world_.tick();
  const auto offer = OfferFrom(2, 1, {5, 0, 6}, t0);
  world_.Inject(2, 0, offer);
  RunTicks(world_, 3);
  const Decision decision = DecisionFor(offer, {1, 3});
  const TeamId team = decision.teams[0].team_id;
  world_.Inject(2, 0, decision);
  RunTicks(world_, 3);
  const int64_t expiry = world_.tick() + 100;
  world_.Inject(2, 1, Confirm{offer.auction_id, team, expiry});
  RunTicks(world_, 2);
  ASSERT_TRUE(world_.agent(1).holding().has_value());
  EXPECT_EQ(world_.agent(1).holding()->partition_ids, (std::vector<int>{0, 1}));
  EXPECT_EQ(world_.agent(1).role(), Role::kCover);
  // The teammate stays in touch; the auctioneer renews nothing.
  while (world_.tick() < expiry) {
    if (world_.tick() % 20 == 0) {
      Heartbeat h;
      h.team_id = team;
      h.in_team = true;
      h.position_m = {5, 4, 6};
      world_.Inject(3, 0, h);
    }
    EXPECT_TRUE(world_.agent(1).holding().has_value()) << world_.tick();
    world_.Step();
  }
  world_.Step();  // drone 1 at the expiry tick
  EXPECT_FALSE(world_.agent(1).holding().has_value());
  RunTicks(world_, 2);
  const auto releases = SentBy1<Release>(world_, t0);
  ASSERT_EQ(releases.size(), 1u);
  EXPECT_EQ(releases[0].payload.team_id, team);
  EXPECT_EQ(world_.agent(1).role(), Role::kExplore);
}

TEST_F(BidderTest, TeammateThatFailsMidTeamIsReleased) {
  const int64_t t0 = world_.tick();
  const auto offer = OfferFrom(2, 1, {5, 0, 6}, t0);
  const TeamId team = JoinConfirmed(offer, {1, 3});
  // The auctioneer keeps renewing; teammate 3 is never heard from again.
  const int64_t confirmed = world_.tick();
  RunUntil(
      world_,
      [&] {
        if (world_.tick() % 20 == 0) {
          Heartbeat h;
          h.leases = {{team, world_.tick() + 300}};
          world_.Inject(2, 0, h);
        }
        return !SentBy1<Release>(world_, t0).empty();
      },
      20);
  const auto releases = SentBy1<Release>(world_, t0);
  ASSERT_EQ(releases.size(), 1u);
  // member_timeout_s = 8 s after the last word of drone 3 (its decision
  // time counts as heard).
  EXPECT_NEAR(static_cast<double>(releases[0].tick - confirmed), 160, 10);
  EXPECT_FALSE(world_.agent(1).holding().has_value());
  EXPECT_EQ(world_.agent(1).role(), Role::kExplore);
}

TEST_F(BidderTest, ObjectsOfAFailedAnnouncerAreTakenOverOnce) {
  // Drone 2 announces two modelled objects. It stops announcing the first
  // (covered) 10 s before it fails; the second is still in its book when it
  // falls silent. Drone 1, the lowest id still heard, plans the second one
  // again and auctions it; the covered one is left alone.
  auto announce = [&](int64_t seq, const geo::Vec2& center) {
    ObjectAnnouncement a;
    a.object_id = 2 * kObjectIdStride + seq;
    a.detected_tick = 1;
    a.center_m = center;
    a.radius_m = 4;
    geo::ObjectModel model;
    model.footprint = geo::BoxFootprint(center, {6, 6}, 0);
    model.height_m = 8;
    model.walls = geo::WallsFromFootprint(model.footprint, model.height_m);
    a.model = model;
    world_.Inject(2, 0, a);
  };
  const ObjectId covered = 2 * kObjectIdStride + 1;
  const ObjectId pending = 2 * kObjectIdStride + 2;
  auto heartbeats = [&](bool from2) {
    if (world_.tick() % 20 != 0) return;
    Heartbeat h;
    h.position_m = {10, 0, 6};
    if (from2) world_.Inject(2, 0, h);
    h.position_m = {-10, 0, 6};
    world_.Inject(3, 0, h);
  };
  announce(1, {15, 15});
  for (int i = 0; i < 300; ++i) {  // 15 s; the covered object is not re-sent
    heartbeats(true);
    if (i % 100 == 0) announce(2, {-15, 15});
    world_.Step();
  }
  const int64_t silent_from = world_.tick();
  RunUntil(
      world_,
      [&] {
        heartbeats(false);
        for (const auto& a : SentBy1<ObjectAnnouncement>(world_, silent_from)) {
          if (a.payload.object_id == pending) return true;
        }
        return false;
      },
      20);
  bool took_pending = false;
  for (const auto& a : SentBy1<ObjectAnnouncement>(world_, silent_from)) {
    EXPECT_NE(a.payload.object_id, covered);
    if (a.payload.object_id == pending) {
      took_pending = true;
      ASSERT_TRUE(a.payload.model.has_value());
      // Not before drone 2 was silent for member_timeout_s = 8 s.
      EXPECT_GE(a.tick - silent_from, 160);
    }
  }
  EXPECT_TRUE(took_pending);
  // Drone 1 now runs Algorithm 1 for it: role requests go out.
  RunTicks(world_, 40);
  EXPECT_FALSE(SentBy1<RoleRequest>(world_, silent_from).empty());
}

TEST_F(BidderTest, MemberCatchesUpWithConstellationsTheLeaderGaveUp) {
  const int64_t t0 = world_.tick();
  auto offer = OfferFrom(2, 1, {5, 0, 6}, t0);
  offer.items.push_back({2, 0, geo::Vec3(13, 0, 6)});
  const TeamId team = JoinConfirmed(offer, {3, 1});
  RunTicks(world_, 3);
  ASSERT_EQ(world_.agent(1).holding()->partition_ids.size(), 3u);
  // The leader skips constellation 1 (so it gave 0 up too, or captured it).
  world_.Inject(3, 1, CaptureAt{team, 1, 0, 0, /*skip=*/true});
  RunTicks(world_, 3);
  ASSERT_TRUE(world_.agent(1).holding().has_value());
  EXPECT_EQ(world_.agent(1).holding()->partition_ids, std::vector<int>{2});
  EXPECT_EQ(world_.agent(1).captures(), 0);
}

TEST_F(BidderTest, LeaderGivesUpAViewpointInsideABuildingItLearntOf) {
  const int64_t t0 = world_.tick();
  const auto offer = OfferFrom(2, 1, {5, 0, 6}, t0);
  JoinConfirmed(offer, {1, 3});
  RunTicks(world_, 3);
  ASSERT_EQ(world_.agent(1).holding()->partition_ids.size(), 2u);
  // A building found meanwhile stands where drone 1's first viewpoint is.
  ObjectAnnouncement a;
  a.object_id = 3 * kObjectIdStride + 1;
  a.detected_tick = world_.tick();
  a.center_m = {5, 0};
  a.radius_m = 3;
  geo::ObjectModel model;
  model.footprint = geo::BoxFootprint({5, 0}, {4, 4}, 0);
  model.height_m = 12;
  model.walls = geo::WallsFromFootprint(model.footprint, model.height_m);
  a.model = model;
  const int64_t found = world_.tick();
  world_.Inject(3, 0, a);
  RunTicks(world_, 5);
  const auto skips = SentBy1<CaptureAt>(world_, found);
  ASSERT_EQ(skips.size(), 1u);
  EXPECT_TRUE(skips[0].payload.skip);
  EXPECT_EQ(skips[0].payload.item_index, 0);
  ASSERT_TRUE(world_.agent(1).holding().has_value());
  EXPECT_EQ(world_.agent(1).holding()->partition_ids, std::vector<int>{1});
  EXPECT_EQ(world_.collisions(), 0);
}

// --- Auctioneer side
// ----------------------------------------------------------

class AuctioneerTest : public ::testing::Test {
 protected:
  explicit AuctioneerTest(Variant variant = Variant::kOB)
      : world_(WorldOptions{}, {Box{geo::Vec2(8, -6), geo::Vec2(18, 6), 10}},
               BaseConfig(variant, 2), 1, 3) {
    world_.SetScriptedPosition(2, {0, -20, 6});
    world_.SetScriptedPosition(3, {-5, -20, 6});
  }
  // Runs until drone 1 has observed the building and asks for roles.
  void BecomeAuctioneer() {
    ASSERT_TRUE(RunUntil(
        world_, [&] { return !SentBy1<RoleRequest>(world_).empty(); }, 400))
        << "drone 1 never finished observing";
    EXPECT_EQ(world_.agent(1).own_objects(), 1);
  }
  // Drone 1 becomes auctioneer, drone 2 (at (0, -20, 6)) bids and
  // acknowledges, and drone 1 holds its own team's constellations.
  void FormTeamWithDrone2(ConstellationOffer& offer, TeamAssignment& team) {
    BecomeAuctioneer();
    ASSERT_TRUE(BidAsDrone2(world_, {0, -20, 6}, 2, offer, team));
    world_.Inject(2, 1, Ack{offer.auction_id, team.team_id});
    ASSERT_TRUE(RunUntil(
        world_, [&] { return world_.agent(1).holding().has_value(); }, 2));
  }
  template <class T>
  std::vector<T> Received(DroneId id) {
    return ReceivedBy<T>(world_, id);
  }
  FakeWorld world_;
};

// Fig. 2 transitions of a drone that finds an object alone: explore ->
// observe (detection) -> explore (constellations computed; Alg. 1 line 8
// while it waits for free drones) -> auction (enough free drones) ->
// cover (its own team confirmed). Times per role add up to the mission.
TEST_F(AuctioneerTest, RoleMachineTransitionsAndRoleTimes) {
  std::vector<Role> seen = {world_.agent(1).role()};
  auto track = [&] {
    if (world_.agent(1).role() != seen.back())
      seen.push_back(world_.agent(1).role());
  };
  ASSERT_TRUE(RunUntil(
      world_,
      [&] {
        track();
        return !SentBy1<RoleRequest>(world_).empty();
      },
      400));
  world_.Inject(2, 1, RoleReply{Role::kExplore, {0, -20, 6}, 0});
  ASSERT_TRUE(RunUntil(
      world_,
      [&] {
        track();
        for (const auto& d : SentBy1<Decision>(world_)) {
          for (const auto& t : d.payload.teams) {
            world_.Inject(2, 1, Ack{d.payload.auction_id, t.team_id});
          }
        }
        if (!SentBy1<ConstellationOffer>(world_).empty() &&
            SentBy1<Decision>(world_).empty() &&
            Received<ConstellationOffer>(2).size()) {
          const auto o = SentBy1<ConstellationOffer>(world_)[0].payload;
          world_.Inject(2, 1, Bid{o.auction_id, 0.1, 0, 0.1, {0, -20, 6}});
        }
        return world_.agent(1).role() == Role::kCover;
      },
      10));
  EXPECT_EQ(seen,
            (std::vector<Role>{Role::kExplore, Role::kObserve, Role::kExplore,
                               Role::kAuction, Role::kCover}));
  const auto& secs = world_.agent(1).role_seconds();
  double total = 0;
  for (double s : secs) total += s;
  EXPECT_NEAR(total, (world_.tick() - 1) * 0.05, 1e-6);
  EXPECT_GT(secs[static_cast<int>(Role::kObserve)], 10);
  EXPECT_GT(secs[static_cast<int>(Role::kAuction)], 0);
}

TEST_F(AuctioneerTest, InsufficientBiddersRequestsEveryTrAndExplores) {
  BecomeAuctioneer();
  const int64_t first = SentBy1<RoleRequest>(world_)[0].tick;
  RunUntil(
      world_, [&] { return SentBy1<RoleRequest>(world_).size() >= 4; }, 12);
  const auto requests = SentBy1<RoleRequest>(world_);
  ASSERT_GE(requests.size(), 4u);
  for (size_t i = 1; i < requests.size(); ++i) {
    EXPECT_EQ(requests[i].tick - requests[i - 1].tick, kTr);
  }
  EXPECT_TRUE(SentBy1<ConstellationOffer>(world_).empty());
  EXPECT_EQ(world_.agent(1).role(), Role::kExplore);
  EXPECT_GE(first, 0);
}

TEST_F(AuctioneerTest, NoBidsBeforeTaClosesTheAuctionAndRetries) {
  BecomeAuctioneer();
  // Drone 2 says it is free (with the auctioneer that makes k = 2).
  world_.Inject(2, 1, RoleReply{Role::kExplore, {0, -20, 6}, 0});
  ASSERT_TRUE(RunUntil(
      world_, [&] { return !SentBy1<ConstellationOffer>(world_).empty(); }, 2));
  const auto offer = SentBy1<ConstellationOffer>(world_)[0];
  EXPECT_EQ(world_.agent(1).role(), Role::kAuction);
  EXPECT_EQ(offer.to, 0);
  EXPECT_FALSE(offer.payload.items.empty());
  // Nobody bids: at T_a the auction closes, and t_r = T_r asks again.
  ASSERT_TRUE(RunUntil(
      world_, [&] { return !SentBy1<Cancel>(world_).empty(); }, 6));
  const auto cancel = SentBy1<Cancel>(world_)[0];
  EXPECT_EQ(cancel.tick, offer.payload.start_tick + kTa);
  EXPECT_EQ(cancel.payload.auction_id, offer.payload.auction_id);
  EXPECT_EQ(world_.agent(1).role(), Role::kExplore);
  RunTicks(world_, 2);
  const auto requests = SentBy1<RoleRequest>(world_, cancel.tick);
  ASSERT_FALSE(requests.empty());
  EXPECT_LE(requests[0].tick, cancel.tick + 1);
}

TEST_F(AuctioneerTest, BidAfterTaIsCancelledAtOnce) {
  BecomeAuctioneer();
  world_.Inject(2, 1, RoleReply{Role::kExplore, {0, -20, 6}, 0});
  ASSERT_TRUE(RunUntil(
      world_, [&] { return !SentBy1<ConstellationOffer>(world_).empty(); }, 2));
  const auto offer = SentBy1<ConstellationOffer>(world_)[0].payload;
  RunUntil(
      world_, [&] { return world_.tick() > offer.start_tick + kTa + 5; }, 10);
  Received<Cancel>(2);
  world_.Inject(2, 1, Bid{offer.auction_id, 1, 0, 1, {0, -20, 6}});
  RunTicks(world_, 3);
  const auto cancels = Received<Cancel>(2);
  ASSERT_EQ(cancels.size(), 1u);
  EXPECT_EQ(cancels[0].auction_id, offer.auction_id);
  EXPECT_TRUE(SentBy1<Decision>(world_).empty());
}

TEST_F(AuctioneerTest, LostAckWithdrawsTheTeamAndReauctions) {
  BecomeAuctioneer();
  world_.Inject(2, 1, RoleReply{Role::kExplore, {0, -20, 6}, 0});
  ASSERT_TRUE(RunUntil(
      world_, [&] { return !SentBy1<ConstellationOffer>(world_).empty(); }, 2));
  const auto offer = SentBy1<ConstellationOffer>(world_)[0].payload;
  world_.Inject(2, 1, Bid{offer.auction_id, 0.1, 0, 0.1, {0, -20, 6}});
  ASSERT_TRUE(RunUntil(
      world_, [&] { return !SentBy1<Decision>(world_).empty(); }, 2));
  const auto decision = SentBy1<Decision>(world_)[0];
  ASSERT_EQ(decision.payload.teams.size(), 1u);
  const TeamAssignment team = decision.payload.teams[0];
  EXPECT_EQ(team.members.size(), 2u);
  // Drone 2 never acknowledges: the team is withdrawn, never confirmed.
  bool held = false;
  ASSERT_TRUE(RunUntil(
      world_,
      [&] {
        held = held || world_.agent(1).holding().has_value();
        for (const auto& c : SentBy1<Cancel>(world_, decision.tick)) {
          if (c.payload.team_id == team.team_id) return true;
        }
        return false;
      },
      6));
  EXPECT_FALSE(held);
  EXPECT_TRUE(SentBy1<Confirm>(world_).empty());
  // Decisions were repeated to the silent member meanwhile.
  EXPECT_GE(SentBy1<Decision>(world_).size(), 2u);
  // And the constellations go up for auction again.
  const int64_t now = world_.tick();
  RunTicks(world_, 3);
  EXPECT_FALSE(SentBy1<RoleRequest>(world_, now - 1).empty());
  EXPECT_EQ(world_.agent(1).role(), Role::kExplore);
}

TEST_F(AuctioneerTest, FailedMemberLeaseLapsesBeforeTheReauction) {
  ConstellationOffer offer;
  TeamAssignment team;
  FormTeamWithDrone2(offer, team);
  if (HasFatalFailure()) return;
  EXPECT_EQ(world_.agent(1).role(), Role::kCover);
  ASSERT_EQ(Received<Confirm>(2).size(), 1u);
  // Drone 2 then fails: silence. Drone 1 releases, stops renewing, and
  // offers the object again only after the last lease it sent ran out.
  // Drone 3 is free and says so.
  const int64_t silent_from = world_.tick();
  ASSERT_TRUE(RunUntil(
      world_,
      [&] {
        if (!Received<RoleRequest>(3).empty()) {
          world_.Inject(3, 1, RoleReply{Role::kExplore, {-5, -20, 6}, 0});
        }
        return SentBy1<ConstellationOffer>(world_, silent_from).size() > 0;
      },
      60));
  const int64_t reoffer =
      SentBy1<ConstellationOffer>(world_, silent_from)[0].tick;
  int64_t last_expiry = 0;
  for (const auto& h : SentBy1<Heartbeat>(world_)) {
    for (const Lease& l : h.payload.leases) {
      if (l.team_id == team.team_id)
        last_expiry = std::max(last_expiry, l.expiry_tick);
    }
  }
  ASSERT_GT(last_expiry, 0);
  EXPECT_GE(reoffer, last_expiry);
  EXPECT_FALSE(SentBy1<Release>(world_, silent_from).empty());
}

// The team gives every constellation up, saying what blocked them: once
// nothing of the object is pending, drone 1 plans those walls again with
// the seen points as pillars among the surroundings.
TEST_F(AuctioneerTest, ReplanOfGivenUpConstellationsAvoidsWhatBlockedThem) {
  ConstellationOffer offer;
  TeamAssignment team;
  FormTeamWithDrone2(offer, team);
  if (HasFatalFailure()) return;
  const size_t computes = world_.compute_requests().size();
  const std::vector<geo::Vec2> seen = {geo::Vec2(30, 0), geo::Vec2(30, 4)};
  for (int i = 0; i < static_cast<int>(team.partitions.size()); ++i) {
    world_.Inject(team.members.front() == 1 ? 2 : team.members.front(), 0,
                  CaptureAt{team.team_id, i, 0, 0, /*skip=*/true, seen});
  }
  ASSERT_TRUE(RunUntil(
      world_, [&] { return world_.compute_requests().size() > computes; }, 10));
  const ComputeRequest& replan = world_.compute_requests().back();
  EXPECT_FALSE(replan.wall_indices.empty());
  int pillars = 0;
  for (const geo::ObjectModel& other : replan.others) {
    geo::Vec2 c = geo::Vec2::Zero();
    for (const geo::Vec2& v : other.footprint) c += v;
    c /= static_cast<double>(other.footprint.size());
    for (const geo::Vec2& q : seen) pillars += (c - q).norm() < 1e-6;
  }
  EXPECT_EQ(pillars, 2);
}

// AD sharing: drone 1 covers a long building with drone 2 when two more
// drones become free. It asks its team to give the tail back, offers the
// tail only after drone 2 said it gave it up, and never offers what a
// member still holds.
class ShareTest : public ::testing::Test {
 protected:
  ShareTest()
      : world_(WorldOptions{}, {Box{geo::Vec2(8, -20), geo::Vec2(14, 20), 10}},
               BaseConfig(Variant::kAD, 2), 1, 4) {
    world_.SetScriptedPosition(2, {0, -25, 6});
    world_.SetScriptedPosition(3, {-5, -25, 6});
    world_.SetScriptedPosition(4, {-10, -25, 6});
  }
  template <class T>
  std::vector<T> Received(DroneId id) {
    return ReceivedBy<T>(world_, id);
  }
  FakeWorld world_;
};

TEST_F(ShareTest, LongQueueIsSharedOnlyAfterTheMembersGaveItBack) {
  ASSERT_TRUE(RunUntil(
      world_, [&] { return !SentBy1<RoleRequest>(world_).empty(); }, 400));
  ConstellationOffer offer;
  TeamAssignment team;
  ASSERT_TRUE(BidAsDrone2(world_, {0, -25, 6}, 8, offer, team));
  const int all = static_cast<int>(team.partitions.size());
  ASSERT_GE(all, 8) << "the building should give a long queue";
  world_.Inject(2, 1, Ack{offer.auction_id, team.team_id});
  ASSERT_TRUE(RunUntil(
      world_, [&] { return world_.agent(1).holding().has_value(); }, 2));
  Received<RoleRequest>(3);

  // Drones 3 and 4 are free and answer the covering auctioneer.
  const int64_t covering_from = world_.tick();
  int keep = 0;
  auto member2 = [&](int holds) {
    if (world_.tick() % 10 != 0) return;
    Heartbeat h;
    h.position_m = {0, -25, 6};
    h.role = Role::kCover;
    h.team_id = team.team_id;
    h.in_team = true;
    h.team_items = holds;
    world_.Inject(2, 0, h);
  };
  // Drones 3 and 4 say they are free whenever drone 1 asks.
  auto free34 = [&] {
    if (Received<RoleRequest>(3).empty()) return;
    world_.Inject(3, 1, RoleReply{Role::kExplore, {-5, -25, 6}, 0});
    world_.Inject(4, 1, RoleReply{Role::kExplore, {-10, -25, 6}, 0});
  };
  ASSERT_TRUE(RunUntil(
      world_,
      [&] {
        member2(all);
        free34();
        for (const auto& h : SentBy1<Heartbeat>(world_, covering_from)) {
          for (const Lease& l : h.payload.leases) {
            if (l.team_id == team.team_id && l.keep_items > 0)
              keep = l.keep_items;
          }
        }
        return keep > 0;
      },
      10));
  EXPECT_EQ(world_.agent(1).role(), Role::kCover);
  // Two teams share the rest: about half stays with the team.
  EXPECT_LE(keep, all / 2 + 1);
  EXPECT_GE(all - keep, 4);
  RunTicks(world_, 2);
  ASSERT_TRUE(world_.agent(1).holding().has_value());
  EXPECT_LE(static_cast<int>(world_.agent(1).holding()->partition_ids.size()),
            keep);
  // Drone 2 has not answered: nothing is offered for a long while.
  const int64_t asked = world_.tick();
  RunUntil(
      world_,
      [&] {
        member2(all);
        free34();
        return false;
      },
      10);
  EXPECT_TRUE(SentBy1<ConstellationOffer>(world_, asked).empty());
  // It gives the tail back: the tail (and only the tail) goes on offer.
  const int64_t gave = world_.tick();
  ASSERT_TRUE(RunUntil(
      world_,
      [&] {
        member2(keep);
        free34();
        return !SentBy1<ConstellationOffer>(world_, gave).empty();
      },
      10));
  const auto tail = SentBy1<ConstellationOffer>(world_, gave)[0].payload;
  std::set<int> held;
  for (int i = 0; i < keep; ++i) held.insert(team.partitions[i].id);
  EXPECT_EQ(static_cast<int>(tail.items.size()), all - keep);
  for (const OfferedItem& item : tail.items) {
    EXPECT_FALSE(held.contains(item.partition_id)) << item.partition_id;
  }
  // The covering auctioneer does not bid for them itself.
  EXPECT_EQ(world_.agent(1).role(), Role::kCover);
  EXPECT_EQ(world_.double_holdings(), 0);
}

TEST_F(BidderTest, MemberGivesBackTheTailItIsAskedFor) {
  const int64_t t0 = world_.tick();
  auto offer = OfferFrom(2, 1, {5, 0, 6}, t0);
  for (int i = 2; i < 8; ++i) {
    offer.items.push_back(
        {i, 0, geo::Vec3(5, 0, 6) + geo::Vec3(4.0 * i, 0, 0)});
  }
  const TeamId team = JoinConfirmed(offer, {1, 3});
  RunTicks(world_, 3);
  ASSERT_TRUE(world_.agent(1).holding().has_value());
  EXPECT_EQ(world_.agent(1).holding()->partition_ids.size(), 8u);
  Heartbeat h;
  h.leases = {{team, world_.tick() + 300, 3}};
  world_.Inject(2, 0, h);
  const int64_t asked = world_.tick();
  RunTicks(world_, 3);
  ASSERT_TRUE(world_.agent(1).holding().has_value());
  EXPECT_EQ(world_.agent(1).holding()->partition_ids,
            (std::vector<int>{0, 1, 2}));
  // Its heartbeats say so.
  RunTicks(world_, 20);
  const auto beats = SentBy1<Heartbeat>(world_, asked);
  ASSERT_FALSE(beats.empty());
  EXPECT_EQ(beats.back().payload.team_items, 3);
  EXPECT_TRUE(beats.back().payload.in_team);
  // A later, larger keep does not take back what was given up.
  h.leases = {{team, world_.tick() + 300, 6}};
  world_.Inject(2, 0, h);
  RunTicks(world_, 3);
  EXPECT_EQ(world_.agent(1).holding()->partition_ids.size(), 3u);
}

}  // namespace
}  // namespace simcov::agent
