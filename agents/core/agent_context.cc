#include "agents/core/agent_context.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace simcov::agent {

void AgentContext::Send(DroneId to, Payload payload) {
  Envelope e{config.id, to, tick, std::move(payload)};
  if (to == config.id) {
    self_queue.push_back(std::move(e));
  } else {
    out->outbox.push_back(std::move(e));
  }
}

void AgentContext::Broadcast(Payload payload, bool loopback) {
  Envelope e{config.id, 0, tick, std::move(payload)};
  if (loopback) self_queue.push_back(e);
  out->outbox.push_back(std::move(e));
}

void AgentContext::NoteFailures() {
  const int64_t silent = config.Ticks(config.member_timeout_s);
  for (const auto& [id, peer] : peers) {
    if (tick - peer.heard_tick > silent) failed.insert(id);
  }
}

std::optional<ObjectId> AgentContext::Associate(const geo::Vec2& p) const {
  for (const auto& [id, k] : known) {
    if ((p - k.center_m).norm() <= k.radius_m + config.association_margin_m) {
      return id;
    }
  }
  return std::nullopt;
}

double Wrap(double a) { return std::remainder(a, 2 * kPi); }

double Clamp(double v, double lo, double hi) {
  return std::max(lo, std::min(hi, v));
}

std::vector<std::vector<DroneId>> FpTeams(const Config& config,
                                          const std::set<DroneId>& failed) {
  const int k = config.k;
  const int fixed = config.num_drones / k;
  std::vector<std::vector<DroneId>> teams;
  std::vector<DroneId> pool;
  for (int t = 0; t < fixed; ++t) {
    std::vector<DroneId> team;
    for (int i = 1; i <= k; ++i) {
      if (!failed.contains(t * k + i)) team.push_back(t * k + i);
    }
    if (static_cast<int>(team.size()) == k) {
      teams.push_back(std::move(team));
    } else {
      pool.insert(pool.end(), team.begin(), team.end());
    }
  }
  for (DroneId d = fixed * k + 1; d <= config.num_drones; ++d) {
    if (!failed.contains(d)) pool.push_back(d);
  }
  std::sort(pool.begin(), pool.end());
  for (size_t i = 0; i + k <= pool.size(); i += k) {
    teams.emplace_back(pool.begin() + i, pool.begin() + i + k);
  }
  std::sort(teams.begin(), teams.end());
  return teams;
}

std::vector<DroneId> FpTeam(const Config& config,
                            const std::set<DroneId>& failed) {
  for (std::vector<DroneId>& team : FpTeams(config, failed)) {
    if (std::find(team.begin(), team.end(), config.id) != team.end()) {
      return std::move(team);
    }
  }
  return {};
}

DroneId FpLeader(const Config& config, const std::set<DroneId>& failed) {
  const std::vector<DroneId> team = FpTeam(config, failed);
  return team.empty() ? 0 : team.front();
}

double EtaS(const Config& config, const geo::Vec3& from,
            const std::vector<OfferedItem>& items) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& it : items) {
    best = std::min(best, (it.first_viewpoint_m - from).norm());
  }
  return best / config.cruise_speed_mps;
}

void AppendPoints(std::vector<geo::Vec2>& to, const std::vector<geo::Vec2>& add,
                  int max_count) {
  for (const geo::Vec2& q : add) {
    if (static_cast<int>(to.size()) >= max_count) return;
    bool known = false;
    for (const geo::Vec2& p : to) known = known || (p - q).norm() < 1.0;
    if (!known) to.push_back(q);
  }
}

void Extent(const std::vector<geo::Vec2>& points, geo::Vec2& center,
            double& radius) {
  if (points.empty()) return;
  center = geo::Vec2::Zero();
  for (const auto& p : points) center += p;
  center /= static_cast<double>(points.size());
  radius = 0;
  for (const auto& p : points) radius = std::max(radius, (p - center).norm());
}

}  // namespace simcov::agent
