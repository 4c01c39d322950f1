// Order statistics used for robust estimates (medians, quantiles).
#ifndef SIMCOV_SERVICES_PERCEPTION_CORE_ROBUST_H_
#define SIMCOV_SERVICES_PERCEPTION_CORE_ROBUST_H_

#include <vector>

namespace simcov::perception {

// The q-quantile (q in [0, 1]) of `values` with linear interpolation between
// order statistics. Reorders `values`. REQUIRES: !values.empty().
double Quantile(std::vector<double>& values, double q);

// Quantile(values, 0.5). Reorders `values`. REQUIRES: !values.empty().
double Median(std::vector<double>& values);

// `angle_rad` wrapped to (-pi, pi], radians.
double WrapAngleRad(double angle_rad);

}  // namespace simcov::perception

#endif  // SIMCOV_SERVICES_PERCEPTION_CORE_ROBUST_H_
