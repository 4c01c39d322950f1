// A small seam around pagmo2's NSGA-II (Deb et al. 2002) so that pagmo's
// headers stay in one translation unit. Evaluations run on the calling
// thread, in a fixed order: the same spec and seed give the same result.
#ifndef SIMCOV_SERVICES_CONSTELLATION_CORE_NSGA2_H_
#define SIMCOV_SERVICES_CONSTELLATION_CORE_NSGA2_H_

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

namespace simcov::constellation {

using Objectives = std::array<double, 3>;

struct MooSpec {
  std::vector<double> lower;  // box bounds, lower < upper per dimension
  std::vector<double> upper;
  std::function<Objectives(const std::vector<double>&)> fitness;  // minimised
  int population = 32;   // multiple of 4, >= 8
  int generations = 40;  // >= 1
  uint32_t seed = 0;
};

struct MooPoint {
  std::vector<double> x;
  Objectives f{};
};

// The final population after `generations` generations.
std::vector<MooPoint> RunNsga2(const MooSpec& spec);

// Indices of the non-dominated points of `f` (the first Pareto front).
std::vector<size_t> FirstFront(const std::vector<Objectives>& f);

}  // namespace simcov::constellation

#endif  // SIMCOV_SERVICES_CONSTELLATION_CORE_NSGA2_H_
