// The navigator's controller: the setpoint along the planned path (speed
// for what is known ahead, turns, climbs and descents), holds, look-arounds
// and back-offs, ORCA among peers, and Steer for a caller's own manoeuvre.
#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>
#include <utility>

#include "agents/core/nav/navigator.h"
#include "agents/core/nav/navigator_internal.h"

namespace simcov::agent::nav {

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

double Navigator::KeptClearance(const geo::Vec3& p) const {
  PlannerOptions tight = options_.planner;
  double lo = 0, hi = options_.planner.clearance_m;
  for (int i = 0; i < 8; ++i) {
    tight.clearance_m = (lo + hi) / 2;
    (IsClear(map_, p, p, tight) ? lo : hi) = tight.clearance_m;
  }
  return std::max(0.98 * lo, 0.05);
}

std::optional<geo::Vec3> Navigator::BackOffTarget(const geo::Vec3& p) const {
  // The way out may not come nearer what blocks `p` than `p` is.
  PlannerOptions tight = options_.planner;
  tight.clearance_m = KeptClearance(p);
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
    // space; else the fastest speed along it that does, or none. Backing
    // off (inside the clearance already), within the clearance it keeps.
    PlannerOptions rule = options_.planner;
    if (!c.check_motion) rule.clearance_m = KeptClearance(p);
    const double speed = h.norm();
    if (speed > 1e-3) {
      const geo::Vec2 dir = h / speed;
      auto clear = [&](double s) {
        return SegmentClear(map_, p, p + At(dir * StopDistance(s), 0), p, rule);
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
