#include "agents/core/auctioneer.h"

#include <algorithm>
#include <limits>
#include <utility>

namespace simcov::agent {

Auctioneer::Auctioneer(AgentContext& ctx, RoleMachine& roles, Motion& motion,
                       Host& host)
    : ctx_(ctx),
      config_(ctx.config),
      roles_(roles),
      motion_(motion),
      host_(host) {}

void Auctioneer::SetRole(Role role) {
  roles_.Set(role, ctx_.tick, ctx_.out ? &ctx_.out->role_changes : nullptr);
}

// ---------------------------------------------------------------------------
// Messages

void Auctioneer::OnRoleReply(DroneId from, const RoleReply&) {
  if (phase_ == Phase::kAwaitReplies) free_drones_.insert(from);
}

void Auctioneer::OnOffer(DroneId from, const ConstellationOffer& m) {
  // Two auctioneers at once, each lacking bidders (each counted the other
  // as free): the younger auction yields and its auctioneer bids in the
  // older one (PAPER-NOTES item 4), so they cannot block each other.
  if (auction_ && phase_ == Phase::kCollectBids && !auction_->fixed_team &&
      from != config_.id &&
      static_cast<int>(auction_->bids.size()) < config_.k &&
      std::pair(m.start_tick, from) <
          std::pair(auction_->start_tick, config_.id)) {
    CloseAuction(/*success=*/false);
  }
}

void Auctioneer::OnBid(DroneId from, const Bid& m) {
  if (auction_ && auction_->id == m.auction_id &&
      phase_ == Phase::kCollectBids) {
    auction_->bids[from] = BidInfo{from, m.cost_s, m.position_m};
    return;
  }
  // A bid after T_a, or for an auction already decided: release the bidder
  // at once instead of letting it wait T_c.
  if (AuctioneerOf(m.auction_id) == config_.id) {
    bool placed = false;
    if (auction_ && auction_->id == m.auction_id) {
      for (const auto& t : auction_->teams) {
        for (DroneId d : t.assignment.members) placed = placed || d == from;
      }
    }
    if (!placed) ctx_.Send(from, Cancel{m.auction_id, 0});
  }
}

void Auctioneer::OnAck(DroneId from, const Ack& m) {
  if (auto it = ledgers_.find(m.team_id); it != ledgers_.end()) {
    // Confirmed already; the Confirm may have been lost.
    ctx_.Send(from,
              Confirm{m.auction_id, m.team_id, it->second.lease_expiry_tick});
    return;
  }
  if (!auction_ || auction_->id != m.auction_id ||
      phase_ != Phase::kAwaitAcks) {
    if (AuctioneerOf(m.auction_id) == config_.id) {
      ctx_.Send(from, Cancel{m.auction_id, m.team_id});
    }
    return;
  }
  for (PendingTeam& t : auction_->teams) {
    if (t.assignment.team_id != m.team_id || t.confirmed) continue;
    if (t.failed) {
      ctx_.Send(from, Cancel{m.auction_id, m.team_id});
      return;
    }
    t.acked.insert(from);
    if (t.acked.size() < t.assignment.members.size()) return;
    // Every member acknowledged: the team holds its constellations.
    t.confirmed = true;
    TeamLedger ledger;
    ledger.object_id = auction_->object_id;
    ledger.members = t.assignment.members;
    ledger.item_indices = t.item_indices;
    ledger.created_tick = ctx_.tick;
    ledger.lease_expiry_tick = ctx_.tick + config_.Ticks(config_.lease_s);
    for (DroneId d : ledger.members) ledger.heard_tick[d] = ctx_.tick;
    auto& book = book_[auction_->object_id];
    for (int i : t.item_indices) book.state[i] = ItemState::kAssigned;
    for (DroneId d : ledger.members) {
      ctx_.Send(d, Confirm{m.auction_id, m.team_id, ledger.lease_expiry_tick});
    }
    ledgers_[m.team_id] = std::move(ledger);
    return;
  }
}

void Auctioneer::OnCancel(DroneId from, const Cancel& m) {
  // As auctioneer: a bidder or member withdraws.
  if (auction_ && auction_->id == m.auction_id) {
    auction_->bids.erase(from);
    for (PendingTeam& t : auction_->teams) {
      const bool member =
          std::find(t.assignment.members.begin(), t.assignment.members.end(),
                    from) != t.assignment.members.end();
      if (member && !t.confirmed && !t.failed) FailTeam(t);
    }
  }
  for (auto& [id, ledger] : ledgers_) {
    const bool member = std::find(ledger.members.begin(), ledger.members.end(),
                                  from) != ledger.members.end();
    if (member && (m.team_id == id || m.team_id == 0) &&
        AuctioneerOf(m.auction_id) == config_.id) {
      ledger.renewing = false;
    }
  }
}

// ---------------------------------------------------------------------------
// Algorithm 1

void Auctioneer::Run() {
  if (config_.variant == Variant::kFP) {
    const std::vector<DroneId> team = FpTeam(config_, ctx_.failed);
    const bool leads = !team.empty() && team.front() == config_.id;
    if (auction_) {
      std::vector<DroneId> members = auction_->teams.front().assignment.members;
      std::sort(members.begin(), members.end());
      if (!leads || members != team) {
        // A member failed before the team confirmed, or this drone leads
        // no team any more: withdraw; the constellations are offered to
        // the team as it is now (or handed over).
        CloseAuction(false);
      }
    }
    if (!leads) {
      HandOver();
      return;
    }
    if (auction_) {
      if (ctx_.tick - auction_->last_decision_tick >=
          config_.Ticks(config_.message_period_s)) {
        SendDecision();
      }
      bool all = true;
      for (const auto& t : auction_->teams) all = all && t.confirmed;
      if (all) CloseAuction(true);
      return;
    }
    if (!host_.in_team() && !host_.observed_object() &&
        ctx_.tick >= next_request_tick_) {
      for (const auto& [id, book] : book_) {
        if (std::count(book.state.begin(), book.state.end(),
                       ItemState::kFree)) {
          StartFixedTeam(id);
          break;
        }
      }
    }
    return;
  }
  bool has_free = false;
  for (const auto& [id, book] : book_) {
    for (ItemState s : book.state) has_free = has_free || s == ItemState::kFree;
  }
  // AD: a team's long queue may be shared with drones that became free.
  ObjectId shareable = 0;
  for (const auto& [id, ledger] : ledgers_) {
    if (ShareableItems(ledger, 1) > 0) shareable = ledger.object_id;
  }
  switch (phase_) {
    case Phase::kIdle:
      // Alg. 1 lines 7-10.
      if ((!has_free && shareable == 0) || !roles_.AuctionProcessMayRun() ||
          ctx_.tick < next_request_tick_) {
        return;
      }
      if (!host_.in_team()) SetRole(Role::kExplore);
      ctx_.Broadcast(RoleRequest{has_free ? book_.begin()->first : shareable},
                     /*loopback=*/false);
      free_drones_.clear();
      request_tick_ = ctx_.tick;
      phase_ = Phase::kAwaitReplies;
      return;
    case Phase::kAwaitReplies: {
      if (ctx_.tick <
          request_tick_ + config_.Ticks(config_.role_reply_window_s)) {
        return;
      }
      // Alg. 1 lines 11-13; the auctioneer counts itself.
      phase_ = Phase::kIdle;
      next_request_tick_ = request_tick_ + config_.Ticks(config_.t_r_s);
      if (!roles_.AuctionProcessMayRun()) return;
      const int free = FreeDronesSeen();
      if (free < config_.k) return;
      if (has_free) {
        StartAuction();
      } else {
        // The tail comes back when the members gave it up; it is auctioned
        // at the next round.
        ShareLongestQueue(free);
      }
      return;
    }
    case Phase::kCollectBids: {
      // Alg. 1 lines 16-20.
      if (ctx_.tick - auction_->last_offer_tick >=
          config_.Ticks(config_.message_period_s)) {
        ConstellationOffer offer;
        offer.auction_id = auction_->id;
        offer.object_id = auction_->object_id;
        offer.variant = config_.variant;
        offer.k = config_.k;
        offer.start_tick = auction_->start_tick;
        const auto& plan = book_[auction_->object_id].plan;
        for (int i : auction_->items) {
          offer.items.push_back(
              {plan.partitions[i].id, plan.partitions[i].surface_index,
               plan.partitions[i].viewpoints.front().position_m});
        }
        ctx_.Broadcast(offer, /*loopback=*/false);
        auction_->last_offer_tick = ctx_.tick;
      }
      const int bids = static_cast<int>(auction_->bids.size());
      const bool expired =
          ctx_.tick >= auction_->start_tick + config_.Ticks(config_.t_a_s);
      if (bids >= auction_->needed || (expired && bids >= config_.k)) {
        Allocate();
      } else if (expired) {
        CloseAuction(false);  // Alg. 1 lines 26-28
      }
      return;
    }
    case Phase::kReplan:
      if (ctx_.tick >=
          auction_->decision_tick + config_.Ticks(config_.replan_timeout_s)) {
        auction_->replan_teams = -1;  // keep the current plan
        Allocate();
      }
      return;
    case Phase::kAwaitAcks: {
      bool all = true;
      for (const auto& t : auction_->teams)
        all = all && (t.confirmed || t.failed);
      if (all || ctx_.tick >= AckDeadlineTick()) {
        CloseAuction(true);
        return;
      }
      if (ctx_.tick - auction_->last_decision_tick >=
          config_.Ticks(config_.message_period_s)) {
        SendDecision();
      }
      return;
    }
  }
}

void Auctioneer::StartAuction() {
  // Alg. 1 line 14: select the oldest object with free constellations.
  ObjectBook* book = nullptr;
  for (auto& [id, b] : book_) {
    if (std::count(b.state.begin(), b.state.end(), ItemState::kFree)) {
      book = &b;
      break;
    }
  }
  if (!book) return;
  CurrentAuction a;
  a.id = static_cast<AuctionId>(config_.id) * kAuctionIdStride +
         next_auction_seq_++;
  a.object_id = book->id;
  // Items on offer: the whole object (OB, AD) or one surface (SB).
  int surface = std::numeric_limits<int>::max();
  for (size_t i = 0; i < book->state.size(); ++i) {
    if (book->state[i] == ItemState::kFree) {
      surface = std::min(surface, book->plan.partitions[i].surface_index);
    }
  }
  std::set<int> surfaces;
  for (size_t i = 0; i < book->state.size(); ++i) {
    if (book->state[i] != ItemState::kFree) continue;
    if (config_.variant == Variant::kSB &&
        book->plan.partitions[i].surface_index != surface) {
      continue;
    }
    a.items.push_back(static_cast<int>(i));
    surfaces.insert(book->plan.partitions[i].surface_index);
    book->state[i] = ItemState::kOffered;
  }
  const int free = FreeDronesSeen();
  if (config_.variant == Variant::kAD) {
    // Wait for every free drone, up to one team per surface.
    const int useful =
        std::min<int>(free, config_.k * static_cast<int>(surfaces.size()));
    a.needed = std::max(config_.k, useful / config_.k * config_.k);
  } else {
    a.needed = config_.k;
  }
  a.start_tick = ctx_.tick;
  a.last_offer_tick = -1000000;
  // The auctioneer bids in its own auction, unless it covers (AD).
  if (!host_.in_team()) {
    std::vector<OfferedItem> offered;
    for (int i : a.items) {
      offered.push_back(
          {book->plan.partitions[i].id, 0,
           book->plan.partitions[i].viewpoints.front().position_m});
    }
    a.bids[config_.id] = BidInfo{
        config_.id,
        EtaS(config_, ctx_.self.position_m, offered) + OwnLoadS(book->id),
        ctx_.self.position_m};
  }
  auction_ = std::move(a);
  phase_ = Phase::kCollectBids;
  if (!host_.in_team()) SetRole(Role::kAuction);
  Run();  // broadcast the offer now
}

void Auctioneer::Allocate() {
  CurrentAuction& a = *auction_;
  ObjectBook& book = book_[a.object_id];
  std::vector<Item> items = MakeItems(book.plan, a.items);
  std::vector<BidInfo> bids;
  for (const auto& [id, b] : a.bids) bids.push_back(b);
  std::vector<TeamPlan> plans;
  if (config_.variant == Variant::kAD) {
    const int teams =
        AdaptiveTeamCount(static_cast<int>(bids.size()), items, config_.k);
    bool fresh = true;
    for (ItemState s : book.state) {
      fresh = fresh && (s == ItemState::kFree || s == ItemState::kOffered);
    }
    // PAPER-NOTES item 5: delta adapts to the number of parallel teams;
    // only an object none of whose constellations is assigned yet can be
    // re-planned.
    if (a.replan_teams == 0 && teams >= 1 && fresh &&
        teams != book.plan.parallel_teams) {
      a.replan_teams = teams;
      a.replan_request = ctx_.NewRequestId();
      ctx_.out->compute_requests.push_back(
          MakeComputeRequest(a.replan_request, a.object_id, book.model, teams));
      a.decision_tick = ctx_.tick;
      phase_ = Phase::kReplan;
      return;
    }
    items = MakeItems(book.plan, a.items);
    plans = AllocateAdaptive(bids, items, config_.k);
  } else {
    plans = AllocateSingleTeam(bids, items, config_.k);
  }
  if (plans.empty()) {
    CloseAuction(false);
    return;
  }
  std::map<DroneId, BidInfo> by_id = a.bids;
  for (size_t t = 0; t < plans.size(); ++t) {
    PendingTeam pt;
    pt.assignment.team_id = a.id * kMaxTeamsPerAuction + static_cast<TeamId>(t);
    pt.assignment.delta_px_per_m = book.plan.delta_px_per_m;
    for (int i : plans[t].items) {
      pt.assignment.partitions.push_back(book.plan.partitions[i]);
    }
    std::vector<BidInfo> members;
    for (DroneId d : plans[t].members) members.push_back(by_id[d]);
    pt.assignment.members =
        MatchMembersToViewpoints(members, pt.assignment.partitions.front());
    pt.item_indices = plans[t].items;
    a.teams.push_back(std::move(pt));
  }
  // Items on offer that no team took go back to the pool.
  std::set<int> taken;
  for (const auto& t : a.teams)
    taken.insert(t.item_indices.begin(), t.item_indices.end());
  for (int i : a.items) {
    if (!taken.contains(i)) book.state[i] = ItemState::kFree;
  }
  phase_ = Phase::kAwaitAcks;
  a.decision_tick = ctx_.tick;
  SendDecision();  // Alg. 1 line 22
}

void Auctioneer::SendDecision() {
  CurrentAuction& a = *auction_;
  Decision d;
  d.auction_id = a.id;
  d.object_id = a.object_id;
  const ObjectBook& book = book_[a.object_id];
  d.object_footprint = book.model.footprint;
  d.object_height_m = book.model.height_m;
  bool self_member = false;
  for (const auto& t : a.teams) {
    if (t.confirmed || t.failed) continue;
    d.teams.push_back(t.assignment);
    for (DroneId m : t.assignment.members) {
      self_member = self_member || m == config_.id;
    }
  }
  // Bidders not in any team learn from the broadcast that they lost.
  ctx_.Broadcast(d, /*loopback=*/self_member && !host_.in_team());
  a.last_decision_tick = ctx_.tick;
}

void Auctioneer::FailTeam(PendingTeam& team) {
  team.failed = true;
  ctx_.Broadcast(Cancel{auction_->id, team.assignment.team_id},
                 /*loopback=*/false);
  for (DroneId m : team.assignment.members) {
    if (m == config_.id) {
      ctx_.self_queue.push_back(
          {config_.id, config_.id, ctx_.tick,
           Cancel{auction_->id, team.assignment.team_id}});
    }
  }
  ObjectBook& book = book_[auction_->object_id];
  for (int i : team.item_indices) book.state[i] = ItemState::kFree;
}

int64_t Auctioneer::AckDeadlineTick() const {
  // Confirm well before any bidder's T_c runs out: bids were sent after
  // the auction started, so their T_c ends after start + T_c.
  return std::min(
      auction_->decision_tick + config_.Ticks(config_.ack_timeout_s),
      auction_->start_tick +
          config_.Ticks(config_.t_c_s - config_.message_period_s));
}

void Auctioneer::CloseAuction(bool success) {
  CurrentAuction& a = *auction_;
  ObjectBook& book = book_[a.object_id];
  if (!success) {
    ctx_.Broadcast(Cancel{a.id, 0}, /*loopback=*/false);
    for (int i : a.items) {
      if (book.state[i] == ItemState::kOffered)
        book.state[i] = ItemState::kFree;
    }
  }
  for (PendingTeam& t : a.teams) {
    // Unacknowledged team: withdraw it; its constellations are re-auctioned.
    if (!t.confirmed && !t.failed) FailTeam(t);
  }
  // The auctioneer in one of its own confirmed teams covers next (its own
  // Confirm is on the way through the local queue).
  const TeamStatus own = host_.team_status();
  bool own_team_confirmed = false;
  for (const auto& t : a.teams) {
    own_team_confirmed =
        own_team_confirmed ||
        (t.confirmed && own.member && own.team_id == t.assignment.team_id);
  }
  auction_.reset();
  phase_ = Phase::kIdle;
  SetRole(own_team_confirmed || (own.member && own.confirmed) ? Role::kCover
                                                              : Role::kExplore);
  next_request_tick_ = ctx_.tick;  // Alg. 1 lines 24 / 28: t_r <- T_r
}

int Auctioneer::FreeDronesSeen() const {
  return static_cast<int>(free_drones_.size()) + (host_.in_team() ? 0 : 1);
}

// ---------------------------------------------------------------------------
// Objects observed, and FP's fixed teams

void Auctioneer::AddObservedObject(ObjectId id, const geo::ObjectModel& model,
                                   const ConstellationPlan& plan) {
  if (!plan.partitions.empty()) {
    ObjectBook book;
    book.id = id;
    book.model = model;
    book.plan = plan;
    book.state.assign(book.plan.partitions.size(), ItemState::kFree);
    book_[id] = std::move(book);
  }
  next_request_tick_ = ctx_.tick;  // t_r = T_r: request roles at once
  if (config_.variant == Variant::kFP && book_.contains(id)) {
    StartFixedTeam(id);
  }
}

void Auctioneer::StartFixedTeam(ObjectId id) {
  // FP: the team covers what its leader found or took over; no bidding.
  // A drone that leads no team hands its objects over instead (Run).
  if (FpLeader(config_, ctx_.failed) != config_.id) return;
  ObjectBook& book = book_[id];
  CurrentAuction a;
  a.id = static_cast<AuctionId>(config_.id) * kAuctionIdStride +
         next_auction_seq_++;
  a.object_id = id;
  a.fixed_team = true;
  for (size_t i = 0; i < book.state.size(); ++i) {
    if (book.state[i] == ItemState::kFree) {
      a.items.push_back(static_cast<int>(i));
      book.state[i] = ItemState::kOffered;
    }
  }
  if (a.items.empty()) return;
  std::vector<BidInfo> bids;
  for (DroneId d : FpTeam(config_, ctx_.failed)) {
    const geo::Vec3 p = d == config_.id          ? ctx_.self.position_m
                        : ctx_.peers.contains(d) ? ctx_.peers.at(d).position_m
                                                 : ctx_.self.position_m;
    bids.push_back({d, 0, p});
  }
  std::vector<TeamPlan> plans =
      AllocateSingleTeam(bids, MakeItems(book.plan, a.items), config_.k);
  PendingTeam pt;
  pt.assignment.team_id = a.id * kMaxTeamsPerAuction;
  pt.assignment.delta_px_per_m = book.plan.delta_px_per_m;
  for (int i : plans.front().items) {
    pt.assignment.partitions.push_back(book.plan.partitions[i]);
  }
  pt.assignment.members =
      MatchMembersToViewpoints(bids, pt.assignment.partitions.front());
  pt.item_indices = plans.front().items;
  a.teams.push_back(std::move(pt));
  auction_ = std::move(a);
  phase_ = Phase::kAwaitAcks;
  auction_->decision_tick = ctx_.tick;
  SendDecision();
}

}  // namespace simcov::agent
