#include "agents/core/motion.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "agents/core/messages.h"
#include "agents/core/nav/planner.h"
#include "agents/core/nav/seen_obstacles.h"

namespace simcov::agent {
namespace {

// A viewpoint nearer a known building than this (horizontally, below its
// roof) cannot be reached, m.
constexpr double kViewpointClearanceM = 1;
// An exploration leg runs this far ahead (or to the area's margin), m.
constexpr double kLegM = 30;
// ... and at least this far, or its heading is turned away from; so many
// turns are tried per leg.
constexpr double kMinLegM = 4;
constexpr int kLegAttempts = 8;
// A leg not done in this many times its flight time at cruise speed, plus
// this much, is given up as blocked, s.
constexpr double kLegTimeFactor = 3;
constexpr double kLegSlackS = 10;
// ... measured from where the way at cruise altitude clears when the drone
// is above a roof, within this far of it, m.
constexpr double kOverRoofM = 60;
// The FP follower's slot is re-taken when the leader's moved it this far, m.
constexpr double kSlotMoveM = 2;
// An FP follower this far to one side of its leader keeps to that side, m.
constexpr double kSideKeptM = 1;
// An FP follower waiting for its leader keeps this far from it, m.
constexpr double kGiveWayM = 10;
// The map reaches this far beyond the area (drones may be pushed out), m.
constexpr double kMapBorderM = 20;
// The planner's unknown rule, off: a column nobody saw is free unless it
// has a return (what the map has seen, only).
constexpr double kNoHorizonM = 1e-3;
// Seen groups of fewer columns are stray returns, not obstacles to plan
// around.
constexpr int kMinSeenColumns = 2;
// Seen columns this near the object's footprint are the object's own (the
// returns off a wall fall in the columns on both sides of it), m.
constexpr double kOwnColumnsM = 2;
// Take-off ends this near the cruise altitude, m.
constexpr double kTakeOffDoneM = 0.5;

// Whether `a` overlaps `b` or comes within `margin_m` of it.
bool Overlaps(const geo::Polygon& a, const geo::Polygon& b, double margin_m) {
  if (a.size() < 3 || b.size() < 3) return false;
  for (const geo::Vec2& p : a) {
    if (geo::PointInPolygon(b, p) || geo::DistanceToBoundary(b, p) < margin_m) {
      return true;
    }
  }
  for (const geo::Vec2& p : b) {
    if (geo::PointInPolygon(a, p)) return true;
  }
  return false;
}

}  // namespace

nav::NavigatorOptions NavigatorOptionsFor(const Config& config) {
  nav::NavigatorOptions o;
  o.map.min_m = config.area_min_m - geo::Vec2(kMapBorderM, kMapBorderM);
  o.map.max_m = config.area_max_m + geo::Vec2(kMapBorderM, kMapBorderM);
  o.planner.clearance_m = config.min_separation_m + kClearanceMarginM;
  o.orca.radius_m = 0.5 * (config.min_separation_m + kClearanceMarginM);
  o.orca.max_speed_mps = config.cruise_speed_mps;
  o.orca.tick_s = config.tick_s;
  o.orca.vertical_clear_m = config.min_separation_m + kClearanceMarginM;
  o.cruise_speed_mps = config.cruise_speed_mps;
  o.climb_speed_mps = config.transit_climb_speed_mps;
  o.tick_s = config.tick_s;
  o.arrive_tolerance_m = config.arrive_tolerance_m;
  o.arrive_speed_mps = config.arrive_speed_mps;
  return o;
}

Motion::Motion(const AgentContext& ctx)
    : ctx_(ctx),
      config_(ctx.config),
      options_(NavigatorOptionsFor(config_)),
      nav_(options_),
      explorer_(ExplorerOptions{.area_min_m = config_.area_min_m,
                                .area_max_m = config_.area_max_m,
                                .border_margin_m = config_.border_margin_m,
                                .min_leg_m = config_.min_leg_m},
                config_.seed * 0x9E3779B97F4A7C15ULL +
                    static_cast<uint64_t>(config_.id)) {
  seen_only_ = options_.planner;
  seen_only_.known_horizon_m = kNoHorizonM;
}

void Motion::OnFrame(const nav::MapFrame& frame) { nav_.OnFrame(frame); }

// ---------------------------------------------------------------------------
// Setpoints

MotionSetpoint Motion::GoTo(const Goal& goal) {
  target_ = goal.position_m;
  // Take-off: straight up from the ground station to the cruise altitude
  // first, the camera looking down round the drone (a drone on the ground
  // sees nothing of its surroundings to plan on).
  if (!airborne_ &&
      ctx_.self.position_m.z() < config_.cruise_altitude_m - kTakeOffDoneM) {
    const MotionSetpoint sp =
        Steer(geo::Vec3(0, 0, config_.climb_speed_mps), ctx_.self.yaw_rad, 0);
    Mark(Kind::kGoTo);
    return sp;
  }
  airborne_ = true;
  Mark(Kind::kGoTo);
  return FromNav(nav_.Step(Time(), ctx_.self.position_m, ctx_.self.velocity_mps,
                           ctx_.self.yaw_rad,
                           nav::NavGoal{.position_m = goal.position_m,
                                        .yaw_rad = goal.yaw_rad,
                                        .pitch_rad = goal.pitch_rad,
                                        .hold = goal.hold},
                           Peers()));
}

MotionSetpoint Motion::Explore() {
  const geo::Vec2 pos = Xy(ctx_.self.position_m);
  const bool continuing = leg_end_ && Continuing(Kind::kExplore);
  const bool arrived =
      continuing && (status() == nav::NavStatus::kArrived ||
                     (Xy(*leg_end_) - pos).norm() < options_.pass_radius_m);
  const bool blocked =
      continuing &&
      (Unreachable() ||
       Time() - leg_started_s_ >
           kLegTimeFactor * kLegM / config_.cruise_speed_mps + kLegSlackS);
  if (!continuing || arrived || blocked) {
    // Sec. 4.5: on along the heading, turning at the border; away from
    // what blocks the way by a random angle. A leg ends where the map
    // first shows something within the clearance of it (unseen space does
    // not count: the camera will show it on the way).
    double heading = blocked ? explorer_.OnBlocked(pos, explorer_.heading_rad())
                             : explorer_.Heading(pos, kLegM);
    // A drone above a roof (back from a high viewpoint, say) measures the
    // leg from where the way at cruise altitude clears: it flies over what
    // lies below it first, at the height it has. So does one in the
    // border's margin, from where the way inwards leaves the margin.
    const double own_z = ctx_.self.position_m.z();
    const double own_depth = explorer_.Depth(pos);
    auto leg_length = [&](double h) {
      const geo::Vec2 dir(std::cos(h), std::sin(h));
      double length = 0;
      // Still in the stretch the drone starts in: above what blocks the
      // cruise altitude, or in the border's margin (pushed there), which
      // it leaves first.
      bool leaving = true;
      for (double d = 1; d <= kLegM + kOverRoofM; d += 1) {
        const geo::Vec2 q = pos + dir * d;
        const bool in_margin = explorer_.Depth(q) < config_.border_margin_m;
        const bool seen =
            SeenBlocks(geo::Vec3(q.x(), q.y(), config_.cruise_altitude_m));
        if (!in_margin && !seen) {
          leaving = false;
          length = d;
          if (length >= kLegM) break;
          continue;
        }
        if (!leaving || (in_margin && !(explorer_.Depth(q) > own_depth)) ||
            (seen &&
             (d > kOverRoofM || SeenBlocks(geo::Vec3(q.x(), q.y(), own_z))))) {
          break;
        }
      }
      return length;
    };
    // The first heading that gives a leg of kMinLegM, else the longest of
    // those tried.
    double length = leg_length(heading);
    double best_heading = heading, best_length = length;
    for (int attempt = 0; length < kMinLegM && attempt < kLegAttempts;
         ++attempt) {
      heading = explorer_.OnBlocked(pos, heading);
      length = leg_length(heading);
      if (length > best_length) {
        best_length = length;
        best_heading = heading;
      }
    }
    heading = best_heading;
    length = best_length;
    const geo::Vec2 dir(std::cos(heading), std::sin(heading));
    leg_end_ = geo::Vec3(pos.x() + dir.x() * length, pos.y() + dir.y() * length,
                         config_.cruise_altitude_m);
    leg_started_s_ = Time();
  }
  const geo::Vec2 way = Xy(*leg_end_) - pos;
  const MotionSetpoint sp =
      GoTo({.position_m = *leg_end_,
            .yaw_rad = way.norm() > 1e-6 ? std::atan2(way.y(), way.x())
                                         : ctx_.self.yaw_rad,
            .hold = false});
  Mark(Kind::kExplore);
  return sp;
}

MotionSetpoint Motion::FollowLeader() {
  // FP: followers fly in formation beside their leader.
  const DroneId leader = FpLeader(config_, ctx_.failed);
  const auto it = ctx_.peers.find(leader);
  // A leader silent for member_timeout_s has failed. The agent notes it in
  // ctx_.failed before it flies, and the teams re-form round it (FpTeams);
  // until this drone's view of the teams says so, it explores on rather
  // than follow a silent leader.
  if (it != ctx_.peers.end() && ctx_.tick - it->second.heard_tick >
                                    config_.Ticks(config_.member_timeout_s)) {
    return Explore();
  }
  if (it == ctx_.peers.end()) return HoverAtCruise();
  const Peer& p = it->second;
  const geo::Vec3 at = PeerPositionNow(p);
  if (p.role != Role::kExplore) {
    // The leader observes or covers: the follower waits at the cruise
    // altitude, out of its way (a follower in the formation's slot stands
    // where the leader's loop round the object starts).
    const geo::Vec2 away = Xy(ctx_.self.position_m) - Xy(at);
    if (away.norm() >= kGiveWayM) return HoverAtCruise();
    const geo::Vec2 dir =
        away.norm() > 0.1 ? geo::Vec2(away.normalized()) : geo::Vec2(1, 0);
    const geo::Vec2 to = Xy(at) + dir * kGiveWayM;
    return AtCruise(0.8 * (to - Xy(ctx_.self.position_m)));
  }
  geo::Vec2 fwd = Xy(p.velocity_mps);
  fwd = fwd.norm() > 0.5 ? geo::Vec2(fwd.normalized()) : geo::Vec2(1, 0);
  const geo::Vec2 left(-fwd.y(), fwd.x());
  const std::vector<DroneId> team = FpTeam(config_, ctx_.failed);
  const int slot = static_cast<int>(
      std::find(team.begin(), team.end(), config_.id) - team.begin());
  // Odd slots on the leader's left, even ones on its right; a follower
  // already on one side stays there when the leader turns back (the slots
  // would change sides, and the followers cross each other's way).
  const double lateral = (Xy(ctx_.self.position_m) - Xy(at)).dot(left);
  const double sign = std::abs(lateral) > kSideKeptM ? (lateral > 0 ? 1 : -1)
                      : slot % 2 == 1                ? 1.0
                                                     : -1.0;
  const double side =
      sign * ((slot + 1) / 2) *
      (config_.min_separation_m + 2 * config_.separation_margin_m);
  geo::Vec3 target = at;
  target.head<2>() += left * side;
  target.z() = config_.cruise_altitude_m;
  // A slot where the map shows something: trail straight behind the
  // leader.
  if (SeenBlocks(target)) {
    target = at;
    target.head<2>() -= fwd * std::abs(side);
    target.z() = config_.cruise_altitude_m;
    if (SeenBlocks(target)) return Hover();
  }
  if (!slot_ || (*slot_ - target).norm() > kSlotMoveM ||
      !Continuing(Kind::kFollow)) {
    slot_ = target;
  }
  const MotionSetpoint sp = GoTo({.position_m = *slot_,
                                  .yaw_rad = std::atan2(fwd.y(), fwd.x()),
                                  .hold = false});
  Mark(Kind::kFollow);
  return sp;
}

MotionSetpoint Motion::Hover() {
  return Steer(geo::Vec3::Zero(), ctx_.self.yaw_rad);
}

MotionSetpoint Motion::HoverAtCruise() { return AtCruise(geo::Vec2::Zero()); }

MotionSetpoint Motion::AtCruise(const geo::Vec2& horizontal_mps) {
  return Steer(
      geo::Vec3(horizontal_mps.x(), horizontal_mps.y(),
                Clamp(config_.cruise_altitude_m - ctx_.self.position_m.z(),
                      -config_.climb_speed_mps, config_.climb_speed_mps)),
      ctx_.self.yaw_rad);
}

MotionSetpoint Motion::Steer(const geo::Vec3& v, double yaw_rad,
                             double pitch_rad) {
  Mark(Kind::kSteer);
  return FromNav(nav_.Steer(Time(), ctx_.self.position_m,
                            ctx_.self.velocity_mps, v, yaw_rad, pitch_rad,
                            Peers()));
}

geo::Vec2 Motion::HoldHorizontal(const geo::Vec2& at) const {
  geo::Vec2 v = 0.8 * (at - Xy(ctx_.self.position_m));
  if (v.norm() > 1.0) v /= v.norm();
  return v;
}

// ---------------------------------------------------------------------------
// What the drone knows of obstacles

void Motion::SetFootprint(ObjectId id, const geo::Polygon& footprint,
                          double height_m) {
  models_.SetFootprint(id, footprint, height_m);
}

void Motion::ForgetFootprint(ObjectId id) { models_.Remove(id); }

bool Motion::InsideKnownBuilding(const geo::Vec3& p) const {
  const std::optional<double> under =
      models_.HeightUnder(Xy(p), kViewpointClearanceM);
  return under && *under > p.z() - kViewpointClearanceM;
}

bool Motion::SeenBlocks(const geo::Vec3& p) const {
  return !nav::IsClear(nav_.map(), p, p, seen_only_);
}

std::vector<geo::Vec2> Motion::BlockingPoints(const geo::Vec3& p) const {
  const nav::HeightMap& map = nav_.map();
  const double c = options_.planner.clearance_m;
  const double floor = std::max(map.options().ground_m, p.z() - c);
  const double half = map.cell_m() / 2;
  std::vector<std::pair<double, geo::Vec2>> found;
  for (int iy = map.CellY(p.y() - c); iy <= map.CellY(p.y() + c); ++iy) {
    for (int ix = map.CellX(p.x() - c); ix <= map.CellX(p.x() + c); ++ix) {
      if (!(map.Lower(ix, iy) > floor)) continue;
      const geo::Vec2 centre = map.CellCenter(ix, iy);
      const geo::Vec2 d = (centre - Xy(p)).cwiseAbs();
      const double ex = std::max(0.0, d.x() - half);
      const double ey = std::max(0.0, d.y() - half);
      const double dist = std::sqrt(ex * ex + ey * ey);
      if (dist < c) found.emplace_back(dist, centre);
    }
  }
  std::stable_sort(
      found.begin(), found.end(),
      [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<geo::Vec2> out;
  for (const auto& [dist, centre] : found) {
    if (static_cast<int>(out.size()) >= kMaxSeenPoints) break;
    out.push_back(centre);
  }
  return out;
}

std::vector<geo::ObjectModel> Motion::SeenAround(
    const geo::Vec2& center_m, double radius_m,
    const geo::Polygon& exclude) const {
  std::vector<geo::ObjectModel> out;
  for (nav::SeenObstacle& s :
       nav::SeenObstacles(nav_.map(), center_m, radius_m,
                          config_.max_altitude_m, kMinSeenColumns)) {
    if (Overlaps(s.footprint, exclude, kOwnColumnsM)) continue;
    geo::ObjectModel m;
    m.footprint = std::move(s.footprint);
    m.height_m = s.height_m;
    m.walls = geo::WallsFromFootprint(m.footprint, m.height_m);
    out.push_back(std::move(m));
  }
  return out;
}

// ---------------------------------------------------------------------------
// Helpers

bool Motion::PeerInAvoidanceRange() const {
  const nav::OrcaOptions& orca = options_.orca;
  const double own_speed = Xy(ctx_.self.velocity_mps).norm();
  for (const nav::NavPeer& n : Peers()) {
    const double reach =
        2 * orca.radius_m +
        orca.time_horizon_s * (own_speed + Xy(n.velocity_mps).norm());
    if ((Xy(n.position_m) - Xy(ctx_.self.position_m)).norm() < reach &&
        std::abs(n.position_m.z() - ctx_.self.position_m.z()) <
            orca.vertical_clear_m) {
      return true;
    }
  }
  return false;
}

std::vector<nav::NavPeer> Motion::Peers() const {
  std::vector<nav::NavPeer> out;
  for (const auto& [id, p] : ctx_.peers) {
    if (id == config_.id ||
        ctx_.tick - p.heard_tick > config_.Ticks(config_.member_timeout_s)) {
      continue;
    }
    out.push_back({PeerPositionNow(p), p.velocity_mps});
  }
  return out;
}

MotionSetpoint Motion::FromNav(const nav::NavSetpoint& s) const {
  MotionSetpoint sp;
  sp.mode = MotionSetpoint::Mode::kVelocity;
  sp.velocity_mps = s.velocity_mps;
  sp.yaw_rad = s.yaw_rad;
  sp.camera_pitch_rad = s.pitch_rad;
  return sp;
}

geo::Vec3 Motion::PeerPositionNow(const Peer& p) const {
  const double age_s = Clamp(
      static_cast<double>(ctx_.tick - p.state_tick) * config_.tick_s, 0, 2);
  return p.position_m + p.velocity_mps * age_s;
}

}  // namespace simcov::agent
