// Exploration heuristic of Sec. 4.5: leave the ground station in a random
// direction, fly straight until a detection, an obstacle or the border; at
// the border (or an obstacle) turn by a random angle that keeps the drone
// inside the area. Deterministic for a given seed.
#ifndef SIMCOV_AGENTS_CORE_EXPLORER_H_
#define SIMCOV_AGENTS_CORE_EXPLORER_H_

#include <cstdint>
#include <random>

#include "world/geometry.h"

namespace simcov::agent {

struct ExplorerOptions {
  geo::Vec2 area_min_m = geo::Vec2(-120, -120);  // area rectangle, m
  geo::Vec2 area_max_m = geo::Vec2(120, 120);
  double border_margin_m = 5;  // turn when the next step would come this near
  double min_leg_m = 20;       // a new heading must stay inside this far, m
  // Headings within this angle of a blocked direction are not chosen, rad.
  double blocked_cone_rad = 1.0471975511965976;
};

class Explorer {
 public:
  // The first heading is uniform in [0, 2 pi) (leaving the ground station).
  Explorer(const ExplorerOptions& options, uint64_t seed);

  // Heading to fly now from `position_m` (radians). Turns by a random angle
  // when flying on `lookahead_m` further would come within the border
  // margin; the new heading keeps the drone inside for min_leg_m.
  double Heading(const geo::Vec2& position_m, double lookahead_m);

  // Something blocks the way in direction `blocked_heading_rad`: choose a
  // random new heading outside the blocked cone around it that stays
  // inside the area.
  double OnBlocked(const geo::Vec2& position_m, double blocked_heading_rad);

  double heading_rad() const { return heading_rad_; }
  int turns() const { return turns_; }

  // True when p is inside the area shrunk by `margin_m`.
  bool Inside(const geo::Vec2& p, double margin_m) const;
  // How far inside the area's border p is (negative outside), m.
  double Depth(const geo::Vec2& p) const;

 private:
  double RandomInsideHeading(const geo::Vec2& position_m, bool avoid_cone,
                             double blocked_heading_rad);

  ExplorerOptions options_;
  std::mt19937_64 rng_;
  double heading_rad_ = 0;
  int turns_ = 0;
};

}  // namespace simcov::agent

#endif  // SIMCOV_AGENTS_CORE_EXPLORER_H_
