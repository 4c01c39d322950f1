#include "agents/core/role_machine.h"

#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>

#include "agents/core/agent_context.h"

namespace simcov::agent {

RoleMachine::RoleMachine(const Config& config,
                         std::function<Activity()> activity)
    : variant_(config.variant), activity_(std::move(activity)) {}

void RoleMachine::Advance(double seconds) {
  seconds_[static_cast<int>(role_)] += seconds;
}

bool RoleMachine::Allowed(Role from, Role to) {
  if (from == to) return true;
  switch (from) {
    case Role::kExplore:
      return true;  // observe, auction, cover
    case Role::kObserve:
      return to == Role::kExplore;
    case Role::kAuction:
      return to == Role::kExplore || to == Role::kCover;
    case Role::kCover:
      return to == Role::kExplore || to == Role::kAuction;
  }
  return false;
}

void RoleMachine::Set(Role to, int64_t tick, std::vector<RoleChange>* changes) {
  if (to == role_) return;
  if (!Allowed(role_, to)) {
    std::fprintf(
        stderr, "RoleMachine: illegal transition %s -> %s at tick %lld\n",
        std::string(RoleName(role_)).c_str(), std::string(RoleName(to)).c_str(),
        static_cast<long long>(tick));
    std::abort();
  }
  if (changes) changes->push_back({tick, role_, to});
  role_ = to;
}

bool RoleMachine::CanBid() const {
  const Activity a = activity_();
  return variant_ != Variant::kFP && role_ == Role::kExplore && !a.observing &&
         !a.in_team && !a.bidding && !a.auctioning;
}

bool RoleMachine::CanStartObserving() const {
  const Activity a = activity_();
  if (role_ != Role::kExplore || a.observing || a.in_team || a.bidding ||
      a.auctioning) {
    return false;
  }
  if (variant_ == Variant::kFP) return a.fp_leader;
  return true;
}

bool RoleMachine::AuctionProcessMayRun() const {
  const Activity a = activity_();
  if (variant_ == Variant::kFP || a.observing || a.bidding) return false;
  if (a.in_team) return variant_ == Variant::kAD && a.team_confirmed;
  return role_ == Role::kExplore || role_ == Role::kAuction;
}

}  // namespace simcov::agent
