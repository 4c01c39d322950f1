#include "agents/core/team_member.h"

#include <gtest/gtest.h>

#include <optional>
#include <vector>

namespace simcov::agent {
namespace {

class FakeHost : public TeamMember::Host {
 public:
  double OwnLoadS() const override { return load_s; }
  void NoteSkipped(TeamId team, int item_index,
                   const std::vector<geo::Vec2>&) override {
    skipped.push_back({team, item_index});
  }
  bool auctioning() const override { return false; }
  bool observing() const override { return false; }

  double load_s = 0;
  std::vector<std::pair<TeamId, int>> skipped;
};

constexpr DroneId kSelf = 1;
constexpr DroneId kLeader = 2;
constexpr DroneId kAuctioneer = 5;
constexpr AuctionId kAuction = kAuctioneer * kAuctionIdStride + 1;
constexpr TeamId kTeam = kAuction * kMaxTeamsPerAuction;
constexpr ObjectId kObject = kAuctioneer * kObjectIdStride + 1;

struct Harness {
  Harness()
      : ctx(MakeConfig()),
        roles(ctx.config,
              [this] {
                return RoleMachine::Activity{
                    .in_team = member.in_team(),
                    .team_confirmed = member.confirmed(),
                    .bidding = member.bidding()};
              }),
        nav(ctx),
        member(ctx, roles, nav, host) {
    ctx.tick = 100;
    ctx.self.position_m = geo::Vec3(0, 0, 6);
  }
  static Config MakeConfig() {
    Config c;
    c.id = kSelf;
    c.k = 2;
    c.num_drones = 5;
    c.variant = Variant::kOB;
    c.area_min_m = geo::Vec2(-100, -100);
    c.area_max_m = geo::Vec2(100, 100);
    return c;
  }
  // Runs `f` as part of a step at the current tick; returns its output.
  template <typename F>
  TickOutput Do(F f) {
    TickOutput out;
    ctx.out = &out;
    f();
    ctx.out = nullptr;
    return out;
  }
  // One tick of the member's own work: timers and, in a team, its step.
  TickOutput Tick() {
    ++ctx.tick;
    return Do([&] {
      member.RunTimers();
      if (member.in_team()) member.Step();
    });
  }
  // Partition `id` with this drone's viewpoint (index 1) at `vp`.
  static Partition Part(int id, const geo::Vec3& vp) {
    Partition p;
    p.id = id;
    p.viewpoints = {{vp + geo::Vec3(-4, 0, 0), 0, 0}, {vp, 0, 0}};
    return p;
  }
  Decision MakeDecision() const {
    Decision d;
    d.auction_id = kAuction;
    d.object_id = kObject;
    d.teams = {{kTeam,
                {kLeader, kSelf},
                {Part(7, geo::Vec3(10, 0, 6)), Part(8, geo::Vec3(20, 0, 6))},
                200}};
    return d;
  }
  // Bid, placed and confirmed in the team of MakeDecision().
  void JoinConfirmed() {
    ConstellationOffer offer;
    offer.auction_id = kAuction;
    offer.object_id = kObject;
    offer.items = {{7, 0, geo::Vec3(10, 0, 6)}};
    Do([&] {
      member.OnOffer(kAuctioneer, offer);
      member.MaybeBid();
    });
    Do([&] { member.OnDecision(kAuctioneer, MakeDecision()); });
    Do([&] {
      member.OnConfirm(kAuctioneer, Confirm{kAuction, kTeam, ctx.tick + 300});
    });
  }

  AgentContext ctx;
  FakeHost host;
  RoleMachine roles;
  Motion nav;
  TeamMember member;
};

template <typename T>
std::vector<std::pair<DroneId, T>> Sent(const TickOutput& out) {
  std::vector<std::pair<DroneId, T>> found;
  for (const Envelope& e : out.outbox) {
    if (const T* m = std::get_if<T>(&e.payload)) found.push_back({e.to, *m});
  }
  return found;
}

TEST(TeamMemberTest, BidsOnceInTheBestOfferedAuction) {
  Harness h;
  h.host.load_s = 10;
  ConstellationOffer near, far;
  near.auction_id = kAuction;
  near.items = {{0, 0, geo::Vec3(30, 40, 6)}};  // 50 m: 10 s at 5 m/s
  far.auction_id = 3 * kAuctionIdStride + 1;
  far.items = {{0, 0, geo::Vec3(0, 100, 6)}};
  const TickOutput out = h.Do([&] {
    h.member.OnOffer(3, far);
    h.member.OnOffer(kAuctioneer, near);
    h.member.MaybeBid();
  });
  const auto bids = Sent<Bid>(out);
  ASSERT_EQ(bids.size(), 1u);
  EXPECT_EQ(bids[0].first, kAuctioneer);
  EXPECT_EQ(bids[0].second.auction_id, kAuction);
  EXPECT_NEAR(bids[0].second.eta_s, 10, 1e-6);
  EXPECT_DOUBLE_EQ(bids[0].second.load_s, 10);
  EXPECT_NEAR(bids[0].second.cost_s, 20, 1e-6);
  EXPECT_TRUE(h.member.bidding());
  // A bidder bids nowhere else and answers no role request.
  const TickOutput again = h.Do([&] {
    h.member.OnOffer(3, far);
    h.member.OnRoleRequest(3, RoleRequest{});
    h.member.MaybeBid();
  });
  EXPECT_TRUE(again.outbox.empty());
}

TEST(TeamMemberTest, ABidWithoutDecisionIsCancelledAfterTc) {
  Harness h;
  ConstellationOffer offer;
  offer.auction_id = kAuction;
  offer.items = {{0, 0, geo::Vec3(10, 0, 6)}};
  h.Do([&] {
    h.member.OnOffer(kAuctioneer, offer);
    h.member.MaybeBid();
  });
  const int64_t tc = h.ctx.config.Ticks(h.ctx.config.t_c_s);
  for (int64_t i = 1; i < tc; ++i) {
    EXPECT_TRUE(Sent<Cancel>(h.Tick()).empty()) << i;
  }
  const auto cancels = Sent<Cancel>(h.Tick());
  ASSERT_EQ(cancels.size(), 1u);
  EXPECT_EQ(cancels[0].first, 0);  // broadcast
  EXPECT_EQ(cancels[0].second.auction_id, kAuction);
  EXPECT_FALSE(h.member.bidding());
}

TEST(TeamMemberTest, AcknowledgesItsPlaceAndHoldsOnceConfirmed) {
  Harness h;
  ConstellationOffer offer;
  offer.auction_id = kAuction;
  offer.items = {{7, 0, geo::Vec3(10, 0, 6)}};
  h.Do([&] {
    h.member.OnOffer(kAuctioneer, offer);
    h.member.MaybeBid();
  });
  const auto acks = Sent<Ack>(
      h.Do([&] { h.member.OnDecision(kAuctioneer, h.MakeDecision()); }));
  ASSERT_EQ(acks.size(), 1u);
  EXPECT_EQ(acks[0].first, kAuctioneer);
  EXPECT_EQ(acks[0].second.team_id, kTeam);
  EXPECT_TRUE(h.member.in_team());
  EXPECT_FALSE(h.member.holding().has_value());  // not before the Confirm
  const TickOutput out = h.Do([&] {
    h.member.OnConfirm(kAuctioneer, Confirm{kAuction, kTeam, h.ctx.tick + 50});
  });
  ASSERT_EQ(out.role_changes.size(), 1u);
  EXPECT_EQ(out.role_changes[0].to, Role::kCover);
  ASSERT_TRUE(h.member.holding().has_value());
  EXPECT_EQ(h.member.holding()->partition_ids, (std::vector<int>{7, 8}));
  EXPECT_EQ(h.member.holding()->object_id, kObject);
  const TeamStatus s = h.member.status();
  EXPECT_EQ(s.team_id, kTeam);
  EXPECT_TRUE(s.member && s.confirmed);
  EXPECT_EQ(s.limit, 2);
}

TEST(TeamMemberTest, LetsGoWhenTheLeaseRunsOut) {
  Harness h;
  h.JoinConfirmed();
  const int64_t expiry = h.ctx.tick + 300;
  bool released = false;
  while (h.ctx.tick < expiry + 5 && !released) {
    const TickOutput out = h.Tick();
    if (h.ctx.tick < expiry) {
      // Heard from the leader now and then, so that it is not taken as
      // failed.
      h.member.Heard(kLeader);
      ASSERT_TRUE(h.member.holding().has_value()) << h.ctx.tick;
    }
    released = !Sent<Release>(out).empty();
    if (released) {
      EXPECT_EQ(h.ctx.tick, expiry);
    }
  }
  EXPECT_TRUE(released);
  EXPECT_FALSE(h.member.in_team());
  EXPECT_FALSE(h.member.holding().has_value());
  EXPECT_EQ(h.roles.role(), Role::kExplore);
}

TEST(TeamMemberTest, ALeaseInTheAuctioneersHeartbeatConfirms) {
  Harness h;
  ConstellationOffer offer;
  offer.auction_id = kAuction;
  offer.items = {{7, 0, geo::Vec3(10, 0, 6)}};
  h.Do([&] {
    h.member.OnOffer(kAuctioneer, offer);
    h.member.MaybeBid();
  });
  h.Do([&] { h.member.OnDecision(kAuctioneer, h.MakeDecision()); });
  Heartbeat hb;
  hb.leases = {{kTeam, h.ctx.tick + 40, 0}};
  h.Do([&] { h.member.OnHeartbeat(kAuctioneer, hb); });
  EXPECT_TRUE(h.member.confirmed());
  EXPECT_FALSE(h.member.bidding());
  EXPECT_EQ(h.roles.role(), Role::kCover);
  ASSERT_TRUE(h.member.holding().has_value());
  h.ctx.tick += 40;
  EXPECT_FALSE(h.member.holding().has_value());
}

TEST(TeamMemberTest, CapturesAtTheTickItsLeaderFixed) {
  Harness h;
  h.JoinConfirmed();
  h.ctx.self.position_m = geo::Vec3(10, 0, 6);  // at its viewpoint
  const auto ready = Sent<Ready>(h.Tick());
  ASSERT_EQ(ready.size(), 1u);
  EXPECT_EQ(ready[0].first, kLeader);
  EXPECT_EQ(ready[0].second.item_index, 0);
  EXPECT_FALSE(ready[0].second.blocked);

  const int64_t at = h.ctx.tick + 10;
  h.Do([&] {
    h.member.OnCaptureAt(kLeader, CaptureAt{kTeam, 0, /*attempt=*/1, at});
  });
  std::optional<CaptureCommand> capture;
  int64_t capture_tick = -1;
  while (h.ctx.tick < at + 5) {
    h.member.Heard(kLeader);
    const TickOutput out = h.Tick();
    if (out.capture) {
      EXPECT_FALSE(capture.has_value());
      capture = out.capture;
      capture_tick = h.ctx.tick;
    }
    if (h.ctx.tick == at) break;
  }
  ASSERT_TRUE(capture.has_value());
  EXPECT_EQ(capture_tick, at);
  EXPECT_EQ(capture->group_id, MakeGroupId(kTeam, 0, 1));
  EXPECT_EQ(capture->partition_id, 7);
  EXPECT_EQ(capture->object_id, kObject);
  EXPECT_EQ(capture->viewpoint.position_m, geo::Vec3(10, 0, 6));

  // The camera took it: the member asks perception, then tells the leader.
  const TickOutput asked = h.Do([&] {
    h.member.OnShutter(Shutter{capture->group_id, at});
  });
  ASSERT_EQ(asked.capture_check_requests.size(), 1u);
  const CaptureCheckRequest& r = asked.capture_check_requests[0];
  EXPECT_EQ(r.group_id, capture->group_id);
  EXPECT_EQ(r.tick, at);
  const auto checks = Sent<CaptureCheck>(h.Do([&] {
    h.member.OnCaptureCheckResult({r.request_id, r.group_id, true, 0.97});
  }));
  ASSERT_EQ(checks.size(), 1u);
  EXPECT_EQ(checks[0].first, kLeader);
  EXPECT_TRUE(checks[0].second.ok);
  EXPECT_EQ(checks[0].second.attempt, 1);
  EXPECT_DOUBLE_EQ(checks[0].second.matched_fraction, 0.97);

  // The leader says the constellation is captured: on to the next one.
  h.Do([&] {
    h.member.OnCaptureAt(kLeader, CaptureAt{kTeam, 0, 1, 0, false, {}, true});
  });
  EXPECT_EQ(h.member.captures(), 1);
  EXPECT_EQ(h.member.holding()->partition_ids, std::vector<int>{8});
  EXPECT_EQ(h.member.status().progress, 1);
}

// The leader fixes a capture 3 ticks ahead; the member, not in place,
// takes no image and reports one failed check.
void ExpectAFailedCheckAtTheCaptureTick(Harness& h) {
  const int64_t at = h.ctx.tick + 3;
  h.Do([&] { h.member.OnCaptureAt(kLeader, CaptureAt{kTeam, 0, 1, at}); });
  std::vector<std::pair<DroneId, CaptureCheck>> checks;
  while (h.ctx.tick < at) {
    const TickOutput out = h.Tick();
    EXPECT_FALSE(out.capture.has_value());
    for (const auto& c : Sent<CaptureCheck>(out)) checks.push_back(c);
  }
  ASSERT_EQ(checks.size(), 1u);
  EXPECT_FALSE(checks[0].second.ok);
}

TEST(TeamMemberTest, AMemberOutOfPlaceAtTheCaptureTickReportsAFailedCheck) {
  Harness h;
  h.JoinConfirmed();
  h.ctx.self.position_m = geo::Vec3(0, 0, 6);  // 10 m from its viewpoint
  ExpectAFailedCheckAtTheCaptureTick(h);
}

TEST(TeamMemberTest, AMemberTurnedAwayIsNeitherReadyNorInPlace) {
  Harness h;
  h.JoinConfirmed();
  // At the viewpoint's place, but the camera 20 degrees off its heading.
  h.ctx.self.position_m = geo::Vec3(10, 0, 6);
  h.ctx.self.yaw_rad = 0.35;
  EXPECT_TRUE(Sent<Ready>(h.Tick()).empty());
  ExpectAFailedCheckAtTheCaptureTick(h);
  // Turned to it, it is ready again.
  h.ctx.self.yaw_rad = 0.01;
  h.ctx.tick += 20;
  EXPECT_EQ(Sent<Ready>(h.Tick()).size(), 1u);
}

TEST(TeamMemberTest, TheLeaderFixesTheCaptureTickOnceAllAreReady) {
  Harness h;
  // This drone leads: members {1, 3}.
  Decision d = h.MakeDecision();
  d.teams[0].members = {kSelf, 3};
  ConstellationOffer offer;
  offer.auction_id = kAuction;
  offer.items = {{7, 0, geo::Vec3(10, 0, 6)}};
  h.Do([&] {
    h.member.OnOffer(kAuctioneer, offer);
    h.member.MaybeBid();
  });
  h.Do([&] { h.member.OnDecision(kAuctioneer, d); });
  h.Do([&] {
    h.member.OnConfirm(kAuctioneer, Confirm{kAuction, kTeam, h.ctx.tick + 300});
  });
  h.ctx.self.position_m = geo::Vec3(6, 0, 6);      // its viewpoint (index 0)
  EXPECT_TRUE(Sent<CaptureAt>(h.Tick()).empty());  // member 3 not ready
  h.Do([&] { h.member.OnReady(3, Ready{kTeam, 0}); });
  const auto at = Sent<CaptureAt>(h.Tick());
  ASSERT_EQ(at.size(), 1u);
  EXPECT_EQ(at[0].first, 0);  // broadcast
  EXPECT_EQ(at[0].second.attempt, 1);
  EXPECT_EQ(at[0].second.capture_tick,
            h.ctx.tick + h.ctx.config.Ticks(h.ctx.config.capture_lead_s));
  EXPECT_FALSE(at[0].second.skip);
}

TEST(TeamMemberTest, ALeaderGivesUpAViewpointInsideAKnownBuilding) {
  Harness h;
  Decision d = h.MakeDecision();
  d.teams[0].members = {kSelf, 3};
  ConstellationOffer offer;
  offer.auction_id = kAuction;
  offer.items = {{7, 0, geo::Vec3(10, 0, 6)}};
  h.Do([&] {
    h.member.OnOffer(kAuctioneer, offer);
    h.member.MaybeBid();
  });
  h.Do([&] { h.member.OnDecision(kAuctioneer, d); });
  h.Do([&] {
    h.member.OnConfirm(kAuctioneer, Confirm{kAuction, kTeam, h.ctx.tick + 300});
  });
  // Its viewpoint of the first constellation, (6, 0, 6), lies in a
  // building it learns of now.
  h.nav.SetFootprint(99, {{4, -2}, {8, -2}, {8, 2}, {4, 2}}, 10);
  const auto skip = Sent<CaptureAt>(h.Tick());
  ASSERT_EQ(skip.size(), 1u);
  EXPECT_TRUE(skip[0].second.skip);
  EXPECT_EQ(skip[0].second.item_index, 0);
  ASSERT_EQ(h.host.skipped.size(), 1u);
  EXPECT_EQ(h.host.skipped[0], std::make_pair(kTeam, 0));
  EXPECT_EQ(h.member.status().skipped, std::vector<int>{0});
  EXPECT_EQ(h.member.holding()->partition_ids, std::vector<int>{8});
}

TEST(TeamMemberTest, ASilentTeammateDissolvesTheTeam) {
  Harness h;
  h.JoinConfirmed();
  const int64_t timeout = h.ctx.config.Ticks(h.ctx.config.member_timeout_s);
  const int64_t joined = h.ctx.tick;
  bool released = false;
  while (!released && h.ctx.tick < joined + timeout + 5) {
    released = !Sent<Release>(h.Tick()).empty();
  }
  EXPECT_TRUE(released);
  EXPECT_EQ(h.ctx.tick, joined + timeout + 1);
  EXPECT_FALSE(h.member.in_team());
  EXPECT_EQ(h.member.status().team_id, kTeam);  // its last team
}

}  // namespace
}  // namespace simcov::agent
