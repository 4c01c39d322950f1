#include "services/constellation/core/nsga2.h"

#include <pagmo/algorithms/nsga2.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <pagmo/types.hpp>
#include <pagmo/utils/multi_objective.hpp>
#include <utility>

namespace simcov::constellation {
namespace {

// pagmo user-defined problem forwarding to the spec (which outlives it).
struct Udp {
  const MooSpec* spec = nullptr;
  pagmo::vector_double fitness(const pagmo::vector_double& x) const {
    const Objectives f = spec->fitness(x);
    return {f[0], f[1], f[2]};
  }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    return {spec->lower, spec->upper};
  }
  pagmo::vector_double::size_type get_nobj() const { return 3; }
};

}  // namespace

std::vector<MooPoint> RunNsga2(const MooSpec& spec) {
  pagmo::problem problem{Udp{&spec}};
  pagmo::population pop{
      problem, static_cast<pagmo::pop_size_t>(spec.population), spec.seed};
  // Paper-independent NSGA-II defaults of pagmo (crossover 0.95, eta_c 10,
  // eta_m 50) with mutation probability 1 / dimension.
  const pagmo::nsga2 algorithm(static_cast<unsigned>(spec.generations), 0.95,
                               10.0, 1.0 / spec.lower.size(), 50.0, spec.seed);
  pop = algorithm.evolve(pop);
  std::vector<MooPoint> out(pop.size());
  for (size_t i = 0; i < pop.size(); ++i) {
    out[i].x = pop.get_x()[i];
    const auto& f = pop.get_f()[i];
    out[i].f = {f[0], f[1], f[2]};
  }
  return out;
}

std::vector<size_t> FirstFront(const std::vector<Objectives>& f) {
  if (f.empty()) return {};
  if (f.size() == 1) return {0};
  std::vector<pagmo::vector_double> points;
  points.reserve(f.size());
  for (const Objectives& o : f) points.push_back({o[0], o[1], o[2]});
  const auto sorted = pagmo::fast_non_dominated_sorting(points);
  const auto& front = std::get<0>(sorted).front();
  return std::vector<size_t>(front.begin(), front.end());
}

}  // namespace simcov::constellation
