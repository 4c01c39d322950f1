// Template definitions of Relay; included by channel.h only.
#ifndef SIMCOV_SERVICES_BROKER_CORE_CHANNEL_INL_H_
#define SIMCOV_SERVICES_BROKER_CORE_CHANNEL_INL_H_

#include <algorithm>

#include "absl/strings/str_cat.h"

namespace simcov::broker {

template <class Payload>
absl::Status Relay<Payload>::Join(DroneId drone, int64_t first_tick) {
  if (drone == 0) {
    return absl::InvalidArgumentError("hello.drone_id must be >= 1, got 0");
  }
  if (members_.count(drone)) {
    return absl::AlreadyExistsError(
        absl::StrCat("drone ", drone, " is already connected"));
  }
  Member member;
  member.next_tick = first_tick;
  members_[drone] = member;
  ++joined_ever_;
  return absl::OkStatus();
}

template <class Payload>
void Relay<Payload>::Leave(DroneId drone) {
  members_.erase(drone);
  Prune();
}

template <class Payload>
absl::Status Relay<Payload>::Submit(DroneId drone, int64_t tick,
                                    std::vector<Item> sent,
                                    const geo::Vec3& position_m) {
  auto it = members_.find(drone);
  if (it == members_.end()) {
    return absl::FailedPreconditionError(
        absl::StrCat("drone ", drone, " is not connected"));
  }
  Member& member = it->second;
  if (tick != member.next_tick) {
    return absl::InvalidArgumentError(
        absl::StrCat("up.tick must be ", member.next_tick, " for drone ", drone,
                     ", got ", tick));
  }
  if (!position_m.allFinite()) {
    return absl::InvalidArgumentError(
        absl::StrCat("up.position must be finite for drone ", drone));
  }
  for (const Item& item : sent) {
    if (item.header.from != drone) {
      return absl::InvalidArgumentError(absl::StrCat(
          "envelope.from must be ", drone, ", got ", item.header.from));
    }
    if (item.header.sent_tick != tick) {
      return absl::InvalidArgumentError(
          absl::StrCat("envelope.sent_tick must be ", tick, ", got ",
                       item.header.sent_tick));
    }
    if (item.header.to == drone) {
      return absl::InvalidArgumentError(
          absl::StrCat("envelope.to must not be the sender (", drone, ")"));
    }
    const auto key = std::make_tuple(tick, drone, item.header.seq);
    if (in_flight_.count(key)) {
      return absl::InvalidArgumentError(
          absl::StrCat("envelope.seq ", item.header.seq, " of drone ", drone,
                       " at tick ", tick, " is a duplicate"));
    }
  }
  member.position_m = position_m;
  member.positions[tick] = position_m;
  for (Item& item : sent) {
    ++sent_;
    ++by_type_[item.header.type].sent;
    const auto key = std::make_tuple(tick, drone, item.header.seq);
    in_flight_.emplace(key, Sent{std::move(item), position_m, {}});
  }
  ++member.next_tick;
  return absl::OkStatus();
}

template <class Payload>
bool Relay<Payload>::Complete(int64_t tick) const {
  if (tick < 0) return true;
  if (joined_ever_ < config_.expected_agents) return false;
  for (const auto& [id, member] : members_) {
    if (member.next_tick <= tick) return false;
  }
  return true;
}

template <class Payload>
std::vector<typename Relay<Payload>::Item> Relay<Payload>::Deliver(
    DroneId drone, int64_t tick) {
  std::vector<Item> out;
  auto self = members_.find(drone);
  if (self == members_.end()) return out;
  const int64_t due = tick - config_.latency_ticks;
  for (auto& [key, sent] : in_flight_) {
    if (std::get<0>(key) > due) break;
    const Header& h = sent.item.header;
    if (h.from == drone || (h.to != 0 && h.to != drone)) continue;
    if (!sent.handled.insert(drone).second) continue;
    TypeCount& count = by_type_[h.type];
    bool lost =
        config_.loss_probability > 0 &&
        LossDraw(config_.seed, h.from, h.seq, drone) < config_.loss_probability;
    if (!lost && config_.comm_range_m > 0) {
      // Receiver position at the tick it was sent (its own last report).
      const auto& positions = self->second.positions;
      auto at = positions.upper_bound(h.sent_tick);
      const geo::Vec3 receiver = at == positions.begin()
                                     ? self->second.position_m
                                     : std::prev(at)->second;
      lost = (receiver - sent.sender_position_m).norm() > config_.comm_range_m;
    }
    if (lost) {
      ++dropped_;
      ++count.dropped;
      continue;
    }
    ++delivered_;
    ++count.delivered;
    out.push_back(sent.item);
  }
  Prune();
  return out;
}

template <class Payload>
void Relay<Payload>::Prune() {
  // An envelope can go once every current member has handled it (or could
  // never receive it). Members that join later do not get old envelopes.
  for (auto it = in_flight_.begin(); it != in_flight_.end();) {
    const Header& h = it->second.item.header;
    bool pending = false;
    for (const auto& [id, member] : members_) {
      if (id == h.from || (h.to != 0 && h.to != id)) continue;
      if (!it->second.handled.count(id)) {
        pending = true;
        break;
      }
    }
    it = pending ? std::next(it) : in_flight_.erase(it);
  }
  // Positions older than the oldest envelope in flight are not needed.
  const int64_t oldest =
      in_flight_.empty() ? INT64_MAX : std::get<0>(in_flight_.begin()->first);
  for (auto& [id, member] : members_) {
    while (member.positions.size() > 1 &&
           std::next(member.positions.begin())->first <= oldest) {
      member.positions.erase(member.positions.begin());
    }
  }
}

}  // namespace simcov::broker

#endif  // SIMCOV_SERVICES_BROKER_CORE_CHANNEL_INL_H_
