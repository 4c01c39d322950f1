#include "agents/core/team_member.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace simcov::agent {
namespace {

// A member captures (and its own check counts it at its viewpoint) within
// this many times the arrival tolerance of the viewpoint.
constexpr double kCaptureToleranceFactor = 2;
// A viewpoint the navigator has found no way to (or found blocked) for
// this long is given up, s.
constexpr double kUnreachableS = 2;

}  // namespace

GroupId MakeGroupId(TeamId team, int item_index, int attempt) {
  return (team * 4096 + item_index) * 64 + (attempt % 64);
}

TeamMember::TeamMember(AgentContext& ctx, RoleMachine& roles, Motion& motion,
                       Host& host)
    : ctx_(ctx),
      config_(ctx.config),
      roles_(roles),
      motion_(motion),
      host_(host) {}

TeamStatus TeamMember::status() const {
  TeamStatus s;
  if (team_) {
    s.team_id = team_->team.team_id;
    s.member = true;
    s.confirmed = team_->confirmed;
    s.progress = KnownProgress(*team_);
    s.skipped = team_->skipped_items;
    s.limit = team_->limit;
  } else {
    s.team_id = last_team_id_;
    s.progress = last_team_progress_;
    s.skipped = last_team_skipped_;
  }
  return s;
}

std::optional<Holding> TeamMember::holding() const {
  if (!team_ || !team_->confirmed || ctx_.tick >= team_->lease_expiry_tick) {
    return std::nullopt;
  }
  Holding h;
  h.team_id = team_->team.team_id;
  h.object_id = team_->object_id;
  for (int i = team_->progress; i < team_->limit; ++i) {
    h.partition_ids.push_back(team_->team.partitions[i].id);
  }
  return h;
}

void TeamMember::SetRole(Role role) {
  roles_.Set(role, ctx_.tick, ctx_.out ? &ctx_.out->role_changes : nullptr);
}

// ---------------------------------------------------------------------------
// Bidding

void TeamMember::OnRoleRequest(DroneId from, const RoleRequest&) {
  if (from == config_.id || !roles_.CanBid()) return;
  RoleReply reply;
  reply.role = roles_.role();
  reply.position_m = ctx_.self.position_m;
  reply.load_s = host_.OwnLoadS();
  ctx_.Send(from, reply);
}

void TeamMember::OnOffer(DroneId from, const ConstellationOffer& m) {
  if (from == config_.id || !roles_.CanBid() ||
      bid_history_.contains(m.auction_id)) {
    return;
  }
  if (m.items.empty()) return;
  const double cost =
      EtaS(config_, ctx_.self.position_m, m.items) + host_.OwnLoadS();
  // Of several auctions offered at once, bid in the one with the best bid.
  if (!best_offer_ || cost < best_offer_cost_) {
    best_offer_ = m;
    best_offer_from_ = from;
    best_offer_cost_ = cost;
  }
}

void TeamMember::MaybeBid() {
  if (!best_offer_) return;
  if (roles_.CanBid()) {
    Bid bid;
    bid.auction_id = best_offer_->auction_id;
    bid.load_s = host_.OwnLoadS();
    bid.eta_s = best_offer_cost_ - bid.load_s;
    bid.cost_s = best_offer_cost_;
    bid.position_m = ctx_.self.position_m;
    ctx_.Send(best_offer_from_, bid);
    bid_ = OutstandingBid{best_offer_->auction_id, best_offer_from_, ctx_.tick};
    bid_history_.insert(best_offer_->auction_id);
  }
  best_offer_.reset();
}

void TeamMember::RunBidTimer() {
  if (!bid_ || (team_ && team_->confirmed)) return;
  if (ctx_.tick - bid_->sent_tick < config_.Ticks(config_.t_c_s)) return;
  // T_c without the auctioneer's acknowledgment: cancel the bid. Broadcast
  // so that teammates of an unconfirmed team learn it too.
  ctx_.Broadcast(Cancel{bid_->auction_id, team_ ? team_->team.team_id : 0},
                 /*loopback=*/false);
  bid_.reset();
  team_.reset();
}

// ---------------------------------------------------------------------------
// Team membership and leases

void TeamMember::Heard(DroneId from) {
  if (team_ && team_->heard_tick.contains(from)) {
    team_->heard_tick[from] = ctx_.tick;
  }
}

void TeamMember::OnDecision(DroneId from, const Decision& m) {
  if (!m.object_footprint.empty()) {
    motion_.SetFootprint(m.object_id, m.object_footprint, m.object_height_m);
  }
  if (team_ && team_->auction_id == m.auction_id) {
    // A repeated decision: acknowledge again (the first ack may be lost).
    for (const auto& t : m.teams) {
      if (t.team_id == team_->team.team_id && !team_->confirmed) {
        ctx_.Send(from, Ack{m.auction_id, t.team_id});
      }
    }
    return;
  }
  const bool my_auction = bid_ && bid_->auction_id == m.auction_id;
  const bool own = from == config_.id;  // self-bid of the auctioneer
  const bool fixed = config_.variant == Variant::kFP &&
                     from == FpLeader(config_, ctx_.failed) && !team_ &&
                     !host_.observing();
  if (!my_auction && !own && !fixed) return;
  for (const auto& t : m.teams) {
    if (std::find(t.members.begin(), t.members.end(), config_.id) ==
        t.members.end()) {
      continue;
    }
    JoinTeam(t, m.auction_id, from, m.object_id);
    ctx_.Send(from, Ack{m.auction_id, t.team_id});
    return;
  }
  // Not selected.
  if (my_auction) bid_.reset();
}

void TeamMember::OnConfirm(DroneId from, const Confirm& m) {
  if (team_ && team_->team.team_id == m.team_id && from == team_->auctioneer) {
    team_->lease_expiry_tick =
        std::max(team_->lease_expiry_tick, m.lease_expiry_tick);
    if (!team_->confirmed) {
      team_->confirmed = true;
      bid_.reset();
      SetRole(Role::kCover);
    }
    return;
  }
  // We withdrew already: repeat the withdrawal.
  ctx_.Send(from, Cancel{m.auction_id, m.team_id});
}

void TeamMember::OnCancel(DroneId from, const Cancel& m) {
  if (team_ && from == team_->auctioneer && !team_->confirmed &&
      m.auction_id == team_->auction_id &&
      (m.team_id == 0 || m.team_id == team_->team.team_id)) {
    team_.reset();  // the auctioneer withdrew our unconfirmed team
    bid_.reset();
    return;
  }
  if (bid_ && bid_->auction_id == m.auction_id && from == bid_->auctioneer &&
      m.team_id == 0) {
    bid_.reset();
    return;
  }
  if (team_ && team_->team.team_id == m.team_id && from != config_.id &&
      team_->heard_tick.contains(from)) {
    // A teammate withdrew: the team cannot capture together any more.
    if (team_->confirmed) {
      LeaveTeam(/*announce=*/true);
    } else {
      team_.reset();
      if (bid_) {
        ctx_.Broadcast(Cancel{bid_->auction_id, m.team_id}, /*loopback=*/false);
      }
      bid_.reset();
    }
  }
}

void TeamMember::OnRelease(DroneId from, const Release& m) {
  if (team_ && team_->team.team_id == m.team_id && from != config_.id &&
      team_->heard_tick.contains(from)) {
    LeaveTeam(/*announce=*/true);
  }
}

void TeamMember::OnHeartbeat(DroneId from, const Heartbeat& m) {
  if (!team_) return;
  if (from == team_->auctioneer) {
    for (const Lease& l : m.leases) {
      if (l.team_id != team_->team.team_id) continue;
      team_->lease_expiry_tick =
          std::max(team_->lease_expiry_tick, l.expiry_tick);
      if (!team_->confirmed) {  // the lease is the auctioneer's confirm
        team_->confirmed = true;
        bid_.reset();
        SetRole(Role::kCover);
      }
      if (l.keep_items > 0) KeepOnly(l.keep_items);
    }
  }
  if (team_ && team_->confirmed && team_->heard_tick.contains(from) &&
      ctx_.tick - team_->joined_tick > config_.Ticks(config_.t_c_s)) {
    if (m.team_id != team_->team.team_id || !m.in_team) {
      // A teammate that moved on to another team, or left ours, left us.
      LeaveTeam(/*announce=*/true);
    } else if (m.team_items > 0) {
      // A teammate that gave back more of the tail: end where it ends.
      KeepOnly(m.team_items);
    }
  }
}

void TeamMember::ApplyOwnLeases(const std::vector<Lease>& leases) {
  for (const Lease& l : leases) {
    // A self-member renews (and gives back) directly.
    if (team_ && team_->team.team_id == l.team_id) {
      team_->lease_expiry_tick = l.expiry_tick;
      if (l.keep_items > 0) KeepOnly(l.keep_items);
    }
  }
}

void TeamMember::RunTimers() {
  RunBidTimer();
  RunMemberTimers();
}

void TeamMember::RunMemberTimers() {
  if (!team_ || !team_->confirmed) return;
  if (ctx_.tick >= team_->lease_expiry_tick) {
    LeaveTeam(/*announce=*/true);
    return;
  }
  for (const auto& [d, heard] : team_->heard_tick) {
    if (d != config_.id &&
        ctx_.tick - heard > config_.Ticks(config_.member_timeout_s)) {
      LeaveTeam(/*announce=*/true);  // a teammate failed
      return;
    }
  }
}

void TeamMember::JoinTeam(const TeamAssignment& team, AuctionId auction,
                          DroneId auctioneer, ObjectId object) {
  Membership m;
  m.team = team;
  m.auction_id = auction;
  m.auctioneer = auctioneer;
  m.object_id = object;
  m.joined_tick = ctx_.tick;
  for (size_t i = 0; i < team.members.size(); ++i) {
    if (team.members[i] == config_.id) m.my_index = static_cast<int>(i);
    m.heard_tick[team.members[i]] = ctx_.tick;
  }
  m.limit = static_cast<int>(team.partitions.size());
  m.item_started_tick = ctx_.tick;
  team_ = std::move(m);
  last_team_id_ = team.team_id;
  last_team_progress_ = 0;
  last_team_skipped_.clear();
}

void TeamMember::LeaveTeam(bool announce) {
  if (!team_) return;
  if (announce && team_->confirmed) {
    ctx_.Broadcast(Release{team_->team.team_id, KnownProgress(*team_),
                           team_->skipped_items},
                   /*loopback=*/team_->auctioneer == config_.id);
  }
  last_team_id_ = team_->team.team_id;
  last_team_progress_ = KnownProgress(*team_);
  last_team_skipped_ = team_->skipped_items;
  team_.reset();
  bid_.reset();
  SetRole(host_.auctioning() ? Role::kAuction : Role::kExplore);
}

void TeamMember::KeepOnly(int keep_items) {
  if (!team_ || !team_->confirmed) return;
  team_->limit =
      std::min(team_->limit, std::max(keep_items, team_->progress + 1));
}

bool TeamMember::IsLeader() const {
  return team_ && team_->team.members.front() == config_.id;
}

int TeamMember::KnownProgress(const Membership& m) {
  int known = 0;
  while (known < m.progress && m.known_items.contains(known)) ++known;
  return known;
}

// ---------------------------------------------------------------------------
// Covering: the capture handshake

void TeamMember::Step() {
  Membership& m = *team_;
  if (m.progress >= m.limit) {
    ctx_.out->setpoint = motion_.Hover();
    return;
  }
  const Partition& part = m.team.partitions[m.progress];
  const Viewpoint& vp = part.viewpoints[m.my_index];
  const double d = (ctx_.self.position_m - vp.position_m).norm();
  // The camera's heading counts as much as the place: a few degrees shift
  // the image on the wall as far as the neighbour's baseline allows.
  const double heading_error =
      std::abs(std::remainder(ctx_.self.yaw_rad - vp.yaw_rad, 2 * M_PI));
  const bool at = d <= config_.arrive_tolerance_m &&
                  heading_error <= config_.yaw_tolerance_rad &&
                  ctx_.self.velocity_mps.norm() <= config_.arrive_speed_mps;
  // A viewpoint in (or at) a building this drone learnt of after the plan
  // was made is not flown to; the team gives the constellation up.
  const bool inside = motion_.InsideKnownBuilding(vp.position_m);
  // So is one this member has come no nearer for stuck_s while confirmed
  // (something it cannot see holds it, such as a roof below it).
  if (!m.confirmed || d < m.nearest_m - 0.3 || at) {
    m.nearest_m = std::min(m.nearest_m, d);
    m.nearest_tick = ctx_.tick;
  }
  const bool stuck =
      ctx_.tick - m.nearest_tick > config_.Ticks(config_.stuck_s);
  // Or one that the drone's own map shows something within the clearance
  // of (seen since the plan was made), or that its navigator has found no
  // way to for a while: the member checks its viewpoint against its map
  // before it flies there, and the team asks for a re-plan.
  const bool seen_near = motion_.SeenBlocks(vp.position_m);
  if (motion_.Unreachable() && motion_.target() == vp.position_m) {
    if (m.unreachable_tick < 0) m.unreachable_tick = ctx_.tick;
  } else {
    m.unreachable_tick = -1;
  }
  const bool unreachable =
      m.unreachable_tick >= 0 &&
      ctx_.tick - m.unreachable_tick >= config_.Ticks(kUnreachableS);
  const bool blocked = stuck || seen_near || inside || unreachable;
  if (blocked) {
    ctx_.out->setpoint = motion_.Hover();
  } else {
    ctx_.out->setpoint = motion_.GoTo({.position_m = vp.position_m,
                                       .yaw_rad = vp.yaw_rad,
                                       .pitch_rad = vp.pitch_rad,
                                       .hold = true});
  }
  if (!m.confirmed) return;

  const DroneId leader = m.team.members.front();
  if (IsLeader() &&
      (blocked || m.skip_requested ||
       (m.awaiting_group == 0 && ctx_.tick - m.item_started_tick >
                                     config_.Ticks(config_.item_timeout_s)))) {
    std::vector<geo::Vec2> seen = m.seen_points_m;
    if (seen_near)
      AppendPoints(seen, motion_.BlockingPoints(vp.position_m), kMaxSeenPoints);
    ctx_.Broadcast(CaptureAt{m.team.team_id, m.progress, m.attempt, 0,
                             /*skip=*/true, seen},
                   /*loopback=*/false);
    host_.NoteSkipped(m.team.team_id, m.progress, seen);  // own auction
    CompleteItem(/*captured=*/false, /*skipped=*/true);
    return;
  }
  if (blocked) {
    if (ctx_.tick - m.last_ready_tick >=
        config_.Ticks(config_.message_period_s)) {
      ctx_.Send(leader, Ready{m.team.team_id, m.progress, /*blocked=*/true,
                              seen_near ? motion_.BlockingPoints(vp.position_m)
                                        : std::vector<geo::Vec2>{}});
      m.last_ready_tick = ctx_.tick;
    }
    return;
  }
  if (at && m.awaiting_group == 0) {
    if (IsLeader()) {
      m.ready.insert(config_.id);
    } else if (ctx_.tick - m.last_ready_tick >=
               config_.Ticks(config_.message_period_s)) {
      ctx_.Send(leader, Ready{m.team.team_id, m.progress});
      m.last_ready_tick = ctx_.tick;
    }
  }
  if (IsLeader() && m.leader_capture_tick >= 0 &&
      ctx_.tick > m.leader_capture_tick) {
    // Judge the attempt from the members' own checks of their images.
    size_t passed = 0;
    bool failed = false;
    for (const DroneId d : m.team.members) {
      const auto it = m.checks.find(d);
      if (it == m.checks.end()) continue;
      passed += it->second.ok;
      failed = failed || !it->second.ok;
    }
    if (passed == m.team.members.size()) {
      ctx_.Broadcast(CaptureAt{m.team.team_id,
                               m.progress,
                               m.attempt,
                               0,
                               false,
                               {},
                               /*captured=*/true},
                     /*loopback=*/false);
      m.captured_items.insert(m.progress);
      CompleteItem(/*captured=*/true);
      return;
    }
    if (failed ||
        ctx_.tick > m.leader_capture_tick +
                        config_.Ticks(config_.capture_check_timeout_s)) {
      if (++m.failed_attempts >= config_.max_capture_attempts) {
        // The team's own images keep failing to show this constellation:
        // give it up (the auctioneer plans the wall again) rather than
        // block the team.
        ctx_.Broadcast(CaptureAt{m.team.team_id, m.progress, m.attempt, 0,
                                 /*skip=*/true, m.seen_points_m},
                       /*loopback=*/false);
        host_.NoteSkipped(m.team.team_id, m.progress, m.seen_points_m);
        CompleteItem(/*captured=*/false, /*skipped=*/true);
        return;
      }
      m.ready.clear();  // every member gets ready again
      m.checks.clear();
      m.leader_capture_tick = -1;
    }
  }
  if (IsLeader()) {
    if (m.leader_capture_tick < 0 && m.ready.size() >= m.team.members.size()) {
      // Everyone is in place: fix the common capture tick.
      ++m.attempt;
      m.checks.clear();
      m.leader_capture_tick = ctx_.tick + config_.Ticks(config_.capture_lead_s);
      CaptureAt c{m.team.team_id, m.progress, m.attempt, m.leader_capture_tick};
      ctx_.Broadcast(c, /*loopback=*/false);
      m.scheduled = c;
      m.last_capture_at_tick = ctx_.tick;
    } else if (m.leader_capture_tick > ctx_.tick &&
               ctx_.tick - m.last_capture_at_tick >=
                   std::max<int64_t>(
                       1, config_.Ticks(config_.capture_lead_s) / 4)) {
      ctx_.Broadcast(CaptureAt{m.team.team_id, m.progress, m.attempt,
                               m.leader_capture_tick},
                     /*loopback=*/false);
      m.last_capture_at_tick = ctx_.tick;
    }
  }
  if (m.scheduled && m.scheduled->capture_tick < ctx_.tick) m.scheduled.reset();
  if (m.scheduled && m.scheduled->capture_tick == ctx_.tick) {
    m.own_check = OwnCheck{};
    m.own_check->item_index = m.progress;
    m.own_check->attempt = m.scheduled->attempt;
    m.own_check->at_viewpoint =
        d <= kCaptureToleranceFactor * config_.arrive_tolerance_m &&
        heading_error <= kCaptureToleranceFactor * config_.yaw_tolerance_rad;
    if (m.own_check->at_viewpoint) {
      CaptureCommand c;
      c.group_id =
          MakeGroupId(m.team.team_id, m.progress, m.scheduled->attempt);
      c.object_id = m.object_id;
      c.partition_id = part.id;
      c.corners_m = part.corners_m;
      c.planned_delta_px_per_m =
          PartitionDeltaPxPerM(part, m.team.delta_px_per_m);
      c.corner_vertex_m = part.corner_vertex_m;
      c.viewpoint = vp;
      ctx_.out->capture = c;
      m.own_check->group_id = c.group_id;
      m.awaiting_group = c.group_id;
      m.awaiting_since_tick = ctx_.tick;
    } else {
      ReportCheck(false, 0);  // not in place: no image worth taking
    }
    m.scheduled.reset();
  }
  if (m.awaiting_group != 0 &&
      ctx_.tick - m.awaiting_since_tick >
          config_.Ticks(2 * config_.message_period_s)) {
    // The camera never said it took the image (or perception never
    // answered): the capture failed as far as this member knows.
    if (m.own_check && !m.own_check->reported) {
      ReportCheck(false, 0);
    } else {
      m.awaiting_group = 0;
      m.last_ready_tick = -1000000;
    }
  }
  // Repeat the check until the leader moves on (the channel may lose it).
  if (!IsLeader() && m.own_check && m.own_check->reported &&
      ctx_.tick - m.own_check->sent_tick >=
          config_.Ticks(config_.message_period_s) &&
      ctx_.tick - m.own_check->reported_tick <=
          config_.Ticks(config_.capture_check_timeout_s)) {
    ctx_.Send(m.team.members.front(),
              CaptureCheck{m.team.team_id, m.own_check->item_index,
                           m.own_check->attempt, m.own_check->ok,
                           m.own_check->matched_fraction});
    m.own_check->sent_tick = ctx_.tick;
  }
}

void TeamMember::OnReady(DroneId from, const Ready& m) {
  if (!team_ || team_->team.team_id != m.team_id || !IsLeader()) return;
  if (m.item_index < team_->progress) {
    // A member still on an item the team finished: tell it again.
    ctx_.Send(from,
              team_->captured_items.contains(m.item_index)
                  ? CaptureAt{m.team_id,
                              m.item_index,
                              0,
                              0,
                              false,
                              {},
                              /*captured=*/true}
                  : CaptureAt{m.team_id, m.item_index, 0, 0, /*skip=*/true});
  } else if (m.item_index == team_->progress) {
    if (m.blocked) {
      team_->skip_requested = true;
      AppendPoints(team_->seen_points_m, m.seen_points_m, kMaxSeenPoints);
    } else {
      team_->ready.insert(from);
    }
  }
}

void TeamMember::OnCaptureAt(DroneId from, const CaptureAt& m) {
  if (m.skip) host_.NoteSkipped(m.team_id, m.item_index, m.seen_points_m);
  if (!team_ || team_->team.team_id != m.team_id ||
      from != team_->team.members.front()) {
    return;
  }
  // The leader is further on (it finished items): catch up with it.
  const TeamId team = m.team_id;
  const int upto = m.item_index + (m.skip || m.captured ? 1 : 0);
  while (team_ && team_->team.team_id == team && team_->progress < upto) {
    const bool this_item = team_->progress == m.item_index;
    CompleteItem(/*captured=*/m.captured && this_item,
                 /*skipped=*/m.skip && this_item);
  }
  if (!team_ || team_->team.team_id != team || m.skip || m.captured ||
      m.item_index != team_->progress || m.capture_tick < ctx_.tick) {
    return;
  }
  // A new attempt: whatever this member checked of an earlier one is moot.
  if (team_->own_check && team_->own_check->attempt < m.attempt) {
    team_->own_check.reset();
  }
  if (!team_->scheduled || team_->scheduled->attempt < m.attempt) {
    team_->scheduled = m;
  }
}

void TeamMember::OnCaptureCheck(DroneId from, const CaptureCheck& m) {
  if (!team_ || team_->team.team_id != m.team_id || !IsLeader()) return;
  if (m.item_index < team_->progress) {
    // The member missed that the team moved on: tell it again.
    if (team_->captured_items.contains(m.item_index)) {
      ctx_.Send(from, CaptureAt{m.team_id,
                                m.item_index,
                                m.attempt,
                                0,
                                false,
                                {},
                                /*captured=*/true});
    }
    return;
  }
  if (m.item_index == team_->progress && m.attempt == team_->attempt) {
    team_->checks[from] = m;
  }
}

void TeamMember::OnShutter(const Shutter& s) {
  if (!team_ || !team_->own_check || team_->own_check->group_id != s.group_id ||
      team_->own_check->request_id != 0) {
    return;
  }
  OwnCheck& c = *team_->own_check;
  c.shutter_tick = s.tick;
  c.request_id = ctx_.NewRequestId();
  const Partition& part = team_->team.partitions[c.item_index];
  ctx_.out->capture_check_requests.push_back(CaptureCheckRequest{
      c.request_id, c.group_id, s.tick, part.corners_m, part.corner_vertex_m});
}

void TeamMember::OnCaptureCheckResult(const CaptureCheckResult& r) {
  // (An answer after the member gave up waiting and reported a failed
  // check is too late: the leader has that attempt's result.)
  if (!team_ || !team_->own_check ||
      team_->own_check->request_id != r.request_id ||
      team_->own_check->reported) {
    return;
  }
  ReportCheck(team_->own_check->at_viewpoint && r.ok, r.matched_fraction);
}

void TeamMember::ReportCheck(bool ok, double matched_fraction) {
  Membership& m = *team_;
  OwnCheck& c = *m.own_check;
  c.reported = true;
  c.reported_tick = ctx_.tick;
  c.ok = ok;
  c.matched_fraction = matched_fraction;
  c.sent_tick = ctx_.tick;
  const CaptureCheck check{m.team.team_id, c.item_index, c.attempt, ok,
                           matched_fraction};
  if (IsLeader()) {
    OnCaptureCheck(config_.id, check);
  } else {
    ctx_.Send(m.team.members.front(), check);
  }
  // At the viewpoint again for a new attempt, if the leader asks for one.
  m.awaiting_group = 0;
  m.last_ready_tick = -1000000;
}

void TeamMember::CompleteItem(bool captured, bool skipped) {
  Membership& m = *team_;
  if (skipped) m.skipped_items.push_back(m.progress);
  if (captured || skipped) m.known_items.insert(m.progress);
  ++m.progress;
  if (captured) ++captures_;
  m.failed_attempts = 0;
  m.own_check.reset();
  m.checks.clear();
  last_team_progress_ = KnownProgress(m);
  m.ready.clear();
  m.leader_capture_tick = -1;
  m.scheduled.reset();
  m.awaiting_group = 0;
  m.last_ready_tick = -1000000;
  m.item_started_tick = ctx_.tick;
  m.skip_requested = false;
  m.seen_points_m.clear();
  m.nearest_m = std::numeric_limits<double>::infinity();
  m.nearest_tick = ctx_.tick;
  m.unreachable_tick = -1;
  if (m.progress >= m.limit) {
    // Every constellation captured: back to exploring (or to the auction
    // this drone runs beside its team).
    last_team_id_ = m.team.team_id;
    last_team_skipped_ = m.skipped_items;
    team_.reset();
    SetRole(host_.auctioning() ? Role::kAuction : Role::kExplore);
  }
}

double TeamMember::PartitionDeltaPxPerM(const Partition& part,
                                        double plan_delta_px_per_m) const {
  // The plan's delta holds at the partition's reference distance; parts of
  // a partition lie further away (the far slices of a roof seen from the
  // wall's side) and walls planned closer (to keep the viewpoints inside
  // the area) are seen sharper, so the group claims what its viewpoints
  // really give: the lowest f / planar depth over the corners (planar
  // depth is linear over the partition, so a corner is the farthest point)
  // and the cameras.
  double delta = std::numeric_limits<double>::infinity();
  for (const Viewpoint& vp : part.viewpoints) {
    const geo::Vec3 forward(std::cos(vp.pitch_rad) * std::cos(vp.yaw_rad),
                            std::cos(vp.pitch_rad) * std::sin(vp.yaw_rad),
                            std::sin(vp.pitch_rad));
    for (const geo::Vec3& c : part.corners_m) {
      const double depth_m = (c - vp.position_m).dot(forward);
      if (depth_m > 1e-6) {
        delta = std::min(delta, config_.camera_focal_px / depth_m);
      }
    }
  }
  return std::isfinite(delta) ? delta : plan_delta_px_per_m;
}

}  // namespace simcov::agent
