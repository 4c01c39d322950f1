#include "agents/core/nav/navigator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>
#include <utility>

#include "absl/strings/str_cat.h"

namespace simcov::agent::nav {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// The optimistic plan's horizon: no unknown column is near enough to block.
constexpr double kNoHorizonM = 1e-3;
constexpr double kLookaheadM = 1.5;       // aim this far ahead on the leg
constexpr double kLevelToleranceM = 0.5;  // level legs start this near z
constexpr double kVerticalDoneM = 0.3;    // a climb or descent ends this near
constexpr double kSwitchM = 0.3;          // a turn is taken this near
constexpr double kOffPathM = 2;           // re-plan when pushed this far off
constexpr double kMinReplanS = 0.5;       // ... at most this often
constexpr double kSnapM = 0.5;   // re-plan from the path within this of it
constexpr double kStopGain = 1;  // speed per metre to a stop, 1/s
constexpr double kHoldSpeedMps = 0.5;       // corrections while holding
constexpr double kCornerHorizonM = 40;      // turns and stops looked ahead for
constexpr double kPeerVerticalMarginM = 1;  // ... beyond vertical_clear_m
// A path this much longer than the one through unseen space is a detour
// (x factor + metres); the drone waits this long in all, per goal, for the
// shorter way to be seen.
constexpr double kDetourFactor = 1.2;
constexpr double kDetourM = 4;
constexpr double kShortcutWaitS = 4;
// A drone moving this near the direction of its path is on it: the path's
// own check covers its motion.
constexpr double kOnPathRad = 0.2;
// The camera has turned: the gimbal has had this long, the yaw is this near.
constexpr double kGimbalSettleS = 0.5;
constexpr double kAlignedRad = 0.15;
constexpr double kBackOffMarginM = 0.5;  // beyond the clearance
// Of corner_deviation_m, at a turn whose outside is not clear.
constexpr double kTightCornerFraction = 0.3;
// Peers slower than this are planned round, within this range; they count
// as a thing this far above their altitude, m.
constexpr double kStillPeerMps = 0.5;
constexpr double kPeerPlanRangeM = 40;
constexpr double kPeerTopM = 1;
// A drone on its way held this slow (by ORCA, behind a peer) for this long
// plans again (round the peer).
constexpr double kStallMps = 0.2;
constexpr double kStallS = 1.5;
// The peer it is held behind is gone round this near (beyond the discs'
// reach plus the margin), in steps of this angle, rad.
constexpr double kDetourReachM = 6;
constexpr double kDetourMarginM = 1;
constexpr double kDetourStepRad = M_PI / 6;

double Wrap(double a) {
  a = std::remainder(a, 2 * M_PI);
  if (a <= -M_PI) a += 2 * M_PI;
  return a;
}

geo::Vec2 Cap2(const geo::Vec2& v, double max) {
  const double n = v.norm();
  return n > max ? geo::Vec2(v * (max / n)) : v;
}

geo::Vec3 Cap3(const geo::Vec3& v, double max) {
  const double n = v.norm();
  return n > max ? geo::Vec3(v * (max / n)) : v;
}

double Heading(const geo::Vec2& d) { return std::atan2(d.y(), d.x()); }

geo::Vec3 At(const geo::Vec2& xy, double z) { return {xy.x(), xy.y(), z}; }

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

double Navigator::StopDistance(double speed_mps) const {
  return speed_mps * speed_mps / (2 * options_.max_accel_mps2) +
         speed_mps * options_.tick_s + options_.stop_margin_m;
}

double Navigator::SafeSpeed(double distance_m) const {
  const double free_m = distance_m - options_.stop_margin_m;
  if (!(free_m > 0)) return 0;
  if (free_m == kInf) return kInf;
  const double a = options_.max_accel_mps2, tau = options_.tick_s;
  return a * (-tau + std::sqrt(tau * tau + 2 * free_m / a));
}

double Navigator::VerticalSpeed(double dz_m) const {
  const double m =
      std::min({options_.climb_speed_mps,
                std::sqrt(2 * options_.brake_accel_mps2 * std::abs(dz_m)),
                kStopGain * 1.5 * std::abs(dz_m)});
  return dz_m >= 0 ? m : -m;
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
  // One far from the goal is planned round as a thing (Plan); the circle
  // is for the one beside the goal (a neighbouring viewpoint's holder).
  if ((block->position_m - goal_->position_m).head<2>().norm() >=
      options_.planner.clearance_m + map_.cell_m()) {
    return false;
  }
  // Round it on a circle the discs clear, in the direction whose points
  // and chords the map shows clear (the shorter if both are), then on to
  // the goal.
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
    if (!best || path.size() < best->size()) {
      best = std::move(path);
    }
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

bool Navigator::SeenNear(const geo::Vec3& p) const {
  const double c = options_.planner.clearance_m;
  return SeenDistance(p, c) < c;
}

double Navigator::SeenDistance(const geo::Vec3& p, double radius_m) const {
  const double c = options_.planner.clearance_m;
  const double bound = std::max(map_.options().ground_m, p.z() - c);
  const int x0 = map_.CellX(p.x() - radius_m);
  const int x1 = map_.CellX(p.x() + radius_m);
  const int y0 = map_.CellY(p.y() - radius_m);
  const int y1 = map_.CellY(p.y() + radius_m);
  const double half = map_.cell_m() / 2;
  double best2 = radius_m * radius_m;
  for (int iy = y0; iy <= y1; ++iy) {
    for (int ix = x0; ix <= x1; ++ix) {
      if (!(map_.Lower(ix, iy) > bound)) continue;
      const geo::Vec2 d = (map_.CellCenter(ix, iy) - p.head<2>()).cwiseAbs();
      const double ex = std::max(0.0, d.x() - half);
      const double ey = std::max(0.0, d.y() - half);
      best2 = std::min(best2, ex * ex + ey * ey);
    }
  }
  return std::sqrt(best2);
}

double Navigator::HoldVerticalForPeers(
    const geo::Vec3& p, double vz, const std::vector<NavPeer>& peers) const {
  if (vz == 0) return vz;
  for (const NavPeer& n : peers) {
    const double dz = n.position_m.z() - p.z();
    if ((n.position_m - p).head<2>().norm() < 2 * options_.orca.radius_m &&
        dz * vz > 0 &&
        std::abs(dz) < options_.orca.vertical_clear_m + kPeerVerticalMarginM) {
      return 0;  // do not climb or descend onto a peer
    }
  }
  return vz;
}

NavSetpoint Navigator::Steer(double time_s, const geo::Vec3& position_m,
                             const geo::Vec3& velocity_mps,
                             const geo::Vec3& desired_mps, double yaw_rad,
                             double pitch_rad,
                             const std::vector<NavPeer>& peers) {
  now_s_ = time_s;
  map_.CarveBody(position_m, options_.body_radius_m);
  goal_.reset();
  mode_ = Mode::kIdle;
  path_.clear();
  arrived_ = false;
  const geo::Vec3& p = position_m;
  std::vector<OrcaPeer> others;
  others.reserve(peers.size());
  for (const NavPeer& n : peers) {
    others.push_back({n.position_m, n.velocity_mps});
  }
  geo::Vec2 h = OrcaVelocity(p, velocity_mps.head<2>(), desired_mps.head<2>(),
                             others, options_.orca);
  const double c = options_.planner.clearance_m;
  const double search = c + StopDistance(options_.orca.max_speed_mps);
  const double now_clear = std::min(c, SeenDistance(p, search));
  const double speed = h.norm();
  if (speed > 1e-3) {
    const geo::Vec2 dir = h / speed;
    auto fine = [&](double s) {
      const geo::Vec3 q = p + At(dir * StopDistance(s), 0);
      return SeenDistance(q, search) >= now_clear - 1e-9;
    };
    if (!fine(speed)) {
      double lo = 0, hi = speed;
      for (int i = 0; i < 6; ++i) {
        const double mid = (lo + hi) / 2;
        (fine(mid) ? lo : hi) = mid;
      }
      h = dir * lo;
    }
  }
  double vz = HoldVerticalForPeers(p, desired_mps.z(), peers);
  if (vz < 0) {
    const geo::Vec3 q =
        p - geo::Vec3(0, 0,
                      vz * vz / (2 * options_.brake_accel_mps2) +
                          -vz * options_.tick_s + options_.stop_margin_m);
    if (SeenDistance(q, c) < std::min(c, SeenDistance(p, c))) vz = 0;
  }
  status_ = NavStatus::kSteering;
  NavSetpoint out;
  out.velocity_mps = At(h, vz);
  out.yaw_rad = Wrap(yaw_rad);
  out.pitch_rad = pitch_rad;
  return out;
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

double Navigator::KnownAhead(const geo::Vec3& p, const geo::Vec3& q,
                             double limit_m, geo::Vec2* look_dir) const {
  const PlannerOptions& rule = options_.planner;
  double acc = 0;
  geo::Vec3 from = q;
  geo::Vec2 last_dir = (path_[leg_ + 1] - path_[leg_]).head<2>().normalized();
  size_t k = leg_ + 1;
  while (acc < limit_m) {
    geo::Vec3 to;
    if (k < path_.size()) {
      if (Vertical(k - 1)) return kInf;  // the drone stops before it
      to = path_[k];
    } else if (goal_->hold) {
      return kInf;  // the drone stops at the goal
    } else {
      // Through a pass-through goal: the drone brakes beyond it.
      if (limit_m - acc < 1e-6) break;
      to = from + At(last_dir * (limit_m - acc), 0);
    }
    const geo::Vec2 d = (to - from).head<2>();
    const double len = d.norm();
    if (len < 1e-6) {
      ++k;
      continue;
    }
    const geo::Vec2 dir = d / len;
    last_dir = dir;
    const double take = std::min(len, limit_m - acc);
    auto clear = [&](double s) {
      return SegmentClear(map_, from, from + At(dir * s, 0), p, rule);
    };
    if (clear(take)) {
      acc += take;
      from = to;
      ++k;
      continue;
    }
    *look_dir = dir;
    if (!clear(0)) return acc;
    double lo = 0, hi = take;
    for (int i = 0; i < 6; ++i) {
      const double mid = (lo + hi) / 2;
      (clear(mid) ? lo : hi) = mid;
    }
    return acc + lo;
  }
  return acc;
}

Navigator::Command Navigator::Follow(const geo::Vec3& p, const geo::Vec3& v,
                                     double yaw) {
  const NavGoal& g = *goal_;
  const NavigatorOptions& o = options_;
  AdvanceLegs(p);
  Command c;
  c.status = NavStatus::kEnRoute;
  c.pitch_rad = o.travel_pitch_rad;

  const double to_goal = (g.position_m - p).norm();
  if (!g.hold && to_goal <= o.pass_radius_m) arrived_ = true;
  if (g.hold && to_goal <= o.arrive_tolerance_m &&
      v.norm() < o.arrive_speed_mps &&
      std::abs(Wrap(yaw - g.yaw_rad)) <= o.arrive_yaw_rad) {
    arrived_ = true;
  }
  if (arrived_ && g.hold && to_goal > 2 * o.arrive_tolerance_m) {
    arrived_ = false;  // pushed away: fly back
  }
  if (arrived_) {
    c.velocity_mps = Cap3(kStopGain * (g.position_m - p), kHoldSpeedMps);
    c.yaw_rad = g.hold ? g.yaw_rad : yaw;
    c.pitch_rad = g.hold ? g.pitch_rad : o.travel_pitch_rad;
    c.status = NavStatus::kArrived;
    return c;
  }

  const geo::Vec3& a = path_[leg_];
  const geo::Vec3& b = path_[leg_ + 1];
  if (Vertical(leg_)) {
    c.velocity_mps.head<2>() =
        Cap2(kStopGain * (b - p).head<2>(), kHoldSpeedMps);
    if (b.z() >= a.z()) {
      // Climbing: higher is never worse. Face the level path, and fly on
      // along it while climbing where it is known clear at the drone's
      // own altitude too (Finish keeps the stopping distance in it).
      c.velocity_mps.z() = VerticalSpeed(b.z() - p.z());
      c.yaw_rad = g.hold ? g.yaw_rad : yaw;
      for (size_t k = leg_ + 1; k + 1 < path_.size(); ++k) {
        if (!Vertical(k)) {
          const geo::Vec2 d = (path_[k + 1] - path_[k]).head<2>();
          c.yaw_rad = Heading(d);
          const geo::Vec3 from = At(p.head<2>(), p.z());
          const geo::Vec3 to = At(path_[k + 1].head<2>(), p.z());
          if (k == leg_ + 1 && d.norm() > kSwitchM &&
              std::abs(Wrap(yaw - c.yaw_rad)) < kAlignedRad &&
              SegmentClear(map_, from, to, p, o.planner)) {
            const geo::Vec2 w = (path_[k + 1] - p).head<2>();
            c.velocity_mps.head<2>() =
                w / std::max(w.norm(), 1e-9) *
                std::min(o.cruise_speed_mps, SafeSpeed(w.norm()));
            c.checked = false;
          }
          break;
        }
      }
      return c;
    }
    // Descending: only as far down as the column is seen clear (the rays
    // bound it better the lower the drone comes).
    if (!IsClear(map_, b, p, o.planner)) {
      double lo = b.z(), hi = p.z();  // clear at hi (the drone is there)
      for (int i = 0; i < 8; ++i) {
        const double mid = (lo + hi) / 2;
        (IsClear(map_, At(b.head<2>(), mid), p, o.planner) ? hi : lo) = mid;
      }
      const double room = p.z() - hi;
      if (room < kVerticalDoneM + 0.5) {
        c.yaw_rad = Wrap(yaw + sweep_sign_ *
                                   std::min(M_PI / 2, o.yaw_rate_rad_s * 0.5));
        c.pitch_rad = o.look_down_pitch_rad;
        c.status = NavStatus::kLooking;
        return c;
      }
      c.velocity_mps.z() = VerticalSpeed(-(room - 0.5));
      c.yaw_rad =
          Wrap(yaw + sweep_sign_ * std::min(M_PI / 2, o.yaw_rate_rad_s * 0.5));
      c.pitch_rad = o.look_down_pitch_rad;
      return c;
    }
    c.velocity_mps.z() = VerticalSpeed(b.z() - p.z());
    c.yaw_rad = g.hold ? g.yaw_rad : yaw;
    c.pitch_rad = g.hold && to_goal <= o.align_distance_m
                      ? g.pitch_rad
                      : o.look_down_pitch_rad;
    return c;
  }

  // A level leg. On the way down to a lower goal, it is flown as low as
  // the rest of the level path is known clear (never below the goal), so
  // that the descent over the goal is short.
  const double z_leg = a.z();
  const double z_fly = DescentFloor(p, z_leg);
  c.velocity_mps.z() = VerticalSpeed(z_fly - p.z());
  const geo::Vec2 ab = (b - a).head<2>();
  const double len = ab.norm();
  const geo::Vec2 u = ab / len;
  const double s = std::clamp((p - a).head<2>().dot(u), 0.0, len);
  const geo::Vec3 q = At(a.head<2>() + s * u, z_leg);
  c.yaw_rad = Heading(u);
  if (p.z() < z_fly - kLevelToleranceM || p.z() > z_leg + kLevelToleranceM) {
    c.velocity_mps.head<2>() =
        Cap2(kStopGain * (q - p).head<2>(), kHoldSpeedMps);
    return c;
  }

  // Speed: the cruise, braking for the stops and the turns ahead.
  auto brake = [&](double d) {
    return std::min(std::sqrt(2 * o.brake_accel_mps2 * d), kStopGain * d);
  };
  double speed = o.cruise_speed_mps;
  // From the drone itself, not its projection: pushed beside the end of
  // the leg, it is still that far from where it has to stop.
  double along = (b - p).head<2>().norm();
  geo::Vec2 dir_in = u;
  std::optional<geo::Vec3> descent_top;
  for (size_t k = leg_ + 1; k < path_.size() && along < kCornerHorizonM; ++k) {
    if (k + 1 == path_.size()) {
      if (g.hold) speed = std::min(speed, brake(along));
      break;
    }
    if (Vertical(k)) {
      speed = std::min(speed, brake(along));
      if (path_[k + 1].z() < path_[k].z()) descent_top = path_[k];
      break;
    }
    const geo::Vec2 next = (path_[k + 1] - path_[k]).head<2>();
    const geo::Vec2 dir_out = next.normalized();
    const double half_turn =
        0.5 * std::acos(std::clamp(dir_in.dot(dir_out), -1.0, 1.0));
    if (std::sin(half_turn) > 1e-6) {
      // Velocity turned at max_accel overshoots by about v^2 sin(t/2) / 2a,
      // to the outside of the turn: less where the way on past the corner
      // is not clear (a wall the path turns to run along).
      double deviation = o.corner_deviation_m;
      const geo::Vec3& corner = path_[k];
      if (!SegmentClear(map_, corner,
                        corner + At(dir_in * 2 * o.corner_deviation_m, 0), p,
                        o.planner)) {
        deviation *= kTightCornerFraction;
      }
      const double v_turn =
          std::sqrt(2 * o.max_accel_mps2 * deviation / std::sin(half_turn));
      speed = std::min(
          speed, std::sqrt(v_turn * v_turn + 2 * o.brake_accel_mps2 * along));
    }
    along += next.norm();
    dir_in = dir_out;
  }

  // Known-free rule: the stopping distance must be known clear.
  geo::Vec2 look_dir = u;
  const double known =
      KnownAhead(p, q, StopDistance(o.cruise_speed_mps) + 0.5, &look_dir);
  const double safe = SafeSpeed(known);
  const bool looking = safe < speed;
  speed = std::min(speed, safe);

  const geo::Vec2 carrot = a.head<2>() + std::min(len, s + kLookaheadM) * u;
  const geo::Vec2 to = carrot - p.head<2>();
  const geo::Vec2 dir = to.norm() > 1e-6 ? geo::Vec2(to.normalized()) : u;
  c.velocity_mps.head<2>() = speed * dir;
  c.checked = true;
  if ((q - p).head<2>().norm() <= kSnapM) {
    c.from_m = q;
    c.path_dir = u;
  }
  if (looking) {
    c.yaw_rad = Heading(look_dir);
    c.pitch_rad = o.look_pitch_rad;
    c.status = NavStatus::kLooking;
    return c;
  }
  c.yaw_rad = Heading(dir);
  const bool last_leg = leg_ + 2 == path_.size();
  if (descent_top) {
    const double d = (*descent_top - p).head<2>().norm();
    if (d <= o.descent_look_m) {
      // Let the camera see the column the drone will come down into.
      c.pitch_rad = std::clamp(std::atan2(g.position_m.z() - p.z(), d),
                               o.look_down_pitch_rad, o.look_pitch_rad);
      if (g.hold && d <= o.align_distance_m) c.yaw_rad = g.yaw_rad;
    }
  } else if (last_leg && g.hold && to_goal <= o.align_distance_m) {
    c.yaw_rad = g.yaw_rad;
    c.pitch_rad = g.pitch_rad;
  }
  return c;
}

Navigator::Command Navigator::LookAround(const geo::Vec3& p, double yaw) {
  Command c;
  c.velocity_mps = Cap3(kStopGain * (hold_m_ - p), kHoldSpeedMps);
  c.status = NavStatus::kLooking;
  if (look_ahead_) {
    c.yaw_rad = Heading((goal_->position_m - p).head<2>());
    c.pitch_rad = options_.look_pitch_rad;
    return c;
  }
  c.yaw_rad = Wrap(yaw + sweep_sign_ *
                             std::min(M_PI / 2, options_.yaw_rate_rad_s * 0.5));
  c.pitch_rad = options_.look_down_pitch_rad;
  return c;
}

Navigator::Command Navigator::BackOff(const geo::Vec3& p, double yaw) {
  Command c;
  c.yaw_rad = yaw;
  c.pitch_rad = options_.look_pitch_rad;
  c.status = NavStatus::kBackingOff;
  if (backoff_target_) {
    c.velocity_mps.head<2>() =
        Cap2(kStopGain * (*backoff_target_ - p).head<2>(),
             options_.backoff_speed_mps);
    // BackOffTarget checked the straight way there.
    c.checked = true;
    c.check_motion = false;
  }
  return c;
}

Navigator::Command Navigator::Hover(const geo::Vec3& p, double yaw,
                                    NavStatus status) const {
  Command c;
  c.yaw_rad = yaw;
  c.pitch_rad = options_.look_pitch_rad;
  if (goal_) {
    const geo::Vec2 d = (goal_->position_m - p).head<2>();
    if (d.norm() > 1) c.yaw_rad = Heading(d);
  }
  c.status = status;
  return c;
}

std::optional<geo::Vec3> Navigator::BackOffTarget(const geo::Vec3& p) const {
  // How near `p` is to what blocks it: the largest clearance it keeps.
  PlannerOptions tight = options_.planner;
  double lo = 0, hi = options_.planner.clearance_m;
  for (int i = 0; i < 8; ++i) {
    tight.clearance_m = (lo + hi) / 2;
    (IsClear(map_, p, p, tight) ? lo : hi) = tight.clearance_m;
  }
  // The way out may not come nearer than that.
  tight.clearance_m = std::max(0.98 * lo, 0.05);
  const int cx = map_.CellX(p.x()), cy = map_.CellY(p.y());
  const int r =
      static_cast<int>(std::ceil(options_.backoff_search_m / map_.cell_m()));
  std::vector<std::tuple<double, int, int>> candidates;
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      const double d = (map_.CellCenter(cx + dx, cy + dy) - p.head<2>()).norm();
      if (d <= options_.backoff_search_m) candidates.emplace_back(d, dy, dx);
    }
  }
  std::sort(candidates.begin(), candidates.end());
  // Clear with a margin, so that the drone, slowing down towards it, is
  // clear before it gets there; else clear at all.
  PlannerOptions wide = options_.planner;
  wide.clearance_m += kBackOffMarginM;
  const PlannerOptions* rules[] = {&wide, &options_.planner};
  for (const PlannerOptions* rule : rules) {
    for (const auto& [d, dy, dx] : candidates) {
      const geo::Vec3 c = At(map_.CellCenter(cx + dx, cy + dy), p.z());
      if (IsClear(map_, c, p, *rule) && SegmentClear(map_, p, c, p, tight)) {
        return c;
      }
    }
  }
  return std::nullopt;
}

NavSetpoint Navigator::Finish(const geo::Vec3& p, const geo::Vec3& v, Command c,
                              const std::vector<NavPeer>& peers) {
  if (c.path_dir.isZero()) c.from_m = p;
  std::vector<OrcaPeer> others;
  others.reserve(peers.size());
  for (const NavPeer& n : peers) {
    others.push_back({n.position_m, n.velocity_mps});
  }
  const geo::Vec2 preferred = c.velocity_mps.head<2>();
  geo::Vec2 h = OrcaVelocity(p, v.head<2>(), preferred, others, options_.orca);
  if (!c.checked || (h - preferred).norm() > 1e-3) {
    // The motion ORCA (or a hold) asks for must stop within known clear
    // space; else the fastest speed along it that does, or none.
    const double speed = h.norm();
    if (speed > 1e-3) {
      const geo::Vec2 dir = h / speed;
      auto clear = [&](double s) {
        return SegmentClear(map_, p, p + At(dir * StopDistance(s), 0), p,
                            options_.planner);
      };
      if (!clear(speed)) {
        double lo = 0, hi = speed;
        if (clear(0)) {
          for (int i = 0; i < 6; ++i) {
            const double mid = (lo + hi) / 2;
            (clear(mid) ? lo : hi) = mid;
          }
        }
        h = dir * lo;
      }
    }
  }
  // The way the drone is moving (not only the way it is told to): a turn
  // carries it on along the old way while its velocity swings round. Keep
  // no more speed along it than stops within known clear space.
  const geo::Vec2 vh = v.head<2>();
  const double moving = vh.norm();
  if (c.check_motion && moving > 0.3) {
    const geo::Vec2 u = vh / moving;
    const double along = h.dot(u);
    const bool on_path =
        !c.path_dir.isZero() && u.dot(c.path_dir) > std::cos(kOnPathRad);
    if (along > 0 && !on_path) {
      auto clear = [&](double s) {
        return SegmentClear(map_, c.from_m,
                            c.from_m + At(u * StopDistance(s), 0), p,
                            options_.planner);
      };
      if (!clear(along)) {
        double lo = 0, hi = along;
        if (clear(0)) {
          for (int i = 0; i < 6; ++i) {
            const double mid = (lo + hi) / 2;
            (clear(mid) ? lo : hi) = mid;
          }
        }
        h -= (along - lo) * u;
      }
    }
  }
  const double vz = HoldVerticalForPeers(p, c.velocity_mps.z(), peers);
  status_ = c.status;
  NavSetpoint out;
  out.velocity_mps = At(h, vz);
  out.yaw_rad = Wrap(c.yaw_rad);
  out.pitch_rad = c.pitch_rad;
  return out;
}

}  // namespace simcov::agent::nav
