// Resolution delta by Eq. (1)-(2) of the paper.
#ifndef SIMCOV_SERVICES_CONSTELLATION_CORE_DELTA_H_
#define SIMCOV_SERVICES_CONSTELLATION_CORE_DELTA_H_

#include <vector>

#include "services/constellation/core/options.h"
#include "world/geometry.h"

namespace simcov::constellation {

struct DeltaChoice {
  double delta_px_per_m = 0;       // chosen delta, px/m
  double delta_max_px_per_m = 0;   // w / (2 D tan(alpha_H / 2)), px/m
  double delta_low_px_per_m = 0;   // lower limit searched, px/m
  double delta_high_px_per_m = 0;  // upper limit searched, px/m
  double j_mo = 0;                 // Eq. (1), unitless
  double j_nc = 0;  // Eq. (2) divided by the parallel teams, points
  double j_cq = 0;  // delta_max / delta, unitless
};

// Sum over `walls` of L_i * H_i (m^2); PAPER-NOTES item 6.
double SumLengthTimesHeight(const std::vector<geo::Wall>& walls);

// Upper delta limit for k views: the safe distance gives delta_max; for
// k >= 2 the k - 1 baselines of at least the drone separation must also fit
// into the partition width L_P = w / (2 delta) (Sec. 4.3 and docs).
double DeltaUpperLimit(const Options& options);

// J_nc, J_cq and J_mo at `delta_px_per_m`.
DeltaChoice EvaluateDelta(const Options& options, double sum_lh_m2,
                          double delta_px_per_m);

// Fixed mode: the given delta. Optimised mode: minimises J_mo over
// [delta_low, delta_high] numerically (golden section; J_mo is convex).
DeltaChoice ChooseDelta(const Options& options, double sum_lh_m2);

}  // namespace simcov::constellation

#endif  // SIMCOV_SERVICES_CONSTELLATION_CORE_DELTA_H_
