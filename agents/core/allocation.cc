#include "agents/core/allocation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>

namespace simcov::agent {
namespace {

geo::Vec3 Centre(const std::vector<BidInfo>& bids) {
  geo::Vec3 c = geo::Vec3::Zero();
  for (const auto& b : bids) c += b.position_m;
  return bids.empty() ? c : geo::Vec3(c / static_cast<double>(bids.size()));
}

geo::Vec3 ItemsCentre(const std::vector<Item>& items) {
  geo::Vec3 c = geo::Vec3::Zero();
  for (const auto& it : items) c += it.anchor_m;
  return items.empty() ? c : geo::Vec3(c / static_cast<double>(items.size()));
}

double Horizontal(const geo::Vec3& a, const geo::Vec3& b) {
  return (a.head<2>() - b.head<2>()).norm();
}

}  // namespace

std::vector<Item> MakeItems(const ConstellationPlan& plan,
                            const std::vector<int>& indices) {
  std::vector<Item> items;
  for (int i : indices) {
    const Partition& p = plan.partitions[i];
    geo::Vec3 anchor = geo::Vec3::Zero();
    for (const auto& v : p.viewpoints) anchor += v.position_m;
    if (!p.viewpoints.empty())
      anchor /= static_cast<double>(p.viewpoints.size());
    items.push_back({i, p.surface_index, p.id, anchor});
  }
  std::stable_sort(items.begin(), items.end(),
                   [](const Item& a, const Item& b) {
                     return a.surface_index != b.surface_index
                                ? a.surface_index < b.surface_index
                                : a.partition_id < b.partition_id;
                   });
  return items;
}

std::vector<BidInfo> BestBids(std::vector<BidInfo> bids, size_t count) {
  std::sort(bids.begin(), bids.end(), [](const BidInfo& a, const BidInfo& b) {
    return a.cost_s != b.cost_s ? a.cost_s < b.cost_s : a.bidder < b.bidder;
  });
  if (bids.size() > count) bids.resize(count);
  return bids;
}

std::vector<int> OrderForTeam(const std::vector<Item>& items,
                              const geo::Vec3& team_centre_m) {
  const size_t n = items.size();
  if (n == 0) return {};
  size_t start = 0;
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < n; ++i) {
    const double d = (items[i].anchor_m - team_centre_m).norm();
    if (d < best) {
      best = d;
      start = i;
    }
  }
  // Items form an arc of the cyclic surface order; when the arc is the
  // whole cycle, any start works, otherwise start at the nearer end.
  auto walk = [&](size_t from, int step) {
    std::vector<int> order;
    for (size_t j = 0; j < n; ++j) {
      const long ln = static_cast<long>(n);
      const long idx =
          ((static_cast<long>(from) + step * static_cast<long>(j)) % ln + ln) %
          ln;
      order.push_back(items[idx].index);
    }
    return order;
  };
  auto path_length = [&](const std::vector<int>& order) {
    double len = 0;
    std::map<int, geo::Vec3> by_index;
    for (const auto& it : items) by_index[it.index] = it.anchor_m;
    geo::Vec3 at = team_centre_m;
    for (int i : order) {
      len += (by_index[i] - at).norm();
      at = by_index[i];
    }
    return len;
  };
  std::vector<int> best_order;
  double best_len = std::numeric_limits<double>::infinity();
  for (size_t from : {start, size_t{0}, n - 1}) {
    for (int step : {1, -1}) {
      std::vector<int> order = walk(from, step);
      const double len = path_length(order);
      if (len < best_len - 1e-9) {
        best_len = len;
        best_order = std::move(order);
      }
    }
  }
  return best_order;
}

std::vector<DroneId> MatchMembersToViewpoints(
    const std::vector<BidInfo>& members, const Partition& first) {
  std::vector<size_t> perm(members.size());
  std::iota(perm.begin(), perm.end(), 0);
  if (first.viewpoints.size() != members.size()) {
    std::vector<DroneId> ids;
    for (const auto& m : members) ids.push_back(m.bidder);
    return ids;
  }
  std::vector<size_t> best = perm;
  double best_cost = std::numeric_limits<double>::infinity();
  do {
    double cost = 0;
    for (size_t v = 0; v < perm.size(); ++v) {
      cost +=
          (members[perm[v]].position_m - first.viewpoints[v].position_m).norm();
    }
    if (cost < best_cost - 1e-9) {
      best_cost = cost;
      best = perm;
    }
  } while (std::next_permutation(perm.begin(), perm.end()));
  std::vector<DroneId> ids;
  for (size_t v : best) ids.push_back(members[v].bidder);
  return ids;
}

std::vector<TeamPlan> AllocateSingleTeam(const std::vector<BidInfo>& bids,
                                         const std::vector<Item>& items,
                                         int k) {
  if (static_cast<int>(bids.size()) < k || items.empty()) return {};
  TeamPlan team;
  std::vector<BidInfo> winners = BestBids(bids, k);
  team.items = OrderForTeam(items, Centre(winners));
  for (const auto& w : winners) team.members.push_back(w.bidder);
  return {team};
}

int AdaptiveTeamCount(int num_bids, const std::vector<Item>& items, int k) {
  std::vector<int> surfaces;
  for (const auto& it : items) surfaces.push_back(it.surface_index);
  std::sort(surfaces.begin(), surfaces.end());
  const int num_surfaces = static_cast<int>(
      std::unique(surfaces.begin(), surfaces.end()) - surfaces.begin());
  return std::max(0, std::min(num_bids / k, num_surfaces));
}

std::vector<TeamPlan> AllocateAdaptive(const std::vector<BidInfo>& bids,
                                       const std::vector<Item>& items, int k) {
  const int teams = AdaptiveTeamCount(static_cast<int>(bids.size()), items, k);
  if (teams == 0) return {};
  if (teams == 1) return AllocateSingleTeam(bids, items, k);

  // Teams: the best teams*k bidders, grouped by direction around the
  // object so each team is spatially coherent.
  const geo::Vec3 centre = ItemsCentre(items);
  std::vector<BidInfo> winners = BestBids(bids, teams * k);
  auto angle = [&](const geo::Vec3& p) {
    return std::atan2(p.y() - centre.y(), p.x() - centre.x());
  };
  std::stable_sort(winners.begin(), winners.end(),
                   [&](const BidInfo& a, const BidInfo& b) {
                     return angle(a.position_m) < angle(b.position_m);
                   });
  std::vector<std::vector<BidInfo>> groups(teams);
  for (int t = 0; t < teams; ++t) {
    groups[t].assign(winners.begin() + t * k, winners.begin() + (t + 1) * k);
  }

  // Surfaces in cyclic order with their items.
  std::vector<std::vector<Item>> surfaces;
  for (const auto& it : items) {
    if (surfaces.empty() ||
        surfaces.back().front().surface_index != it.surface_index) {
      surfaces.push_back({});
    }
    surfaces.back().push_back(it);
  }
  const int s = static_cast<int>(surfaces.size());
  const int total = static_cast<int>(items.size());

  // For each rotation of the cycle, split it into `teams` arcs with
  // balanced item counts, then match arcs to teams by least distance.
  std::vector<int> perm(teams);
  double best_cost = std::numeric_limits<double>::infinity();
  std::vector<std::vector<Item>> best_arcs;
  std::vector<int> best_perm;
  for (int rot = 0; rot < s; ++rot) {
    std::vector<std::vector<Item>> arcs(teams);
    int j = 0, taken = 0;
    for (int a = 0; a < teams; ++a) {
      const int arcs_after = teams - a - 1;
      // At least one surface per arc; close the arc at its share of items
      // while leaving a surface for every later arc.
      do {
        const auto& surface = surfaces[(rot + j) % s];
        arcs[a].insert(arcs[a].end(), surface.begin(), surface.end());
        taken += static_cast<int>(surface.size());
        ++j;
      } while (j < s - arcs_after && taken * teams < total * (a + 1));
    }
    bool all_filled = true;
    for (const auto& a : arcs) all_filled = all_filled && !a.empty();
    if (!all_filled) continue;
    std::iota(perm.begin(), perm.end(), 0);
    do {
      double cost = 0;
      for (int t = 0; t < teams; ++t) {
        const geo::Vec3 team_centre = Centre(groups[t]);
        double nearest = std::numeric_limits<double>::infinity();
        for (const auto& it : arcs[perm[t]]) {
          nearest = std::min(nearest, Horizontal(it.anchor_m, team_centre));
        }
        cost += nearest;
      }
      // Balance: the largest arc bounds the parallel coverage time.
      size_t largest = 0;
      for (const auto& a : arcs) largest = std::max(largest, a.size());
      cost += 1e-3 * static_cast<double>(largest);
      if (cost < best_cost - 1e-9) {
        best_cost = cost;
        best_arcs = arcs;
        best_perm = perm;
      }
    } while (teams <= 6 && std::next_permutation(perm.begin(), perm.end()));
  }
  if (best_arcs.empty()) return AllocateSingleTeam(bids, items, k);

  std::vector<TeamPlan> plans(teams);
  for (int t = 0; t < teams; ++t) {
    plans[t].items = OrderForTeam(best_arcs[best_perm[t]], Centre(groups[t]));
    for (const auto& m : groups[t]) plans[t].members.push_back(m.bidder);
  }
  return plans;
}

}  // namespace simcov::agent
