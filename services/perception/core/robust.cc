#include "services/perception/core/robust.h"

#include <algorithm>
#include <cmath>

namespace simcov::perception {

double Quantile(std::vector<double>& values, double q) {
  const double position = q * static_cast<double>(values.size() - 1);
  const size_t lower = static_cast<size_t>(std::floor(position));
  std::nth_element(values.begin(), values.begin() + lower, values.end());
  const double low = values[lower];
  if (lower + 1 >= values.size()) return low;
  const double high =
      *std::min_element(values.begin() + lower + 1, values.end());
  return low + (position - lower) * (high - low);
}

double Median(std::vector<double>& values) { return Quantile(values, 0.5); }

double WrapAngleRad(double angle_rad) {
  double a = std::remainder(angle_rad, 2 * M_PI);
  if (a <= -M_PI) a += 2 * M_PI;
  return a;
}

}  // namespace simcov::perception
