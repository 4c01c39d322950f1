#include "services/broker/core/channel.h"

#include <cmath>

namespace simcov::broker {
namespace {

uint64_t SplitMix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

}  // namespace

absl::Status ChannelConfig::Validate() const {
  if (latency_ticks < 1) {
    return absl::InvalidArgumentError(absl::StrCat(
        "channel.latency_ticks must be >= 1, got ", latency_ticks));
  }
  if (!(loss_probability >= 0 && loss_probability <= 0.9)) {
    return absl::InvalidArgumentError(
        absl::StrCat("channel.loss_probability must be in [0, 0.9], got ",
                     loss_probability));
  }
  if (!(comm_range_m >= 0) || !std::isfinite(comm_range_m)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "channel.comm_range_m must be finite and >= 0, got ", comm_range_m));
  }
  if (expected_agents < 0) {
    return absl::InvalidArgumentError(absl::StrCat(
        "channel.expected_agents must be >= 0, got ", expected_agents));
  }
  return absl::OkStatus();
}

double LossDraw(uint64_t seed, DroneId from, uint64_t seq, DroneId to) {
  uint64_t h = SplitMix64(seed);
  h = SplitMix64(h ^ from);
  h = SplitMix64(h ^ seq);
  h = SplitMix64(h ^ to);
  return static_cast<double>(h >> 11) * 0x1.0p-53;
}

}  // namespace simcov::broker
