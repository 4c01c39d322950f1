#include "agents/core/nav/orca.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <tuple>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"

namespace simcov::agent::nav {
namespace {

// Below this, two normals count as parallel and a length as zero.
constexpr double kEpsilon = 1e-9;

// The least horizontal distance kept from a neighbour within
// vertical_clear_m, however high above or below it is, m.
constexpr double kMinRadiusM = 0.25;

// The velocities v with normal . v >= offset; |normal| = 1.
struct HalfPlane {
  geo::Vec2 normal;
  double offset;
};

double Cross(const geo::Vec2& a, const geo::Vec2& b) {
  return a.x() * b.y() - a.y() * b.x();
}

// The unit vector `v` points along, or +x for a zero vector: two drones at
// the same place moving alike have nothing else to tell them apart.
geo::Vec2 UnitOr(const geo::Vec2& v) {
  const double length = v.norm();
  return length > kEpsilon ? geo::Vec2(v / length) : geo::Vec2(1, 0);
}

// The half of the avoidance this drone takes against one neighbour.
// `relative_position_m` is the neighbour's position minus ours,
// `relative_velocity_mps` our velocity minus the neighbour's, `r` the
// horizontal distance the two keep.
//
// The velocity obstacle VO(tau) is the cone from the origin tangent to the
// disc of radius R = r around the relative position, cut off by
// the disc of radius R / tau around relative_position / tau. `n` is the
// outward normal of VO's boundary at the point nearest the relative
// velocity and `s` how far the relative velocity lies inside VO (negative
// when outside), so that u = s n in the paper's notation. ORCA is then
// n . v >= n . v_self + s / 2. Overlapping discs use the same construction
// with tau = tick_s: leave the overlap within one control period.
HalfPlane OrcaHalfPlane(const geo::Vec2& relative_position_m,
                        const geo::Vec2& relative_velocity_mps,
                        const geo::Vec2& self_velocity_mps, double r,
                        const OrcaOptions& options) {
  const geo::Vec2& p = relative_position_m;
  const geo::Vec2& v = relative_velocity_mps;
  const double dist_sq = p.squaredNorm();
  geo::Vec2 n;
  double s;
  if (dist_sq > r * r) {
    const double inv_tau = 1 / options.time_horizon_s;
    // From the centre of the cut-off disc to the relative velocity.
    const geo::Vec2 w = v - inv_tau * p;
    const double w_dot_p = w.dot(p);
    if (w_dot_p < 0 && w_dot_p * w_dot_p > r * r * w.squaredNorm()) {
      // Nearest the cut-off arc: w points back towards the apex, outside
      // the angle the legs make with p.
      n = UnitOr(w);
      s = r * inv_tau - w.norm();
    } else {
      // Nearest a leg. A leg leaves the apex at the angle asin(r / |p|)
      // from p, on the side of p that w is on.
      const double leg = std::sqrt(dist_sq - r * r);
      geo::Vec2 direction;
      if (Cross(p, w) > 0) {
        direction = geo::Vec2(p.x() * leg - p.y() * r, p.x() * r + p.y() * leg);
        direction /= dist_sq;
        n = geo::Vec2(-direction.y(), direction.x());
      } else {
        direction =
            geo::Vec2(p.x() * leg + p.y() * r, -p.x() * r + p.y() * leg);
        direction /= dist_sq;
        n = geo::Vec2(direction.y(), -direction.x());
      }
      s = -v.dot(n);
    }
  } else {
    const double inv_tick = 1 / options.tick_s;
    const geo::Vec2 w = v - inv_tick * p;
    n = UnitOr(w);
    s = r * inv_tick - w.norm();
  }
  return {n, n.dot(self_velocity_mps) + 0.5 * s};
}

// How an objective is read by the linear programs below.
enum class Objective {
  kNearest,    // the feasible velocity nearest `target`
  kDirection,  // the feasible velocity farthest along unit `target`
};

// Best velocity on the boundary line of planes[line] that satisfies
// planes[0, line) and |v| <= max_speed. False (and `result` untouched)
// when there is none.
bool SolveOnLine(const std::vector<HalfPlane>& planes, std::size_t line,
                 double max_speed, const geo::Vec2& target, Objective objective,
                 geo::Vec2& result) {
  const HalfPlane& own = planes[line];
  // The line is base + t * along, base being its point nearest the origin.
  const geo::Vec2 base = own.offset * own.normal;
  const geo::Vec2 along(-own.normal.y(), own.normal.x());
  const double half_chord_sq = max_speed * max_speed - own.offset * own.offset;
  if (half_chord_sq < 0) return false;
  double t_min = -std::sqrt(half_chord_sq);
  double t_max = -t_min;
  for (std::size_t j = 0; j < line; ++j) {
    // planes[j] on the line: t * (n_j . along) >= offset_j - n_j . base.
    const double rate = planes[j].normal.dot(along);
    const double slack = planes[j].offset - planes[j].normal.dot(base);
    if (std::abs(rate) <= kEpsilon) {
      if (slack > kEpsilon) return false;  // parallel, the line all outside
      continue;
    }
    if (rate > 0) {
      t_min = std::max(t_min, slack / rate);
    } else {
      t_max = std::min(t_max, slack / rate);
    }
    if (t_min > t_max) return false;
  }
  double t;
  if (objective == Objective::kDirection) {
    const double gain = target.dot(along);
    // Along the line the objective does not change: the slowest velocity.
    if (std::abs(gain) <= kEpsilon) {
      t = std::clamp(0.0, t_min, t_max);
    } else {
      t = gain > 0 ? t_max : t_min;
    }
  } else {
    t = std::clamp(target.dot(along), t_min, t_max);
  }
  result = base + t * along;
  return true;
}

// The 2-D linear program: the velocity best for `objective` within every
// plane and the speed disc, planes added one at a time (each new plane
// that the current best violates puts the best on its boundary line).
// Returns planes.size() when feasible, else the index of the first plane
// that could not be met; `result` then meets all planes before it.
std::size_t SolvePlanes(const std::vector<HalfPlane>& planes, double max_speed,
                        const geo::Vec2& target, Objective objective,
                        geo::Vec2& result) {
  if (objective == Objective::kDirection) {
    result = max_speed * target;
  } else if (target.squaredNorm() > max_speed * max_speed) {
    result = max_speed * target.normalized();
  } else {
    result = target;
  }
  for (std::size_t i = 0; i < planes.size(); ++i) {
    if (planes[i].normal.dot(result) >= planes[i].offset - kEpsilon) continue;
    if (!SolveOnLine(planes, i, max_speed, target, objective, result)) {
      return i;
    }
  }
  return planes.size();
}

// The 3-D linear program of the crowded case: from planes[first_failed] on,
// the velocity in the speed disc and the first `hard` planes whose largest
// violation of any other plane, max(offset - normal . v), is least (the
// paper's program for densely packed conditions). `result` enters meeting
// planes[0, first_failed), and first_failed >= hard.
void SolveLeastViolation(const std::vector<HalfPlane>& planes, std::size_t hard,
                         std::size_t first_failed, double max_speed,
                         geo::Vec2& result) {
  double violation = 0;
  std::vector<HalfPlane> projected;
  for (std::size_t i = first_failed; i < planes.size(); ++i) {
    const HalfPlane& plane = planes[i];
    if (plane.offset - plane.normal.dot(result) <= violation) continue;
    // Among velocities that violate no earlier plane more than this one,
    // go as far into this one as the speed disc lets. Plane j violated no
    // more than plane i is (n_j - n_i) . v >= offset_j - offset_i; the
    // hard planes are kept as they are.
    projected.assign(planes.begin(), planes.begin() + hard);
    for (std::size_t j = hard; j < i; ++j) {
      const geo::Vec2 normal = planes[j].normal - plane.normal;
      const double length = normal.norm();
      // Same normal: the two violations differ by a constant, and plane j's
      // is the smaller one at `result`, so it stays so everywhere.
      if (length <= kEpsilon) continue;
      projected.push_back(
          {normal / length, (planes[j].offset - plane.offset) / length});
    }
    const geo::Vec2 before = result;
    if (SolvePlanes(projected, max_speed, plane.normal, Objective::kDirection,
                    result) < projected.size()) {
      // Only rounding makes this fail; keep the last good velocity.
      result = before;
    }
    violation = plane.offset - plane.normal.dot(result);
  }
}

// `v` no faster than `max_speed`, same direction.
geo::Vec2 Capped(const geo::Vec2& v, double max_speed) {
  return v.squaredNorm() > max_speed * max_speed
             ? geo::Vec2(max_speed * v.normalized())
             : v;
}

// The sides of the regular polygon inscribed in the disc of radius
// velocity_reach_mps around `velocity_mps`: (v - c) . n_k >= -R cos(pi/N).
std::vector<HalfPlane> ReachPlanes(const geo::Vec2& velocity_mps,
                                   const OrcaOptions& options) {
  constexpr int kSides = 16;
  const double apothem =
      options.velocity_reach_mps * std::cos(std::acos(-1.0) / kSides);
  std::vector<HalfPlane> planes;
  planes.reserve(kSides);
  for (int k = 0; k < kSides; ++k) {
    const double angle = 2 * std::acos(-1.0) * k / kSides;
    const geo::Vec2 inward(-std::cos(angle), -std::sin(angle));
    planes.push_back({inward, inward.dot(velocity_mps) - apothem});
  }
  return planes;
}

absl::Status Positive(const char* name, double value) {
  if (!(value > 0) || !std::isfinite(value)) {
    return absl::InvalidArgumentError(
        absl::StrCat(name, " must be finite and > 0, got ", value));
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status OrcaOptions::Validate() const {
  for (const auto& [name, value] :
       {std::pair<const char*, double>{"radius_m", radius_m},
        {"time_horizon_s", time_horizon_s},
        {"max_speed_mps", max_speed_mps},
        {"vertical_clear_m", vertical_clear_m},
        {"neighbour_range_m", neighbour_range_m},
        {"tick_s", tick_s},
        {"velocity_reach_mps", velocity_reach_mps}}) {
    if (absl::Status status = Positive(name, value); !status.ok()) {
      return status;
    }
  }
  return absl::OkStatus();
}

geo::Vec2 OrcaVelocity(const geo::Vec3& self_m, const geo::Vec2& velocity_mps,
                       const geo::Vec2& preferred_mps,
                       const std::vector<OrcaPeer>& peers,
                       const OrcaOptions& options) {
  const geo::Vec2 self_xy = self_m.head<2>();
  // Neighbours nearest first, ties broken on every coordinate, so that the
  // order peers arrive in does not change the result.
  std::vector<const OrcaPeer*> neighbours;
  const double range_sq = options.neighbour_range_m * options.neighbour_range_m;
  for (const OrcaPeer& peer : peers) {
    if (std::abs(peer.position_m.z() - self_m.z()) >=
        options.vertical_clear_m) {
      continue;
    }
    if ((peer.position_m.head<2>() - self_xy).squaredNorm() > range_sq) {
      continue;
    }
    neighbours.push_back(&peer);
  }
  const auto key = [&self_xy](const OrcaPeer* peer) {
    return std::make_tuple((peer->position_m.head<2>() - self_xy).squaredNorm(),
                           peer->position_m.x(), peer->position_m.y(),
                           peer->position_m.z(), peer->velocity_mps.x(),
                           peer->velocity_mps.y());
  };
  std::sort(
      neighbours.begin(), neighbours.end(),
      [&key](const OrcaPeer* a, const OrcaPeer* b) { return key(a) < key(b); });

  std::vector<HalfPlane> orca;
  orca.reserve(neighbours.size());
  const double apart = 2 * options.radius_m;
  for (const OrcaPeer* peer : neighbours) {
    // The two spheres of radius_m keep apart: a peer higher or lower needs
    // less room in the plane, sqrt(R^2 - dz^2) (a little at the least).
    const double dz = std::abs(peer->position_m.z() - self_m.z());
    const double r =
        std::sqrt(std::max(apart * apart - dz * dz, kMinRadiusM * kMinRadiusM));
    orca.push_back(OrcaHalfPlane(peer->position_m.head<2>() - self_xy,
                                 velocity_mps - peer->velocity_mps.head<2>(),
                                 velocity_mps, r, options));
  }

  const double max_speed = options.max_speed_mps;
  geo::Vec2 result;
  std::size_t failed =
      SolvePlanes(orca, max_speed, preferred_mps, Objective::kNearest, result);
  if (failed < orca.size() || result != Capped(preferred_mps, max_speed)) {
    // A neighbour constrains the velocity: the answer must lie within
    // reach of the present velocity, else the drone would still be flying
    // the old one when the constraint is next computed. The reach disc is
    // an inscribed polygon, its sides hard planes ahead of ORCA's.
    std::vector<HalfPlane> planes = ReachPlanes(velocity_mps, options);
    const std::size_t hard = planes.size();
    geo::Vec2 reachable;
    if (SolvePlanes(planes, max_speed, preferred_mps, Objective::kNearest,
                    reachable) == hard) {
      planes.insert(planes.end(), orca.begin(), orca.end());
      failed = SolvePlanes(planes, max_speed, preferred_mps,
                           Objective::kNearest, result);
      if (failed < planes.size()) {
        SolveLeastViolation(planes, hard, failed, max_speed, result);
      }
    } else if (failed < orca.size()) {
      // Faster than max_speed_mps by more than the reach (a velocity the
      // airframe never holds): ORCA alone.
      SolveLeastViolation(orca, 0, failed, max_speed, result);
    }
  }
  // The programs keep |result| <= max_speed up to rounding; make it exact.
  const double speed = result.norm();
  if (speed > max_speed) result *= std::nextafter(max_speed / speed, 0.0);
  return result;
}

}  // namespace simcov::agent::nav
