// Reciprocal collision avoidance between drones (ORCA: van den Berg, Guy,
// Lin, Manocha, "Reciprocal n-body collision avoidance", ISRR 2009), in the
// horizontal plane, over the positions and velocities peers broadcast.
//
// Each drone picks the velocity nearest its preferred one among those that,
// for `time_horizon_s`, keep every neighbour farther than the sum of the two
// radii, assuming each neighbour takes half the avoidance. The drones are
// spheres: a neighbour higher or lower by dz is kept sqrt(R^2 - dz^2) away
// in the plane (R the sum of the radii), so that the two keep R in space.
// Peers far enough above or below (vertical gap at least
// `vertical_clear_m`) are left out.
// When the constraints admit no velocity (crowded), the velocity that
// violates them least is taken (the paper's 3-D linear program fallback).
//
// A pure function of its inputs, so it can run wherever the setpoint is
// computed, between an agent's decisions included.
#ifndef SIMCOV_AGENTS_CORE_NAV_ORCA_H_
#define SIMCOV_AGENTS_CORE_NAV_ORCA_H_

#include <vector>

#include "absl/status/status.h"
#include "world/geometry.h"

namespace simcov::agent::nav {

struct OrcaOptions {
  // Radius of each drone's disc; two drones keep 2 x radius_m apart. The
  // 3 m separation plus a margin: 2 x 1.75 m.
  double radius_m = 1.75;
  double time_horizon_s = 4;      // look-ahead for peers, s
  double max_speed_mps = 5;       // speed limit of the result, m/s
  double vertical_clear_m = 3.5;  // peers this far above/below are ignored
  double neighbour_range_m = 25;  // peers horizontally farther are ignored, m
  double tick_s = 0.05;           // control period (ORCA's time step), s
  // While a neighbour constrains it, the velocity chosen lies within this
  // of the present one (m/s). ORCA assumes the new velocity is flown at
  // once; an airframe limited to an acceleration a reaches one dv away
  // after dv / a, drifting up to dv^2 / (2 a) off the track ORCA planned,
  // and a velocity out of reach can flip the side a pair passes on before
  // either gets there. 1.5 m/s at 4 m/s^2: 0.28 m, inside the margin
  // radius_m leaves beyond the 3 m separation.
  double velocity_reach_mps = 1.5;
  // OK when every field is finite and positive; names the bad field.
  absl::Status Validate() const;
};

struct OrcaPeer {
  geo::Vec3 position_m = geo::Vec3::Zero();
  geo::Vec3 velocity_mps = geo::Vec3::Zero();
};

// The horizontal velocity (m/s) for a drone at `self_m` moving at
// `velocity_mps` that wants `preferred_mps`; never faster than
// max_speed_mps, and `preferred_mps` (capped) itself when no neighbour
// constrains it. When one does, the result lies within velocity_reach_mps
// of `velocity_mps` (inside the 16-sided polygon inscribed in that circle),
// the least violation within reach when no velocity there meets every
// neighbour. Discs that already overlap are given a velocity that parts
// them within one tick_s, as far as the reach and max_speed_mps allow. The
// order of `peers` does not change the result. `peers` excludes the drone
// itself: a peer at the same place moving alike cannot be told apart, and
// is avoided towards +x.
//
// The separation assumes each drone flies its setpoint at once; an airframe
// that follows it with a lag or an acceleration limit uses up part of the
// margin radius_m leaves, bounded by the reach.
//
// REQUIRES: options.Validate().ok().
geo::Vec2 OrcaVelocity(const geo::Vec3& self_m, const geo::Vec2& velocity_mps,
                       const geo::Vec2& preferred_mps,
                       const std::vector<OrcaPeer>& peers,
                       const OrcaOptions& options);

}  // namespace simcov::agent::nav

#endif  // SIMCOV_AGENTS_CORE_NAV_ORCA_H_
