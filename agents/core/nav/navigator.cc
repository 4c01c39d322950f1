#include "agents/core/nav/navigator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>
#include <utility>

#include "absl/strings/str_cat.h"
#include "agents/core/nav/navigator_internal.h"

namespace simcov::agent::nav {
namespace {

absl::Status Prefixed(const char* prefix, const absl::Status& s) {
  if (s.ok()) return s;
  return absl::Status(s.code(), absl::StrCat(prefix, s.message()));
}

}  // namespace

std::string_view NavStatusName(NavStatus status) {
  switch (status) {
    case NavStatus::kIdle:
      return "idle";
    case NavStatus::kEnRoute:
      return "en_route";
    case NavStatus::kArrived:
      return "arrived";
    case NavStatus::kLooking:
      return "looking";
    case NavStatus::kNoPath:
      return "no_path";
    case NavStatus::kGoalBlocked:
      return "goal_blocked";
    case NavStatus::kBackingOff:
      return "backing_off";
    case NavStatus::kSteering:
      return "steering";
  }
  return "unknown";
}

absl::Status NavigatorOptions::Validate() const {
  if (absl::Status s = Prefixed("map.", map.Validate()); !s.ok()) return s;
  if (absl::Status s = Prefixed("planner.", planner.Validate()); !s.ok()) {
    return s;
  }
  if (absl::Status s = Prefixed("orca.", orca.Validate()); !s.ok()) return s;
  const std::pair<const char*, double> positive[] = {
      {"cruise_speed_mps", cruise_speed_mps},
      {"climb_speed_mps", climb_speed_mps},
      {"max_accel_mps2", max_accel_mps2},
      {"brake_accel_mps2", brake_accel_mps2},
      {"tick_s", tick_s},
      {"stop_margin_m", stop_margin_m},
      {"arrive_tolerance_m", arrive_tolerance_m},
      {"arrive_speed_mps", arrive_speed_mps},
      {"arrive_yaw_rad", arrive_yaw_rad},
      {"pass_radius_m", pass_radius_m},
      {"align_distance_m", align_distance_m},
      {"replan_period_s", replan_period_s},
      {"yaw_rate_rad_s", yaw_rate_rad_s},
      {"body_radius_m", body_radius_m},
      {"corner_deviation_m", corner_deviation_m},
      {"descent_look_m", descent_look_m},
      {"backoff_speed_mps", backoff_speed_mps},
      {"backoff_search_m", backoff_search_m},
  };
  for (const auto& [name, v] : positive) {
    if (!std::isfinite(v) || !(v > 0)) {
      return absl::InvalidArgumentError(
          absl::StrCat(name, " must be finite and > 0, got ", v));
    }
  }
  if (brake_accel_mps2 > max_accel_mps2) {
    return absl::InvalidArgumentError(absl::StrCat(
        "brake_accel_mps2 must be <= max_accel_mps2 = ", max_accel_mps2,
        ", got ", brake_accel_mps2));
  }
  const std::pair<const char*, double> pitches[] = {
      {"travel_pitch_rad", travel_pitch_rad},
      {"look_pitch_rad", look_pitch_rad},
      {"look_down_pitch_rad", look_down_pitch_rad},
  };
  for (const auto& [name, v] : pitches) {
    if (!std::isfinite(v) || std::abs(v) > M_PI / 2) {
      return absl::InvalidArgumentError(
          absl::StrCat(name, " must be finite and in [-pi/2, pi/2], got ", v));
    }
  }
  return absl::OkStatus();
}

Navigator::Navigator(const NavigatorOptions& options)
    : options_(options), optimistic_(options.planner), map_(options.map) {
  optimistic_.known_horizon_m = kNoHorizonM;
}

void Navigator::OnFrame(const MapFrame& frame) {
  map_.Insert(frame);
  ++frames_;
}

bool Navigator::ViewpointFits(const geo::Vec3& p_m) const {
  return IsClear(map_, p_m, p_m, options_.planner);
}

bool Navigator::StartClear(const geo::Vec3& p) const {
  return IsClear(map_, p, p, options_.planner);
}

NavSetpoint Navigator::Step(double time_s, const geo::Vec3& position_m,
                            const geo::Vec3& velocity_mps, double yaw_rad,
                            const std::optional<NavGoal>& goal,
                            const std::vector<NavPeer>& peers) {
  now_s_ = time_s;
  peers_ = peers;
  map_.CarveBody(position_m, options_.body_radius_m);
  if (!goal) {
    goal_.reset();
    mode_ = Mode::kIdle;
    path_.clear();
    arrived_ = false;
    Command c;
    c.yaw_rad = yaw_rad;
    c.pitch_rad = options_.travel_pitch_rad;
    c.status = NavStatus::kIdle;
    return Finish(position_m, velocity_mps, c, peers);
  }
  const bool new_goal = !goal_ ||
                        (goal->position_m - goal_->position_m).norm() > 1e-6 ||
                        goal->hold != goal_->hold;
  if (new_goal) {
    goal_ = goal;
    looking_s_ = 0;
    Replan(position_m, yaw_rad);
  } else {
    if (goal->yaw_rad != goal_->yaw_rad ||
        goal->pitch_rad != goal_->pitch_rad) {
      arrived_ = false;
    }
    goal_ = goal;
    if (stall_since_s_ >= 0 && now_s_ - stall_since_s_ >= kStallS) {
      stall_since_s_ = -1;
      if (!PlanDetour(position_m)) {
        // Held still on the path by the map itself (a turn cut too near a
        // wall): plan from where the drone is, backing off first if it
        // has to.
        mode_ = Mode::kIdle;
        Replan(position_m, yaw_rad);
      }
    } else {
      MaybeReplan(position_m, yaw_rad);
    }
  }
  Command c;
  switch (mode_) {
    case Mode::kFollow:
      c = Follow(position_m, velocity_mps, yaw_rad);
      if (c.status == NavStatus::kLooking) looking_s_ += options_.tick_s;
      break;
    case Mode::kLookAround:
      c = LookAround(position_m, yaw_rad);
      break;
    case Mode::kBackOff:
      c = BackOff(position_m, yaw_rad);
      break;
    case Mode::kHover:
    case Mode::kIdle:
      c = Hover(position_m, yaw_rad, hover_status_);
      break;
  }
  const NavSetpoint out = Finish(position_m, velocity_mps, c, peers);
  if (status_ == NavStatus::kEnRoute && out.velocity_mps.norm() < kStallMps &&
      velocity_mps.norm() < kStallMps) {
    if (stall_since_s_ < 0) stall_since_s_ = now_s_;
  } else {
    stall_since_s_ = -1;
  }
  return out;
}

void Navigator::Replan(const geo::Vec3& p, double yaw) {
  plan_time_s_ = now_s_;
  planned_version_ = plan_version_ = map_.version();
  arrived_ = false;
  backoff_target_.reset();
  // A drone a little off its path (tracking, a push) in a tight place is
  // not blocked: it re-plans from the path it was flying.
  geo::Vec3 start = p;
  if (mode_ == Mode::kFollow && path_.size() >= 2 && !StartClear(p)) {
    const geo::Vec3 q = Projection(p);
    if ((q - p).norm() <= kSnapM && IsClear(map_, q, p, options_.planner)) {
      start = q;
    }
  }
  const geo::Vec3& goal = goal_->position_m;
  const PlanResult known = Plan(start, goal, options_.planner);
  last_plan_ = known.status;
  auto take = [&](const PlanResult& r, bool optimistic) {
    path_.assign(1, start);
    path_.insert(path_.end(), r.waypoints_m.begin(), r.waypoints_m.end());
    leg_ = 0;
    path_optimistic_ = optimistic;
    path_unknown_ = optimistic || r.through_unknown;
  };
  if (known.status == PlanStatus::kFound) {
    // A detour through what was seen, where the straight way is only not
    // seen yet (right after a look around, or a turn): look at the shorter
    // way first, for a while.
    const double straight = (goal - start).head<2>().norm();
    if (looking_s_ < kShortcutWaitS &&
        known.length_m > kDetourFactor * straight + kDetourM) {
      const PlanResult seen = Plan(start, goal, optimistic_);
      if (seen.status == PlanStatus::kFound &&
          known.length_m > kDetourFactor * seen.length_m + kDetourM) {
        take(seen, true);
        mode_ = Mode::kFollow;
        return;
      }
    }
    take(known, false);
    mode_ = Mode::kFollow;
    return;
  }
  if (known.status == PlanStatus::kStartBlocked) {
    path_.clear();
    if (SeenNear(start)) {
      mode_ = Mode::kBackOff;
      backoff_target_ = BackOffTarget(p);
    } else if (mode_ != Mode::kLookAround) {
      // Nothing seen stands near, but the surroundings are not seen (or
      // only bounded from above, as the drone's own carved column is).
      mode_ = Mode::kLookAround;
      hold_m_ = p;
      look_ahead_ = false;
      const geo::Vec2 way = (goal - p).head<2>();
      sweep_sign_ = way.norm() < 1e-6 || Wrap(Heading(way) - yaw) >= 0 ? 1 : -1;
    }
    return;
  }
  // Is the way only unseen? Unknown columns taken at their highest return
  // (the start is clear under the stricter rule, so it is under this one).
  const PlanResult seen = Plan(start, goal, optimistic_);
  switch (seen.status) {
    case PlanStatus::kFound:
      take(seen, true);
      mode_ = Mode::kFollow;
      return;
    case PlanStatus::kGoalBlocked:
    case PlanStatus::kNoPath:
    case PlanStatus::kStartBlocked:
      path_.clear();
      mode_ = Mode::kHover;
      hover_status_ = seen.status == PlanStatus::kGoalBlocked
                          ? NavStatus::kGoalBlocked
                          : NavStatus::kNoPath;
      return;
  }
}

PlanResult Navigator::Plan(const geo::Vec3& start, const geo::Vec3& goal,
                           const PlannerOptions& o) {
  // Peers hovering in the way (at their viewpoints, waiting) are gone
  // round rather than pushed past: ORCA alone would stop the drone behind
  // a peer that does not move. Not those near the start or the goal (a
  // neighbouring viewpoint's holder), and only while a path around them
  // exists.
  std::vector<HeightMap::Saved> saved;
  const double keep = o.clearance_m + map_.cell_m();
  for (const NavPeer& n : peers_) {
    const geo::Vec2 q = n.position_m.head<2>();
    if (n.velocity_mps.norm() > kStillPeerMps ||
        (q - start.head<2>()).norm() < keep ||
        (q - goal.head<2>()).norm() < keep ||
        (q - start.head<2>()).norm() > kPeerPlanRangeM) {
      continue;
    }
    map_.Occupy(map_.CellX(q.x()), map_.CellY(q.y()),
                n.position_m.z() + kPeerTopM, &saved);
  }
  PlanResult r = PlanPath(map_, start, goal, o);
  ++plans_;
  if (!saved.empty()) {
    map_.Restore(saved);
    if (r.status != PlanStatus::kFound) {
      r = PlanPath(map_, start, goal, o);
      ++plans_;
    }
  }
  return r;
}

bool Navigator::PlanDetour(const geo::Vec3& p) {
  // The still peer nearest the drone that holds it back.
  const NavPeer* block = nullptr;
  double nearest = 2 * options_.orca.radius_m + kDetourReachM;
  for (const NavPeer& n : peers_) {
    const double d = (n.position_m - p).head<2>().norm();
    if (n.velocity_mps.norm() <= kStillPeerMps && d < nearest &&
        std::abs(n.position_m.z() - p.z()) < options_.orca.vertical_clear_m) {
      nearest = d;
      block = &n;
    }
  }
  if (!block || !goal_) return false;
  // One away from both ends is planned round as a thing (Plan); the circle
  // is for the one beside the goal (a neighbouring viewpoint's holder) and
  // the one beside the drone itself (two drones wanting each other's
  // place, a crowd just after take-off), which Plan leaves out.
  const double keep = options_.planner.clearance_m + map_.cell_m();
  const bool beside_goal =
      (block->position_m - goal_->position_m).head<2>().norm() < keep;
  const bool beside_self = nearest < keep;
  if (!beside_goal && !beside_self) return false;
  // Round it on a circle the discs clear, in the direction whose points
  // and chords the map shows clear, then on to the goal: the shorter if
  // both are, for the holder beside the goal; counter-clockwise first for
  // the one beside the drone, so that two drones facing each other both
  // turn the same way (and so part).
  const geo::Vec2 q = block->position_m.head<2>();
  const double radius = 2 * options_.orca.radius_m + kDetourMarginM;
  const geo::Vec3& goal = goal_->position_m;
  const double a0 = Heading(p.head<2>() - q);
  const double a1 = Heading(goal.head<2>() - q);
  std::optional<std::vector<geo::Vec3>> best;
  for (const double sign : {1.0, -1.0}) {
    double sweep = Wrap(a1 - a0);
    if (sweep * sign < 0) sweep += sign * 2 * M_PI;
    const int steps = std::max(
        1, static_cast<int>(std::ceil(std::abs(sweep) / kDetourStepRad)));
    std::vector<geo::Vec3> path = {p};
    bool ok = true;
    for (int i = 1; i <= steps && ok; ++i) {
      const double a = a0 + sweep * i / steps;
      const geo::Vec3 c =
          At(q + radius * geo::Vec2(std::cos(a), std::sin(a)), p.z());
      ok = IsClear(map_, c, p, options_.planner) &&
           SegmentClear(map_, path.back(), c, p, options_.planner);
      for (const NavPeer& n : peers_) {
        if (&n != block &&
            (n.position_m - c).head<2>().norm() < 2 * options_.orca.radius_m) {
          ok = false;
        }
      }
      path.push_back(c);
    }
    if (!ok) continue;
    const PlanResult rest = PlanPath(map_, path.back(), goal, options_.planner);
    ++plans_;
    if (rest.status != PlanStatus::kFound) continue;
    path.insert(path.end(), rest.waypoints_m.begin(), rest.waypoints_m.end());
    if (!best || (beside_goal && path.size() < best->size())) {
      best = std::move(path);
    }
    if (!beside_goal) break;
  }
  if (!best) return false;
  path_ = std::move(*best);
  leg_ = 0;
  mode_ = Mode::kFollow;
  path_optimistic_ = false;
  path_unknown_ = false;
  plan_time_s_ = now_s_;
  planned_version_ = plan_version_ = map_.version();
  arrived_ = false;
  return true;
}

double Navigator::DescentFloor(const geo::Vec3& p, double z_leg) const {
  const double z_goal = goal_->position_m.z();
  if (z_goal > z_leg - 1) return z_leg;
  // The rest of the level path, from the drone, at altitude z.
  auto clear_at = [&](double z) {
    geo::Vec3 from = At(p.head<2>(), z);
    for (size_t k = leg_; k + 1 < path_.size() && !Vertical(k); ++k) {
      const geo::Vec3 to = At(path_[k + 1].head<2>(), z);
      if (!SegmentClear(map_, from, to, p, options_.planner)) return false;
      from = to;
    }
    return true;
  };
  if (clear_at(z_goal)) return z_goal;
  double lo = z_goal, hi = z_leg;  // not clear at lo; taken clear at hi
  for (int i = 0; i < 5; ++i) {
    const double mid = (lo + hi) / 2;
    (clear_at(mid) ? hi : lo) = mid;
  }
  return hi;
}

void Navigator::MaybeReplan(const geo::Vec3& p, double yaw) {
  const bool due = now_s_ - plan_time_s_ >= options_.replan_period_s;
  const bool changed = map_.version() != planned_version_;
  switch (mode_) {
    case Mode::kIdle:
      Replan(p, yaw);
      return;
    case Mode::kHover:
      if (due && changed) Replan(p, yaw);
      return;
    case Mode::kLookAround: {
      // Around first, then along the way to the goal, so that the first
      // plan sees the straight way rather than winding through the patches
      // the sweep happened to see.
      const geo::Vec2 way = (goal_->position_m - p).head<2>();
      if (!look_ahead_) {
        if (StartClear(p)) {
          if (way.norm() < 1) {
            Replan(p, yaw);
          } else {
            look_ahead_ = true;
            look_ahead_s_ = now_s_;
            look_frame_ = -1;
          }
        } else if (due && changed) {
          Replan(p, yaw);
        }
        return;
      }
      if (look_frame_ < 0 && now_s_ - look_ahead_s_ >= kGimbalSettleS &&
          std::abs(Wrap(yaw - Heading(way))) < kAlignedRad) {
        look_frame_ = frames_;
      }
      if (look_frame_ >= 0 && frames_ > look_frame_) Replan(p, yaw);
      return;
    }
    case Mode::kBackOff:
      if (StartClear(p) ||
          (now_s_ - plan_time_s_ >= kMinReplanS &&
           ((due && changed) ||
            (backoff_target_ &&
             (*backoff_target_ - p).head<2>().norm() < kSwitchM)))) {
        Replan(p, yaw);
      }
      return;
    case Mode::kFollow:
      break;
  }
  if (arrived_) return;
  if (due && path_unknown_) {
    Replan(p, yaw);
    return;
  }
  if (!PathStillClear(p)) {
    Replan(p, yaw);
    return;
  }
  if (now_s_ - plan_time_s_ >= kMinReplanS) {
    const geo::Vec3 q = Projection(p);
    if ((q - p).head<2>().norm() > kOffPathM ||
        !IsClear(map_, q, p, options_.planner)) {
      Replan(p, yaw);
    }
  }
}

bool Navigator::PathStillClear(const geo::Vec3& p) {
  const HeightMap::Box box = map_.ChangedSince(plan_version_);
  plan_version_ = map_.version();
  if (box.empty() || path_.size() < 2) return true;
  const geo::Vec3 q = Projection(p);
  geo::Vec2 lo = q.head<2>(), hi = lo;
  for (size_t k = leg_ + 1; k < path_.size(); ++k) {
    lo = lo.cwiseMin(path_[k].head<2>());
    hi = hi.cwiseMax(path_[k].head<2>());
  }
  const double c = options_.planner.clearance_m + map_.cell_m();
  if (box.x0 > map_.CellX(hi.x() + c) || box.x1 < map_.CellX(lo.x() - c) ||
      box.y0 > map_.CellY(hi.y() + c) || box.y1 < map_.CellY(lo.y() - c)) {
    return true;
  }
  const PlannerOptions& rule =
      path_optimistic_ ? optimistic_ : options_.planner;
  geo::Vec3 prev = q;
  for (size_t k = leg_ + 1; k < path_.size(); ++k) {
    const geo::Vec3& w = path_[k];
    if ((w - prev).head<2>().norm() > 1e-6) {
      if (!SegmentClear(map_, prev, w, p, rule)) return false;
    } else if (w.z() < prev.z() && !IsClear(map_, w, p, rule)) {
      return false;  // the bottom of a descent
    }
    prev = w;
  }
  return true;
}

bool Navigator::Vertical(size_t leg) const {
  return (path_[leg + 1] - path_[leg]).head<2>().norm() < 1e-6;
}

void Navigator::AdvanceLegs(const geo::Vec3& p) {
  while (leg_ + 2 < path_.size()) {
    const geo::Vec3& a = path_[leg_];
    const geo::Vec3& b = path_[leg_ + 1];
    if (Vertical(leg_)) {
      if (std::abs(p.z() - b.z()) >= kVerticalDoneM) return;
      ++leg_;
      continue;
    }
    const double to_end = (p - b).head<2>().norm();
    if (Vertical(leg_ + 1)) {
      // The drone stops over the column before it climbs or descends.
      if (to_end >= kLevelToleranceM) return;
      ++leg_;
      continue;
    }
    const geo::Vec2 ab = (b - a).head<2>();
    const double along = (p - a).head<2>().dot(ab) / ab.squaredNorm();
    if (along < 1 && to_end >= kSwitchM) return;
    ++leg_;
  }
}

geo::Vec3 Navigator::Projection(const geo::Vec3& p) const {
  if (path_.size() < 2) return p;
  const geo::Vec3& a = path_[leg_];
  const geo::Vec3& b = path_[leg_ + 1];
  if (Vertical(leg_)) {
    return At(b.head<2>(), std::clamp(p.z(), std::min(a.z(), b.z()),
                                      std::max(a.z(), b.z())));
  }
  const geo::Vec2 ab = (b - a).head<2>();
  const double t =
      std::clamp((p - a).head<2>().dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return At(a.head<2>() + t * ab, a.z());
}

}  // namespace simcov::agent::nav
