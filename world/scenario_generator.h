// Random valid scenarios for studies and tests.
#ifndef SIMCOV_WORLD_SCENARIO_GENERATOR_H_
#define SIMCOV_WORLD_SCENARIO_GENERATOR_H_

#include <cstdint>

#include "absl/status/statusor.h"
#include "world/scenario.h"

namespace simcov::world {

struct GeneratorOptions {
  int objects = 4;        // building blocks to place
  int obstacles = 0;      // thin obstacles to place
  double size_x_m = 240;  // area, metres
  double size_y_m = 240;  // metres
  double min_side_m = 8;  // block footprint side range, metres
  double max_side_m = 40;
  double min_height_m = 8;  // block height range, metres
  double max_height_m = 40;
  double min_gap_m = 15;            // free distance between any two shapes, m
  double station_clearance_m = 25;  // free radius around (0, 0), metres
  double margin_m = 5;              // distance kept from the area border, m

  absl::Status Validate() const;
};

// Places boxes of random size, height and yaw by rejection sampling, seeded;
// the result passes ValidateScenario. Fails when the shapes do not fit
// after many attempts.
absl::StatusOr<ScenarioSpec> GenerateScenario(const GeneratorOptions& options,
                                              uint64_t seed);

}  // namespace simcov::world

#endif  // SIMCOV_WORLD_SCENARIO_GENERATOR_H_
