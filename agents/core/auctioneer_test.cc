#include "agents/core/auctioneer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <optional>
#include <set>
#include <vector>

namespace simcov::agent {
namespace {

class FakeHost : public Auctioneer::Host {
 public:
  TeamStatus team_status() const override { return status; }
  std::optional<ObjectId> observed_object() const override {
    return std::nullopt;
  }
  void HeartbeatNow() override { ++heartbeats_asked; }

  TeamStatus status;
  int heartbeats_asked = 0;
};

constexpr DroneId kSelf = 1;
constexpr ObjectId kObject = kSelf * kObjectIdStride + 1;
constexpr AuctionId kFirstAuction = kSelf * kAuctionIdStride + 1;

struct Harness {
  explicit Harness(Variant variant = Variant::kOB, int num_drones = 4)
      : ctx(MakeConfig(variant, num_drones)),
        roles(ctx.config,
              [this] {
                return RoleMachine::Activity{
                    .in_team = host.status.member,
                    .team_confirmed = host.status.confirmed,
                    .auctioning = auctioneer.auctioning(),
                    .fp_leader = FpLeader(ctx.config, ctx.failed) == kSelf};
              }),
        nav(ctx),
        auctioneer(ctx, roles, nav, host) {
    ctx.tick = 0;
    ctx.self.position_m = geo::Vec3(0, 0, 6);
  }
  static Config MakeConfig(Variant variant, int num_drones) {
    Config c;
    c.id = kSelf;
    c.k = 2;
    c.num_drones = num_drones;
    c.variant = variant;
    c.area_min_m = geo::Vec2(-100, -100);
    c.area_max_m = geo::Vec2(100, 100);
    return c;
  }
  int64_t Ticks(double s) const { return ctx.config.Ticks(s); }

  // A box of `walls` walls planned with one constellation per wall, k = 2.
  void AddObject(int walls = 3) {
    geo::ObjectModel model;
    model.footprint = {{20, -5}, {30, -5}, {30, 5}, {20, 5}};
    model.height_m = 10;
    ConstellationPlan plan;
    plan.k = 2;
    plan.delta_px_per_m = 200;
    for (int w = 0; w < walls; ++w) {
      Partition p;
      p.id = w;
      p.surface_index = w;
      p.viewpoints = {{geo::Vec3(15, 2.0 * w, 6), 0, 0},
                      {geo::Vec3(15, 2.0 * w + 4, 6), 0, 0}};
      plan.partitions.push_back(p);
    }
    Do([&] { auctioneer.AddObservedObject(kObject, model, plan); });
  }
  template <typename F>
  TickOutput Do(F f) {
    TickOutput out;
    ctx.out = &out;
    f();
    ctx.out = nullptr;
    return out;
  }
  // One tick of the auctioneer, in the agent's order.
  TickOutput Tick() {
    ++ctx.tick;
    return Do([&] {
      auctioneer.RunLedgers();
      auctioneer.AdoptOrphans();
      auctioneer.ReplanSkipped();
      auctioneer.Run();
    });
  }
  // Ticks until `pred(out)` holds, at most `max` ticks; the output then.
  template <typename P>
  std::optional<TickOutput> TickUntil(P pred, int max = 1000) {
    for (int i = 0; i < max; ++i) {
      TickOutput out = Tick();
      if (pred(out)) return out;
    }
    return std::nullopt;
  }
  // Role request, a reply from each of `repliers`, and the offer.
  void OpenAuction(const std::vector<DroneId>& repliers) {
    ASSERT_TRUE(TickUntil(Has<RoleRequest>));
    Do([&] {
      for (DroneId d : repliers) auctioneer.OnRoleReply(d, RoleReply{});
    });
    ASSERT_TRUE(TickUntil(Has<ConstellationOffer>));
  }

  template <typename T>
  static std::vector<std::pair<DroneId, T>> Sent(const TickOutput& out) {
    std::vector<std::pair<DroneId, T>> found;
    for (const Envelope& e : out.outbox) {
      if (const T* m = std::get_if<T>(&e.payload)) found.push_back({e.to, *m});
    }
    return found;
  }
  template <typename T>
  static bool Has(const TickOutput& out) {
    return !Sent<T>(out).empty();
  }

  AgentContext ctx;
  FakeHost host;
  RoleMachine roles;
  Motion nav;
  Auctioneer auctioneer;
};

TEST(AuctioneerTest, WithKBidsItDecidesAndSendsTheDecision) {
  Harness h;
  h.AddObject(3);
  EXPECT_EQ(h.auctioneer.own_objects(), 1);
  EXPECT_DOUBLE_EQ(h.auctioneer.OwnLoadS(), 3 * h.ctx.config.load_per_item_s);
  const std::optional<TickOutput> request =
      h.TickUntil(Harness::Has<RoleRequest>);
  ASSERT_TRUE(request);
  EXPECT_EQ(h.ctx.tick, 1);  // at once (t_r = T_r)
  EXPECT_EQ(Harness::Sent<RoleRequest>(*request)[0].second.object_id, kObject);
  h.Do([&] { h.auctioneer.OnRoleReply(2, RoleReply{}); });
  const int64_t requested = h.ctx.tick;
  const std::optional<TickOutput> offer =
      h.TickUntil(Harness::Has<ConstellationOffer>);
  ASSERT_TRUE(offer);
  EXPECT_EQ(h.ctx.tick, requested + h.Ticks(h.ctx.config.role_reply_window_s));
  const ConstellationOffer o =
      Harness::Sent<ConstellationOffer>(*offer)[0].second;
  EXPECT_EQ(o.auction_id, kFirstAuction);
  EXPECT_EQ(o.items.size(), 3u);  // OB: the whole object
  EXPECT_EQ(h.roles.role(), Role::kAuction);
  EXPECT_TRUE(h.auctioneer.auctioning());

  // With its own bid, one more makes k = 2: decide at the next tick.
  h.Do([&] {
    h.auctioneer.OnBid(2, Bid{kFirstAuction, 3, 0, 3, geo::Vec3(10, 0, 6)});
  });
  const TickOutput decided = h.Tick();
  const auto decisions = Harness::Sent<Decision>(decided);
  ASSERT_EQ(decisions.size(), 1u);
  EXPECT_EQ(decisions[0].first, 0);  // broadcast: losers learn it too
  const Decision& d = decisions[0].second;
  EXPECT_EQ(d.auction_id, kFirstAuction);
  EXPECT_EQ(d.object_id, kObject);
  ASSERT_EQ(d.teams.size(), 1u);
  EXPECT_EQ(d.teams[0].team_id, kFirstAuction * kMaxTeamsPerAuction);
  EXPECT_EQ(
      std::set<DroneId>(d.teams[0].members.begin(), d.teams[0].members.end()),
      (std::set<DroneId>{1, 2}));
  EXPECT_EQ(d.teams[0].partitions.size(), 3u);
  EXPECT_EQ(d.object_footprint.size(), 4u);
  // The auctioneer is in the team: the decision comes back to it too.
  ASSERT_EQ(h.ctx.self_queue.size(), 1u);
  EXPECT_TRUE(std::holds_alternative<Decision>(h.ctx.self_queue[0].payload));
}

TEST(AuctioneerTest, ConfirmsATeamOnceEveryMemberAcknowledged) {
  Harness h;
  h.AddObject(3);
  h.OpenAuction({2});
  h.Do([&] {
    h.auctioneer.OnBid(2, Bid{kFirstAuction, 3, 0, 3, geo::Vec3(10, 0, 6)});
  });
  h.Tick();
  const TeamId team = kFirstAuction * kMaxTeamsPerAuction;
  EXPECT_TRUE(Harness::Sent<Confirm>(h.Do([&] {
                h.auctioneer.OnAck(2, Ack{kFirstAuction, team});
              })).empty());
  h.ctx.self_queue.clear();
  const TickOutput confirmed = h.Do([&] {
    h.auctioneer.OnAck(kSelf, Ack{kFirstAuction, team});
  });
  const auto confirms = Harness::Sent<Confirm>(confirmed);
  ASSERT_EQ(confirms.size(), 1u);  // to drone 2; its own one loops back
  EXPECT_EQ(confirms[0].first, 2);
  const int64_t expiry = h.ctx.tick + h.Ticks(h.ctx.config.lease_s);
  EXPECT_EQ(confirms[0].second.lease_expiry_tick, expiry);
  ASSERT_EQ(h.ctx.self_queue.size(), 1u);
  // Nothing is free any more: no new offer; the lease is renewed.
  EXPECT_DOUBLE_EQ(h.auctioneer.OwnLoadS(), 0);
  h.Tick();
  EXPECT_FALSE(h.auctioneer.auctioning());  // every team confirmed
  const std::vector<Lease> leases = h.auctioneer.RenewLeases();
  ASSERT_EQ(leases.size(), 1u);
  EXPECT_EQ(leases[0].team_id, team);
  EXPECT_EQ(leases[0].expiry_tick, h.ctx.tick + h.Ticks(h.ctx.config.lease_s));
}

TEST(AuctioneerTest, FewerThanKBidsAtTaCancelsAndAsksAgainAtOnce) {
  Harness h;
  h.AddObject(3);
  h.OpenAuction({2});
  const int64_t started = h.ctx.tick;
  const std::optional<TickOutput> cancel = h.TickUntil(Harness::Has<Cancel>);
  ASSERT_TRUE(cancel);
  EXPECT_EQ(h.ctx.tick, started + h.Ticks(h.ctx.config.t_a_s));
  EXPECT_EQ(Harness::Sent<Cancel>(*cancel)[0].second.auction_id, kFirstAuction);
  EXPECT_EQ(Harness::Sent<Cancel>(*cancel)[0].second.team_id, 0);
  EXPECT_FALSE(h.auctioneer.auctioning());
  EXPECT_EQ(h.roles.role(), Role::kExplore);
  // Alg. 1 line 28: t_r <- T_r, the next role request follows at once.
  const TickOutput next = h.Tick();
  EXPECT_TRUE(Harness::Has<RoleRequest>(next));
  // A bid for the closed auction is cancelled at once.
  const auto late = Harness::Sent<Cancel>(h.Do([&] {
    h.auctioneer.OnBid(3, Bid{kFirstAuction, 1, 0, 1, geo::Vec3::Zero()});
  }));
  ASSERT_EQ(late.size(), 1u);
  EXPECT_EQ(late[0].first, 3);
}

TEST(AuctioneerTest, TooFewFreeDronesMeansNoAuctionAndARequestEveryTr) {
  Harness h;
  h.AddObject(3);
  ASSERT_TRUE(h.TickUntil(Harness::Has<RoleRequest>));
  const int64_t first = h.ctx.tick;
  // Nobody answers: only the auctioneer itself is free (1 < k).
  const std::optional<TickOutput> second = h.TickUntil([](const TickOutput& o) {
    EXPECT_FALSE(Harness::Has<ConstellationOffer>(o));
    return Harness::Has<RoleRequest>(o);
  });
  ASSERT_TRUE(second);
  EXPECT_EQ(h.ctx.tick, first + h.Ticks(h.ctx.config.t_r_s));
  EXPECT_EQ(h.roles.role(), Role::kExplore);
}

// Confirms a team of drones 1 and 2 for the whole object; returns the tick
// of the acknowledgments.
int64_t ConfirmTeam(Harness& h) {
  h.AddObject(3);
  h.OpenAuction({2});
  h.Do([&] {
    h.auctioneer.OnBid(2, Bid{kFirstAuction, 3, 0, 3, geo::Vec3(10, 0, 6)});
  });
  h.Tick();
  const TeamId team = kFirstAuction * kMaxTeamsPerAuction;
  h.Do([&] {
    h.auctioneer.OnAck(2, Ack{kFirstAuction, team});
    h.auctioneer.OnAck(kSelf, Ack{kFirstAuction, team});
  });
  const int64_t acked = h.ctx.tick;
  h.ctx.self_queue.clear();
  h.Tick();
  return acked;
}

TEST(AuctioneerTest, ATeamThatReportsEveryConstellationCoversTheObject) {
  Harness h;
  ConfirmTeam(h);
  const TeamId team = kFirstAuction * kMaxTeamsPerAuction;
  h.Do([&] { h.auctioneer.OnRelease(2, Release{team, 3, {}}); });
  const TickOutput out = h.Tick();
  const auto announced = Harness::Sent<ObjectAnnouncement>(out);
  ASSERT_EQ(announced.size(), 1u);
  EXPECT_EQ(announced[0].second.object_id, kObject);
  EXPECT_TRUE(announced[0].second.covered);
  EXPECT_TRUE(h.ctx.covered.contains(kObject));
  EXPECT_EQ(h.auctioneer.own_objects(), 0);
  EXPECT_TRUE(h.auctioneer.RenewLeases().empty());
}

TEST(AuctioneerTest, ASilentMembersConstellationsAreOfferedOnlyAfterItsLease) {
  Harness h;
  const int64_t acked = ConfirmTeam(h);
  const int64_t expiry =
      h.auctioneer.RenewLeases().front().expiry_tick;  // renewed now
  // Drone 2 is never heard again.
  int64_t stopped = -1, requested = -1;
  for (int i = 0; i < 2000 && requested < 0; ++i) {
    const TickOutput out = h.Tick();
    if (stopped < 0 && h.auctioneer.RenewLeases().empty()) stopped = h.ctx.tick;
    if (Harness::Has<RoleRequest>(out)) requested = h.ctx.tick;
  }
  // Heard last when it acknowledged.
  EXPECT_EQ(stopped, acked + h.Ticks(h.ctx.config.member_timeout_s) + 1);
  // Renewed until it stopped (RenewLeases above extended the lease), so the
  // last expiry sent lies a lease after the last renewal.
  ASSERT_GT(requested, 0);
  EXPECT_GE(requested, expiry);
  EXPECT_EQ(requested, stopped - 1 + h.Ticks(h.ctx.config.lease_s));
  EXPECT_DOUBLE_EQ(h.auctioneer.OwnLoadS(), 3 * h.ctx.config.load_per_item_s);
}

TEST(AuctioneerTest, AGivenUpConstellationIsPlannedAgainForItsWall) {
  Harness h;
  ConfirmTeam(h);
  const TeamId team = kFirstAuction * kMaxTeamsPerAuction;
  // The team gave its second constellation (wall 1) up, then finished.
  h.Do([&] { h.auctioneer.NoteSkipped(team, 1, {geo::Vec2(15, 3)}); });
  h.Do([&] { h.auctioneer.OnRelease(2, Release{team, 3, {1}}); });
  std::optional<ComputeRequest> replan;
  for (int i = 0; i < 5 && !replan; ++i) {
    const TickOutput out = h.Tick();
    if (!out.compute_requests.empty()) replan = out.compute_requests[0];
  }
  ASSERT_TRUE(replan);
  EXPECT_EQ(replan->object_id, kObject);
  EXPECT_EQ(replan->wall_indices, std::vector<int>{1});
  EXPECT_DOUBLE_EQ(replan->fixed_delta_px_per_m, 200);
  // The seen point is a pillar among the surroundings.
  ASSERT_EQ(replan->others.size(), 1u);
  EXPECT_EQ(replan->others[0].footprint.size(), 8u);
  EXPECT_FALSE(h.ctx.covered.contains(kObject));
  EXPECT_EQ(h.auctioneer.own_objects(), 1);

  // The new constellation is free for the next auction.
  ComputeResult r;
  r.request_id = replan->request_id;
  r.ok = true;
  Partition p;
  p.surface_index = 1;
  p.viewpoints = {{geo::Vec3(15, 0, 6), 0, 0}, {geo::Vec3(15, 4, 6), 0, 0}};
  r.plan.partitions = {p};
  h.Do([&] { h.auctioneer.OnComputeResult(r); });
  EXPECT_DOUBLE_EQ(h.auctioneer.OwnLoadS(), h.ctx.config.load_per_item_s);
}

TEST(AuctioneerTest, TheYoungerOfTwoAuctionsShortOfBidsYields) {
  Harness h;
  h.AddObject(3);
  h.OpenAuction({2});
  ConstellationOffer older;
  older.auction_id = 2 * kAuctionIdStride + 1;
  older.start_tick = h.ctx.tick - 5;
  older.items = {{0, 0, geo::Vec3(30, 0, 6)}};
  const auto cancels =
      Harness::Sent<Cancel>(h.Do([&] { h.auctioneer.OnOffer(2, older); }));
  ASSERT_EQ(cancels.size(), 1u);
  EXPECT_EQ(cancels[0].second.auction_id, kFirstAuction);
  EXPECT_FALSE(h.auctioneer.auctioning());
  EXPECT_EQ(h.roles.role(), Role::kExplore);
  // A younger offer does not close it.
  Harness g;
  g.AddObject(3);
  g.OpenAuction({2});
  ConstellationOffer younger = older;
  younger.start_tick = g.ctx.tick + 5;
  EXPECT_TRUE(g.Do([&] { g.auctioneer.OnOffer(2, younger); }).outbox.empty());
  EXPECT_TRUE(g.auctioneer.auctioning());
}

// FP, k = 2, five drones: teams {1, 2} and {3, 4}, drone 5 left over.
// Drone 2 fails before it acknowledged: the leader withdraws the decision
// and offers the object to its new team, {1, 5}.
TEST(AuctioneerTest, AnFpLeaderWhoseMemberFailsOffersTheObjectToItsNewTeam) {
  Harness h(Variant::kFP, 5);
  h.AddObject();
  const auto first = h.TickUntil(Harness::Has<Decision>);
  ASSERT_TRUE(first);
  const Decision d = Harness::Sent<Decision>(*first).front().second;
  ASSERT_EQ(d.teams.size(), 1u);
  std::vector<DroneId> members = d.teams[0].members;
  std::sort(members.begin(), members.end());
  EXPECT_EQ(members, (std::vector<DroneId>{1, 2}));
  h.ctx.failed.insert(2);
  bool cancelled = false;
  const auto next = h.TickUntil([&](const TickOutput& out) {
    cancelled = cancelled || Harness::Has<Cancel>(out);
    return Harness::Has<Decision>(out);
  });
  ASSERT_TRUE(next);
  EXPECT_TRUE(cancelled);
  members = Harness::Sent<Decision>(*next).front().second.teams[0].members;
  std::sort(members.begin(), members.end());
  EXPECT_EQ(members, (std::vector<DroneId>{1, 5}));
  EXPECT_EQ(h.auctioneer.own_objects(), 1);
}

// FP, four drones: drone 2 fails and its leader, alone now, leads no team.
// It gives the object up, announcing it released with its model.
TEST(AuctioneerTest, AnFpDroneThatLeadsNoTeamGivesItsObjectsUp) {
  Harness h(Variant::kFP, 4);
  h.AddObject();
  ASSERT_TRUE(h.TickUntil(Harness::Has<Decision>));
  h.ctx.failed.insert(2);
  const auto out = h.TickUntil([](const TickOutput& out) {
    for (const auto& [to, a] : Harness::Sent<ObjectAnnouncement>(out)) {
      if (a.released) return true;
    }
    return false;
  });
  ASSERT_TRUE(out);
  const auto announced = Harness::Sent<ObjectAnnouncement>(*out);
  EXPECT_EQ(announced.front().second.object_id, kObject);
  EXPECT_TRUE(announced.front().second.model.has_value());
  EXPECT_EQ(h.auctioneer.own_objects(), 0);
  EXPECT_FALSE(h.auctioneer.auctioning());
}

// FP: an object given up by drone 3 is taken over by the lowest-id leader
// (drone 1 here), which asks Compute for it; a drone that leads no team
// does not.
TEST(AuctioneerTest, TheLowestFpLeaderTakesOverAnObjectGivenUp) {
  static constexpr ObjectId kTheirs = 3 * kObjectIdStride + 1;
  auto give_up = [](Harness& h) {
    KnownObject& k = h.ctx.known[kTheirs];
    k.id = kTheirs;
    geo::ObjectModel model;
    model.footprint = {{20, -5}, {30, -5}, {30, 5}, {20, 5}};
    model.height_m = 10;
    k.model = model;
    k.has_model = true;
    k.announced_by = 3;
    k.released = true;
    for (DroneId d : {2, 3, 4}) h.ctx.peers[d].heard_tick = h.ctx.tick;
  };
  auto asks = [](Harness& h) {
    for (int i = 0; i < h.Ticks(2 * h.ctx.config.message_period_s); ++i) {
      for (DroneId d : {2, 3, 4}) h.ctx.peers[d].heard_tick = h.ctx.tick;
      const TickOutput out = h.Tick();
      for (const ComputeRequest& r : out.compute_requests) {
        if (r.object_id == kTheirs) return true;
      }
    }
    return false;
  };
  Harness leader(Variant::kFP, 4);
  give_up(leader);
  EXPECT_TRUE(asks(leader));
  Harness alone(Variant::kFP, 4);
  alone.ctx.failed.insert(2);  // drone 1 leads no team
  give_up(alone);
  EXPECT_FALSE(asks(alone));
}

}  // namespace
}  // namespace simcov::agent
