// Allocation of constellations to bidders (Sec. 4.4): the OB, SB and AD
// variants as pure functions of the bids and the items on offer.
#ifndef SIMCOV_AGENTS_CORE_ALLOCATION_H_
#define SIMCOV_AGENTS_CORE_ALLOCATION_H_

#include <vector>

#include "agents/core/types.h"

namespace simcov::agent {

struct BidInfo {
  DroneId bidder = 0;
  double cost_s = 0;  // eta + load; lower is a better ("higher") bid
  geo::Vec3 position_m = geo::Vec3::Zero();
};

// An item on offer: the partition at `index` of the object's plan.
struct Item {
  int index = 0;          // into ConstellationPlan::partitions
  int surface_index = 0;  // wall index; neighbours are consecutive, cyclic
  int partition_id = 0;
  geo::Vec3 anchor_m = geo::Vec3::Zero();  // centroid of its viewpoints
};

// One team: members (member i takes viewpoint i) and item indices in the
// order the team covers them.
struct TeamPlan {
  std::vector<DroneId> members;
  std::vector<int> items;
};

// Items of `plan` at `indices`, with anchors, in (surface, id) order.
std::vector<Item> MakeItems(const ConstellationPlan& plan,
                            const std::vector<int>& indices);

// The k best bids (lowest cost; ties by id), best first.
std::vector<BidInfo> BestBids(std::vector<BidInfo> bids, size_t count);

// OB: every item to one team of the k best bidders. SB uses the same rule
// on the items of one surface. Empty when fewer than k bids.
std::vector<TeamPlan> AllocateSingleTeam(const std::vector<BidInfo>& bids,
                                         const std::vector<Item>& items, int k);

// Number of parallel teams AD forms: floor(bids / k), at most one per
// surface with items, at least 0.
int AdaptiveTeamCount(int num_bids, const std::vector<Item>& items, int k);

// AD: `AdaptiveTeamCount` teams from the best bidders, grouped by their
// direction around the object; the cyclic sequence of surfaces is split
// into that many arcs of neighbouring surfaces with balanced numbers of
// constellations, and arcs go to teams so that the summed distance from
// each team to its arc is smallest.
std::vector<TeamPlan> AllocateAdaptive(const std::vector<BidInfo>& bids,
                                       const std::vector<Item>& items, int k);

// Orders `items` for a team at `team_centre_m`: starting at the item
// nearest the team and running along the cyclic surface order in the
// direction that reaches the far end sooner.
std::vector<int> OrderForTeam(const std::vector<Item>& items,
                              const geo::Vec3& team_centre_m);

// Assigns members to the k viewpoints of `first` so that the summed
// distance is smallest; returns members in viewpoint order.
std::vector<DroneId> MatchMembersToViewpoints(
    const std::vector<BidInfo>& members, const Partition& first);

}  // namespace simcov::agent

#endif  // SIMCOV_AGENTS_CORE_ALLOCATION_H_
