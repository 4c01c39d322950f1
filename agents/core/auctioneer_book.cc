// The auctioneer's object book and team ledgers (see auctioneer.h).
#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>

#include "agents/core/auctioneer.h"

namespace simcov::agent {
namespace {

// The object a pending service request was for, taken out of `requests`;
// nullopt when `request` is not in it.
std::optional<ObjectId> TakeRequest(std::map<RequestId, ObjectId>& requests,
                                    RequestId request) {
  const auto it = requests.find(request);
  if (it == requests.end()) return std::nullopt;
  const ObjectId id = it->second;
  requests.erase(it);
  return id;
}

// Surface points kept with an object for the re-plan of its given-up
// constellations, at most.
constexpr int kMaxSeenPointsPerObject = 256;

// Given-up constellations of an object are planned again at most this often.
constexpr int kMaxReplans = 2;

// A plan keeps clear of what the map shows this far beyond the object's
// footprint (viewpoints lie up to some 50 m off a wall), m; at most this
// many such things, nearest first.
constexpr double kSeenAroundM = 60;
constexpr size_t kMaxSeenAround = 96;

// An object given up is announced released this many times, once each
// message period, unless another drone announces it as its own first.
constexpr int kReleaseRepeats = 6;

}  // namespace

// ---------------------------------------------------------------------------
// Messages and service results

void Auctioneer::Heard(DroneId from) {
  for (auto& [id, ledger] : ledgers_) {
    if (ledger.heard_tick.contains(from)) ledger.heard_tick[from] = ctx_.tick;
  }
}

void Auctioneer::OnRelease(DroneId, const Release& m) {
  if (auto it = ledgers_.find(m.team_id); it != ledgers_.end()) {
    MarkProgress(it->second, m.progress, m.skipped);
    it->second.renewing = false;
  }
}

void Auctioneer::OnHeartbeat(DroneId from, const Heartbeat& m) {
  for (auto& [id, ledger] : ledgers_) {
    if (!ledger.heard_tick.contains(from) || m.team_id != id) continue;
    if (m.in_team && m.team_items > 0) ledger.holds[from] = m.team_items;
    MarkProgress(ledger, m.team_progress, m.team_skipped);
    if (!m.in_team &&
        ledger.progress < static_cast<int>(ledger.item_indices.size()) &&
        ctx_.tick - ledger.created_tick > config_.Ticks(config_.t_c_s)) {
      ledger.renewing = false;
    }
  }
}

void Auctioneer::OnComputeResult(const ComputeResult& r) {
  if (const std::optional<ObjectId> id =
          TakeRequest(skipped_replans_, r.request_id)) {
    auto book = book_.find(*id);
    if (!r.ok || book == book_.end()) return;  // retried if replans allow
    ObjectBook& b = book->second;
    int next_id = 0;
    for (const Partition& p : b.plan.partitions) {
      next_id = std::max(next_id, p.id + 1);
    }
    for (ItemState& s : b.state) {
      if (s == ItemState::kSkipped) s = ItemState::kDone;
    }
    for (Partition p : r.plan.partitions) {
      p.id = next_id++;
      b.plan.partitions.push_back(std::move(p));
      b.state.push_back(ItemState::kFree);
    }
    next_request_tick_ = std::min(next_request_tick_, ctx_.tick);
    return;
  }
  if (const std::optional<ObjectId> adopted =
          TakeRequest(adopt_requests_, r.request_id)) {
    const ObjectId id = *adopted;
    auto k = ctx_.known.find(id);
    if (!r.ok || r.plan.partitions.empty() || k == ctx_.known.end() ||
        !k->second.model) {
      adopted_.erase(id);  // try again at the next check
      return;
    }
    ObjectBook book;
    book.id = id;
    book.model = *k->second.model;
    book.plan = r.plan;
    book.state.assign(book.plan.partitions.size(), ItemState::kFree);
    book_[id] = std::move(book);
    AnnounceOwn(id);
    next_request_tick_ = std::min(next_request_tick_, ctx_.tick);
    return;
  }
  if (auction_ && phase_ == Phase::kReplan &&
      auction_->replan_request == r.request_id) {
    auto& book = book_[auction_->object_id];
    if (r.ok && !r.plan.partitions.empty()) {
      book.plan = r.plan;
      book.state.assign(r.plan.partitions.size(), ItemState::kOffered);
      auction_->items.clear();
      for (size_t i = 0; i < book.plan.partitions.size(); ++i) {
        auction_->items.push_back(static_cast<int>(i));
      }
    }
    auction_->replan_teams = -1;  // re-planned (or kept): allocate now
    Allocate();
  }
}

// ---------------------------------------------------------------------------
// The book

double Auctioneer::OwnLoadS(ObjectId except) const {
  int pending = 0;
  for (const auto& [id, book] : book_) {
    if (id == except) continue;
    for (ItemState s : book.state) pending += s == ItemState::kFree;
  }
  return pending * config_.load_per_item_s;
}

ComputeRequest Auctioneer::MakeComputeRequest(RequestId request, ObjectId id,
                                              const geo::ObjectModel& model,
                                              int parallel_teams) const {
  ComputeRequest r;
  r.request_id = request;
  r.object_id = id;
  r.model = model;
  r.k = config_.k;
  r.parallel_teams = parallel_teams;
  std::set<ObjectId> added = {id};
  for (const auto& [other, book] : book_) {
    if (added.insert(other).second) r.others.push_back(book.model);
  }
  for (const auto& [other, k] : ctx_.known) {
    if (k.model && added.insert(other).second) r.others.push_back(*k.model);
  }
  // And everything this drone's own map shows standing around it (other
  // buildings nobody announced, obstacles), but the object itself.
  geo::Vec2 center = geo::Vec2::Zero();
  double reach_m = 0;
  for (const geo::Vec2& p : model.footprint) center += p;
  if (!model.footprint.empty()) center /= model.footprint.size();
  for (const geo::Vec2& p : model.footprint) {
    reach_m = std::max(reach_m, (p - center).norm());
  }
  std::vector<geo::ObjectModel> seen =
      motion_.SeenAround(center, reach_m + kSeenAroundM, model.footprint);
  if (seen.size() > kMaxSeenAround) seen.resize(kMaxSeenAround);
  for (geo::ObjectModel& m : seen) r.others.push_back(std::move(m));
  return r;
}

void Auctioneer::AnnounceOwn(ObjectId id, bool covered, bool released) {
  ObjectAnnouncement a;
  a.object_id = id;
  a.covered = covered;
  a.released = released;
  if (auto it = ctx_.known.find(id); it != ctx_.known.end()) {
    a.detected_tick = it->second.detected_tick;
    a.center_m = it->second.center_m;
    a.radius_m = it->second.radius_m;
  }
  if (auto it = book_.find(id); it != book_.end()) {
    a.model = it->second.model;
  } else if (auto k = ctx_.known.find(id); released && k != ctx_.known.end()) {
    a.model = k->second.model;  // given up: the model, for the next owner
  }
  ctx_.Broadcast(a, /*loopback=*/false);
}

void Auctioneer::Announce() {
  for (const auto& [id, book] : book_) AnnounceOwn(id);
  for (const ObjectId id : covered_own_) AnnounceOwn(id, /*covered=*/true);
  for (auto it = released_.begin(); it != released_.end();) {
    const auto k = ctx_.known.find(it->first);
    const bool taken = k == ctx_.known.end() ||
                       (k->second.announced_by != 0 && !k->second.released);
    if (taken || ctx_.covered.contains(it->first)) {
      it = released_.erase(it);
      continue;
    }
    AnnounceOwn(it->first, /*covered=*/false, /*released=*/true);
    it = --it->second > 0 ? std::next(it) : released_.erase(it);
  }
}

void Auctioneer::HandOver() {
  for (auto it = book_.begin(); it != book_.end();) {
    const ObjectId id = it->first;
    bool busy = auction_ && auction_->object_id == id;
    for (const auto& [team, ledger] : ledgers_) {
      busy = busy || ledger.object_id == id;
    }
    if (busy) {
      ++it;
      continue;
    }
    // The model goes with the announcement: keep it among the known.
    KnownObject& k = ctx_.known[id];
    k.id = id;
    k.model = it->second.model;
    k.has_model = true;
    k.announced_by = config_.id;
    k.released = true;
    it = book_.erase(it);
    AnnounceOwn(id, /*covered=*/false, /*released=*/true);
    released_[id] = kReleaseRepeats;
  }
}

void Auctioneer::MarkCovered(ObjectId id) {
  ctx_.covered.insert(id);
  covered_own_.insert(id);
  AnnounceOwn(id, /*covered=*/true);
}

void Auctioneer::NoteSkipped(TeamId team, int item_index,
                             const std::vector<geo::Vec2>& seen_points_m) {
  auto ledger = ledgers_.find(team);
  if (ledger == ledgers_.end() || item_index < 0 ||
      item_index >= static_cast<int>(ledger->second.item_indices.size())) {
    return;
  }
  auto book = book_.find(ledger->second.object_id);
  if (book == book_.end()) return;
  book->second.state[ledger->second.item_indices[item_index]] =
      ItemState::kSkipped;
  AppendPoints(book->second.seen_points_m, seen_points_m,
               kMaxSeenPointsPerObject);
}

void Auctioneer::ReplanSkipped() {
  for (auto it = book_.begin(); it != book_.end();) {
    ObjectBook& book = it->second;
    bool skipped = false, pending = false;
    std::set<int> walls;
    for (size_t i = 0; i < book.state.size(); ++i) {
      if (book.state[i] == ItemState::kSkipped) {
        skipped = true;
        walls.insert(book.plan.partitions[i].surface_index);
      } else if (book.state[i] != ItemState::kDone) {
        pending = true;
      }
    }
    bool waiting = false;
    for (const auto& [request, object] : skipped_replans_) {
      waiting = waiting || object == book.id;
    }
    if (!skipped || pending || waiting) {
      ++it;
      continue;
    }
    if (book.replans >= kMaxReplans) {
      it = book_.erase(it);  // given up for good
      continue;
    }
    ++book.replans;
    const RequestId request = ctx_.NewRequestId();
    skipped_replans_[request] = book.id;
    ComputeRequest r = MakeComputeRequest(request, book.id, book.model, 1);
    r.wall_indices.assign(walls.begin(), walls.end());
    r.fixed_delta_px_per_m = book.plan.delta_px_per_m;
    // What blocked the given-up viewpoints: pillars the new ones keep the
    // safe distance from (their height is not known).
    for (const geo::Vec2& q : book.seen_points_m) {
      geo::ObjectModel pillar;
      const double radius = config_.point_obstacle_radius_m;
      for (int i = 0; i < 8; ++i) {
        const double a = kPi / 8 + i * kPi / 4;
        pillar.footprint.push_back(q + radius / std::cos(kPi / 8) *
                                           geo::Vec2(std::cos(a), std::sin(a)));
      }
      pillar.height_m = config_.max_altitude_m;
      pillar.walls = geo::WallsFromFootprint(pillar.footprint, pillar.height_m);
      r.others.push_back(std::move(pillar));
    }
    ctx_.out->compute_requests.push_back(std::move(r));
    ++it;
  }
}

void Auctioneer::AdoptOrphans() {
  if (ctx_.tick % config_.Ticks(config_.message_period_s) != 0) return;
  const int64_t silent = config_.Ticks(config_.member_timeout_s);
  // The lowest-id drone still heard takes an orphan over, so that one
  // drone (with a consistent view, exactly one) plans it again; in FP the
  // lowest-id team leader (only a leader's team can cover it).
  DroneId lowest = config_.id;
  if (config_.variant == Variant::kFP) {
    const std::vector<std::vector<DroneId>> teams =
        FpTeams(config_, ctx_.failed);
    lowest = teams.empty() ? 0 : teams.front().front();
  } else {
    for (const auto& [id, p] : ctx_.peers) {
      if (ctx_.tick - p.heard_tick <= silent) lowest = std::min(lowest, id);
    }
  }
  for (auto it = ctx_.known.begin(); it != ctx_.known.end();) {
    const ObjectId id = it->first;
    KnownObject& k = it->second;
    // The drone whose book holds it: the last to announce it, else the
    // one that found it.
    const DroneId owner =
        k.announced_by != 0 ? k.announced_by : AnnouncerOf(id);
    const auto peer = ctx_.peers.find(owner);
    const bool failed = owner != config_.id && peer != ctx_.peers.end() &&
                        ctx_.tick - peer->second.heard_tick > silent;
    if (!(failed || k.released) || book_.contains(id) ||
        adopted_.contains(id) || ctx_.covered.contains(id) ||
        host_.observed_object() == id) {
      ++it;
      continue;
    }
    if (!k.model) {
      // Observed by a drone that failed before abstracting it: forget it so
      // that it is detected and observed again.
      motion_.ForgetFootprint(id);
      it = ctx_.known.erase(it);
      continue;
    }
    // Still in the owner's book when it fell silent (owners announce their
    // book every few seconds; a covered object is announced no more).
    const bool pending =
        !failed ||
        k.announced_tick + config_.Ticks(6 * config_.message_period_s) >=
            peer->second.heard_tick;
    if (pending && lowest == config_.id) {
      adopted_.insert(id);
      const RequestId request = ctx_.NewRequestId();
      adopt_requests_[request] = id;
      ctx_.out->compute_requests.push_back(
          MakeComputeRequest(request, id, *k.model, 1));
    }
    ++it;
  }
}

// ---------------------------------------------------------------------------
// Team ledgers and leases

void Auctioneer::RunLedgers() {
  for (auto it = ledgers_.begin(); it != ledgers_.end();) {
    TeamLedger& ledger = it->second;
    if (ledger.heard_tick.contains(config_.id)) {
      ledger.heard_tick[config_.id] = ctx_.tick;
      const TeamStatus own = host_.team_status();
      if (own.team_id == it->first) {
        MarkProgress(ledger, own.progress, own.skipped);
        if (own.member && own.confirmed) ledger.holds[config_.id] = own.limit;
      }
    }
    if (ledger.keep > 0) {
      bool all_gave_back = true;
      for (DroneId d : ledger.members) {
        const auto h = ledger.holds.find(d);
        all_gave_back =
            all_gave_back && h != ledger.holds.end() &&
            h->second < static_cast<int>(ledger.item_indices.size());
      }
      if (all_gave_back) ReleaseSharedTail(ledger);
    }
    const bool finished =
        ledger.progress >= static_cast<int>(ledger.item_indices.size());
    if (ledger.renewing && !finished) {
      for (const auto& [d, heard] : ledger.heard_tick) {
        if (ctx_.tick - heard > config_.Ticks(config_.member_timeout_s)) {
          ledger.renewing = false;  // a member failed
        }
      }
    }
    if (finished ||
        (!ledger.renewing && ctx_.tick >= ledger.lease_expiry_tick)) {
      // Lease over: nobody holds these constellations any more, so those
      // not captured can be auctioned again.
      auto book = book_.find(ledger.object_id);
      if (book != book_.end()) {
        for (size_t i = ledger.progress; i < ledger.item_indices.size(); ++i) {
          book->second.state[ledger.item_indices[i]] = ItemState::kFree;
        }
        if (std::all_of(book->second.state.begin(), book->second.state.end(),
                        [](ItemState s) { return s == ItemState::kDone; })) {
          const ObjectId id = book->first;
          book_.erase(book);
          MarkCovered(id);
        }
      }
      next_request_tick_ = std::min(next_request_tick_, ctx_.tick);
      it = ledgers_.erase(it);
      continue;
    }
    ++it;
  }
}

void Auctioneer::MarkProgress(TeamLedger& ledger, int progress,
                              const std::vector<int>& skipped) {
  auto it = book_.find(ledger.object_id);
  const int items = static_cast<int>(ledger.item_indices.size());
  // What anyone knows was given up stays given up.
  if (it != book_.end()) {
    for (int i : skipped) {
      if (i >= 0 && i < items) {
        it->second.state[ledger.item_indices[i]] = ItemState::kSkipped;
      }
    }
  }
  // Reports count only constellations whose outcome the reporter knows
  // (KnownProgress): given up ones are in `skipped`, the rest captured.
  progress = std::min(progress, items);
  if (progress <= ledger.progress) return;
  ledger.progress = progress;
  if (it == book_.end()) return;
  for (int i = 0; i < progress; ++i) {
    ItemState& s = it->second.state[ledger.item_indices[i]];
    if (s != ItemState::kSkipped) s = ItemState::kDone;
  }
}

std::vector<Lease> Auctioneer::RenewLeases() {
  std::vector<Lease> leases;
  for (auto& [id, ledger] : ledgers_) {
    if (!ledger.renewing) continue;
    ledger.lease_expiry_tick = ctx_.tick + config_.Ticks(config_.lease_s);
    leases.push_back({id, ledger.lease_expiry_tick, ledger.keep});
  }
  return leases;
}

// ---------------------------------------------------------------------------
// AD: sharing a long queue

void Auctioneer::ShareLongestQueue(int free_drones) {
  const int free_teams = free_drones / config_.k;
  TeamLedger* best = nullptr;
  int best_tail = 0;
  for (auto& [id, ledger] : ledgers_) {
    const int tail = ShareableItems(ledger, free_teams);
    if (tail > best_tail) {
      best = &ledger;
      best_tail = tail;
    }
  }
  if (!best) return;
  best->keep = static_cast<int>(best->item_indices.size()) - best_tail;
  best->holds.clear();
  host_.HeartbeatNow();  // tell the team now
}

int Auctioneer::ShareableItems(const TeamLedger& ledger, int free_teams) const {
  if (config_.variant != Variant::kAD || config_.share_min_items == 0 ||
      !ledger.renewing || ledger.keep > 0 || free_teams < 1) {
    return 0;
  }
  const int size = static_cast<int>(ledger.item_indices.size());
  const int remaining = size - ledger.progress;
  // The team keeps the constellation it works on and its fair share of the
  // rest; the new teams take the tail.
  const int share = (remaining + free_teams) / (free_teams + 1);
  const int tail = size - (ledger.progress + std::max(1, share));
  return tail >= config_.share_min_items ? tail : 0;
}

void Auctioneer::ReleaseSharedTail(TeamLedger& ledger) {
  int held = 0;
  for (const auto& [d, h] : ledger.holds) held = std::max(held, h);
  const int size = static_cast<int>(ledger.item_indices.size());
  if (held > 0 && held < size) {
    auto book = book_.find(ledger.object_id);
    if (book != book_.end()) {
      for (int i = std::max(held, ledger.progress); i < size; ++i) {
        book->second.state[ledger.item_indices[i]] = ItemState::kFree;
      }
    }
    ledger.item_indices.resize(held);
    next_request_tick_ = std::min(next_request_tick_, ctx_.tick);
  }
  ledger.keep = 0;
  ledger.holds.clear();
}

}  // namespace simcov::agent
