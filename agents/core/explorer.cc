#include "agents/core/explorer.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace simcov::agent {
namespace {

constexpr int kMaxTries = 64;

double AngleDiff(double a, double b) {
  double d = std::remainder(a - b, 2 * std::numbers::pi);
  return std::abs(d);
}

}  // namespace

Explorer::Explorer(const ExplorerOptions& options, uint64_t seed)
    : options_(options), rng_(seed) {
  std::uniform_real_distribution<double> uniform(0, 2 * std::numbers::pi);
  heading_rad_ = uniform(rng_);
}

bool Explorer::Inside(const geo::Vec2& p, double margin_m) const {
  return p.x() >= options_.area_min_m.x() + margin_m &&
         p.x() <= options_.area_max_m.x() - margin_m &&
         p.y() >= options_.area_min_m.y() + margin_m &&
         p.y() <= options_.area_max_m.y() - margin_m;
}

double Explorer::Depth(const geo::Vec2& p) const {
  return std::min(
      {p.x() - options_.area_min_m.x(), options_.area_max_m.x() - p.x(),
       p.y() - options_.area_min_m.y(), options_.area_max_m.y() - p.y()});
}

double Explorer::Heading(const geo::Vec2& position_m, double lookahead_m) {
  const geo::Vec2 dir(std::cos(heading_rad_), std::sin(heading_rad_));
  if (!Inside(position_m + dir * lookahead_m, options_.border_margin_m)) {
    heading_rad_ = RandomInsideHeading(position_m, /*avoid_cone=*/false, 0);
    ++turns_;
  }
  return heading_rad_;
}

double Explorer::OnBlocked(const geo::Vec2& position_m,
                           double blocked_heading_rad) {
  heading_rad_ =
      RandomInsideHeading(position_m, /*avoid_cone=*/true, blocked_heading_rad);
  ++turns_;
  return heading_rad_;
}

double Explorer::RandomInsideHeading(const geo::Vec2& position_m,
                                     bool avoid_cone, double blocked) {
  std::uniform_real_distribution<double> uniform(0, 2 * std::numbers::pi);
  // Rejection sampling: a random angle whose leg stays inside the area.
  for (int i = 0; i < kMaxTries; ++i) {
    const double h = uniform(rng_);
    if (avoid_cone && AngleDiff(h, blocked) < options_.blocked_cone_rad) {
      continue;
    }
    const geo::Vec2 end =
        position_m + geo::Vec2(std::cos(h), std::sin(h)) * options_.min_leg_m;
    if (Inside(end, options_.border_margin_m)) return h;
  }
  // Near a corner with a tight margin: head for the centre of the area.
  const geo::Vec2 centre = 0.5 * (options_.area_min_m + options_.area_max_m);
  const geo::Vec2 to = centre - position_m;
  if (to.norm() < 1e-9) return uniform(rng_);
  return std::atan2(to.y(), to.x());
}

}  // namespace simcov::agent
