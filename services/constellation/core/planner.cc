#include "services/constellation/core/planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>

#include "services/constellation/core/nsga2.h"

namespace simcov::constellation {
namespace {

uint32_t Fnv1a(const std::string& s, uint64_t seed) {
  uint64_t h = 1469598103934665603ull ^ seed;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return static_cast<uint32_t>(h ^ (h >> 32));
}

// Deterministic compass search on the penalised J_co within the bounds.
// With `symmetric`, moves keep the baselines equal and the distances equal
// (coordinates 0, 1 and the first distance, mirrored to the others).
std::vector<double> Polish(const RigProblem& problem, std::vector<double> x,
                           bool symmetric = false) {
  const size_t n = problem.dimension();
  std::vector<double> step(n);
  for (size_t i = 0; i < n; ++i) {
    step[i] = 0.05 * (problem.upper()[i] - problem.lower()[i]);
  }
  double best = problem.PenalisedJco(x);
  const int max_evals = 300 * static_cast<int>(n);
  int evals = 0;
  while (evals < max_evals) {
    bool improved = false;
    for (size_t i = 0; i < n && evals < max_evals; ++i) {
      for (double sign : {1.0, -1.0}) {
        std::vector<double> y = x;
        y[i] = std::clamp(y[i] + sign * step[i], problem.lower()[i],
                          problem.upper()[i]);
        if (y[i] == x[i]) continue;
        if (symmetric) {
          if (!problem.IsSymmetricLeader(i)) continue;
          y = problem.Symmetrised(y);
        }
        const double v = problem.PenalisedJco(y);
        ++evals;
        if (v < best) {
          best = v;
          x = std::move(y);
          improved = true;
          break;
        }
      }
    }
    if (!improved) {
      bool small = true;
      for (size_t i = 0; i < n; ++i) {
        step[i] /= 2;
        if (step[i] > 1e-7 * (problem.upper()[i] - problem.lower()[i])) {
          small = false;
        }
      }
      if (small) break;
    }
  }
  return x;
}

}  // namespace

std::vector<double> OptimiseRig(const RigProblem& problem,
                                const Options& options, uint32_t seed,
                                int* front_size) {
  MooSpec spec;
  spec.lower = problem.lower();
  spec.upper = problem.upper();
  spec.fitness = [&problem](const std::vector<double>& x) {
    return problem.Fitness(x);
  };
  spec.population = options.population;
  spec.generations = options.generations;
  spec.seed = seed;
  const std::vector<MooPoint> pop = RunNsga2(spec);

  // Feasible individuals (unpenalised objectives) and their first front.
  std::vector<size_t> feasible;
  std::vector<Objectives> f;
  for (size_t i = 0; i < pop.size(); ++i) {
    if (pop[i].f[0] < 1e5) {
      feasible.push_back(i);
      f.push_back(pop[i].f);
    }
  }
  std::vector<double> start;
  if (feasible.empty()) {
    *front_size = 0;
    // Least-violating individual: the penalty grows with the violation.
    size_t best = 0;
    for (size_t i = 1; i < pop.size(); ++i) {
      if (pop[i].f[0] < pop[best].f[0]) best = i;
    }
    start = pop[best].x;
  } else {
    const std::vector<size_t> front = FirstFront(f);
    *front_size = static_cast<int>(front.size());
    double best_jco = 0;
    for (size_t idx = 0; idx < front.size(); ++idx) {
      const Objectives& o = f[front[idx]];
      const double jco = options.lambda_de * o[0] + options.lambda_me * o[1] +
                         options.lambda_as * o[2];
      if (start.empty() || jco < best_jco) {
        best_jco = jco;
        start = pop[feasible[front[idx]]].x;
      }
    }
  }
  std::vector<double> best = Polish(problem, start);
  if (problem.relaxed()) {
    // The relaxed space contains the symmetric rig (equal baselines, one
    // distance); polish that sub-problem first and start from it too, so
    // that a relaxation is only used where it lowers J_co.
    std::vector<double> sym = problem.SymmetricStart(start);
    sym = Polish(problem, std::move(sym), /*symmetric=*/true);
    sym = Polish(problem, std::move(sym));
    if (problem.PenalisedJco(sym) < problem.PenalisedJco(best)) best = sym;
  }
  return best;
}

absl::StatusOr<Plan> ComputePlan(const Request& request) {
  const auto t0 = std::chrono::steady_clock::now();
  if (auto s = ValidateRequest(request); !s.ok()) return s;
  const Options& options = request.options;
  const std::vector<geo::Wall> walls = ResolveWalls(request.object);
  std::vector<geo::Wall> selected_walls;
  if (options.wall_indices.empty()) {
    selected_walls = walls;
  } else {
    for (int i : options.wall_indices) selected_walls.push_back(walls[i]);
  }
  Plan plan;
  plan.delta = ChooseDelta(options, SumLengthTimesHeight(selected_walls));
  auto layout =
      MakeLayout(request.object, walls, options, plan.delta.delta_px_per_m);
  if (!layout.ok()) return layout.status();
  plan.distance_m = layout->distance_m;
  plan.width_m = layout->width_m;
  plan.height_m = layout->height_m;
  const Scene scene = MakeScene(request.object, walls, request.surroundings);

  // Optimised rigs by geometry key; a later partition with the same key
  // reuses the rig when it is feasible in its own surroundings.
  std::map<std::string, std::pair<std::vector<double>, int>> shared;
  plan.partitions.reserve(layout->partitions.size());
  for (const PartitionGeom& geom : layout->partitions) {
    PartitionPlan& pp = plan.partitions.emplace_back();
    pp.geom = geom;
    const RigProblem problem(pp.geom, options, *layout, &scene);
    const std::string key = geom.GeometryKey();
    std::vector<double> x;
    auto it = shared.find(key);
    if (it != shared.end() &&
        problem.Evaluate(it->second.first).TotalViolation() == 0) {
      x = it->second.first;
      pp.pareto_front_size = it->second.second;
    } else {
      x = OptimiseRig(problem, options, Fnv1a(key, options.seed),
                      &pp.pareto_front_size);
      ++plan.optimisations;
    }
    pp.evaluation = problem.Evaluate(x);
    if (pp.evaluation.TotalViolation() == 0) {
      pp.status = PartitionStatus::kFeasible;
      if (it == shared.end()) shared[key] = {x, pp.pareto_front_size};
      for (const CameraPose& pose : problem.Poses(x)) {
        pp.viewpoints.push_back(
            {pose, options.camera.ResolutionPxPerM(pose.distance_m)});
      }
      ++plan.feasible;
    } else {
      pp.status = PartitionStatus::kInfeasible;
      pp.reason = ViolationReason(pp.evaluation.Dominant(), options,
                                  plan.delta.delta_px_per_m);
      ++plan.infeasible;
    }
    pp.decision = std::move(x);
  }
  plan.compute_ms = std::chrono::duration<double, std::milli>(
                        std::chrono::steady_clock::now() - t0)
                        .count();
  return plan;
}

}  // namespace simcov::constellation
