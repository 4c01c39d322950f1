// The whole computation for one object: delta (Eq. 1-2), partitions, and a
// constellation per partition (Eq. 3-4, NSGA-II). Deterministic for a given
// request (including its seed); thread-compatible (no shared state).
#ifndef SIMCOV_SERVICES_CONSTELLATION_CORE_PLANNER_H_
#define SIMCOV_SERVICES_CONSTELLATION_CORE_PLANNER_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "services/constellation/core/delta.h"
#include "services/constellation/core/options.h"
#include "services/constellation/core/partitions.h"
#include "services/constellation/core/rig.h"

namespace simcov::constellation {

enum class PartitionStatus { kFeasible, kInfeasible };

struct Viewpoint {
  CameraPose pose;
  double resolution_px_per_m = 0;  // f / distance
};

struct PartitionPlan {
  PartitionGeom geom;
  PartitionStatus status = PartitionStatus::kInfeasible;
  std::string reason;                 // empty when feasible
  std::vector<Viewpoint> viewpoints;  // k when feasible
  std::vector<double> decision;       // the rig's decision vector
  Evaluation evaluation;              // objectives of the chosen rig
  int pareto_front_size = 0;
};

struct Plan {
  DeltaChoice delta;
  double distance_m = 0;  // f / delta
  double width_m = 0;     // L_P
  double height_m = 0;    // H_P
  std::vector<PartitionPlan> partitions;
  int optimisations = 0;  // NSGA-II runs
  int feasible = 0;
  int infeasible = 0;
  double compute_ms = 0;  // wall clock
};

// Chooses one rig for `problem`: NSGA-II over {J_de, J_me, -J_as}, the
// feasible front member with the smallest J_co, then a compass-search
// polish of J_co from it. `front_size` receives the front's size.
std::vector<double> OptimiseRig(const RigProblem& problem,
                                const Options& options, uint32_t seed,
                                int* front_size);

// Validates `request` (INVALID_ARGUMENT naming the field) and computes the
// plan. Infeasible partitions are results, not errors.
absl::StatusOr<Plan> ComputePlan(const Request& request);

}  // namespace simcov::constellation

#endif  // SIMCOV_SERVICES_CONSTELLATION_CORE_PLANNER_H_
