// The broker's relay: a lockstep message exchange with a channel model
// (latency, loss, communication range). Plain C++; the gRPC layer feeds it.
//
// Protocol (see proto/simcov/v1/broker.proto): once per tick t every member
// submits what it sent during t. When every member has submitted t, the
// relay can compute the deliveries due at t + 1 for each member: envelopes
// sent at t + 1 - latency_ticks or earlier, addressed to it or broadcast by
// another member, not lost, within range — ordered (sent tick, sender, seq).
//
// Loss draws are a hash of (seed, sender, seq, receiver), so which envelopes
// are lost does not depend on thread timing or arrival order.
//
// Thread safety: none; the caller serialises access.
#ifndef SIMCOV_SERVICES_BROKER_CORE_CHANNEL_H_
#define SIMCOV_SERVICES_BROKER_CORE_CHANNEL_H_

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "world/geometry.h"

namespace simcov::broker {

struct ChannelConfig {
  int latency_ticks = 1;        // >= 1, ticks from send to delivery
  double loss_probability = 0;  // 0..0.9, per envelope and receiver
  double comm_range_m = 0;      // metres between sender and receiver; 0 = any
  uint64_t seed = 1;            // seed of the loss draws
  int expected_agents = 0;      // members to wait for before tick 0; 0 = any

  absl::Status Validate() const;
};

using DroneId = uint32_t;

// Header of an envelope; the relay never looks into the payload.
struct Header {
  DroneId from = 0;
  DroneId to = 0;  // 0 = broadcast to every other member
  int64_t sent_tick = 0;
  uint64_t seq = 0;
  int type = 0;  // payload type, only for counters
};

struct TypeCount {
  uint64_t sent = 0, delivered = 0, dropped = 0;
};

// Deterministic uniform draw in [0, 1) from the loss key.
double LossDraw(uint64_t seed, DroneId from, uint64_t seq, DroneId to);

template <class Payload>
class Relay {
 public:
  struct Item {
    Header header;
    Payload payload;
  };

  explicit Relay(ChannelConfig config) : config_(config) {}

  const ChannelConfig& config() const { return config_; }

  // A member joins; it takes part in barriers from tick `first_tick` on.
  absl::Status Join(DroneId drone, int64_t first_tick);
  // A member leaves after submitting `last_tick` (or now, if it never did).
  void Leave(DroneId drone);
  bool IsMember(DroneId drone) const { return members_.count(drone) > 0; }
  size_t member_count() const { return members_.size(); }

  // `drone` hands over what it sent during `tick` and where it was.
  // REQUIRES: Join()ed, and ticks submitted in order without gaps.
  absl::Status Submit(DroneId drone, int64_t tick, std::vector<Item> sent,
                      const geo::Vec3& position_m);

  // True when every member has submitted `tick` (and, for tick 0, the
  // expected number of members joined).
  bool Complete(int64_t tick) const;

  // What `drone` receives at `tick`. REQUIRES: Complete(tick - 1).
  // Each (envelope, receiver) pair is delivered or dropped exactly once.
  std::vector<Item> Deliver(DroneId drone, int64_t tick);

  uint64_t sent() const { return sent_; }
  uint64_t delivered() const { return delivered_; }
  uint64_t dropped() const { return dropped_; }
  const std::map<int, TypeCount>& by_type() const { return by_type_; }

 private:
  struct Member {
    int64_t next_tick = 0;  // the tick it submits next
    geo::Vec3 position_m = geo::Vec3::Zero();
    std::map<int64_t, geo::Vec3> positions;  // by tick, for range checks
  };
  struct Sent {
    Item item;
    geo::Vec3 sender_position_m;
    std::set<DroneId> handled;  // receivers it was delivered to or dropped for
  };
  void Prune();

  ChannelConfig config_;
  std::map<DroneId, Member> members_;
  int joined_ever_ = 0;
  // In (sent_tick, from, seq) order.
  std::map<std::tuple<int64_t, DroneId, uint64_t>, Sent> in_flight_;
  uint64_t sent_ = 0, delivered_ = 0, dropped_ = 0;
  std::map<int, TypeCount> by_type_;
};

}  // namespace simcov::broker

#include "services/broker/core/channel_inl.h"

#endif  // SIMCOV_SERVICES_BROKER_CORE_CHANNEL_H_
