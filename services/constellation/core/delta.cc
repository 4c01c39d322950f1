#include "services/constellation/core/delta.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace simcov::constellation {

double SumLengthTimesHeight(const std::vector<geo::Wall>& walls) {
  double sum = 0;
  for (const geo::Wall& w : walls) sum += w.LengthM() * w.height_m;
  return sum;
}

double DeltaUpperLimit(const Options& options) {
  const double delta_max =
      options.camera.DeltaMaxPxPerM(options.safe_distance_m);
  if (options.k < 2 || options.drone_separation_m <= 0) return delta_max;
  // k cameras need (k - 1) * separation <= L_P = w / (2 delta).
  const double by_separation =
      options.camera.width_px /
      (2.0 * (options.k - 1) * options.drone_separation_m);
  return std::min(delta_max, by_separation);
}

DeltaChoice EvaluateDelta(const Options& options, double sum_lh_m2,
                          double delta_px_per_m) {
  DeltaChoice c;
  c.delta_px_per_m = delta_px_per_m;
  c.delta_max_px_per_m = options.camera.DeltaMaxPxPerM(options.safe_distance_m);
  // Eq. (2), divided by the number of teams covering in parallel.
  c.j_nc = 2.0 * options.k * options.lambda_as * sum_lh_m2 * delta_px_per_m *
           delta_px_per_m /
           (options.camera.width_px * options.camera.height_px) /
           options.parallel_teams;
  c.j_cq = c.delta_max_px_per_m / delta_px_per_m;
  c.j_mo = options.lambda * c.j_nc + (1 - options.lambda) * c.j_cq;  // Eq. (1)
  return c;
}

DeltaChoice ChooseDelta(const Options& options, double sum_lh_m2) {
  const double high = DeltaUpperLimit(options);
  const double low = std::min(options.delta_min_px_per_m, high);
  DeltaChoice best;
  if (options.delta_mode == DeltaMode::kFixed) {
    best = EvaluateDelta(options, sum_lh_m2, options.fixed_delta_px_per_m);
  } else {
    // Golden-section search on the convex J_mo(delta).
    const double phi = (std::sqrt(5.0) - 1) / 2;
    double a = low, b = high;
    double x1 = b - phi * (b - a), x2 = a + phi * (b - a);
    double f1 = EvaluateDelta(options, sum_lh_m2, x1).j_mo;
    double f2 = EvaluateDelta(options, sum_lh_m2, x2).j_mo;
    for (int i = 0; i < 200 && (b - a) > 1e-12 * high; ++i) {
      if (f1 <= f2) {
        b = x2;
        x2 = x1;
        f2 = f1;
        x1 = b - phi * (b - a);
        f1 = EvaluateDelta(options, sum_lh_m2, x1).j_mo;
      } else {
        a = x1;
        x1 = x2;
        f1 = f2;
        x2 = a + phi * (b - a);
        f2 = EvaluateDelta(options, sum_lh_m2, x2).j_mo;
      }
    }
    double x = (a + b) / 2;
    // The ends of the interval are candidates too (lambda = 0 or 1).
    for (double end : {low, high}) {
      if (EvaluateDelta(options, sum_lh_m2, end).j_mo <
          EvaluateDelta(options, sum_lh_m2, x).j_mo) {
        x = end;
      }
    }
    best = EvaluateDelta(options, sum_lh_m2, x);
  }
  best.delta_low_px_per_m = low;
  best.delta_high_px_per_m = high;
  return best;
}

}  // namespace simcov::constellation
