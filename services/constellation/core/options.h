// Inputs of one constellation computation (Sec. 4.1 and 4.3): the object,
// what is known of its surroundings, and every parameter with the paper's
// default (Sec. 5.1, PAPER-NOTES.md). Plain values; no transport types.
#ifndef SIMCOV_SERVICES_CONSTELLATION_CORE_OPTIONS_H_
#define SIMCOV_SERVICES_CONSTELLATION_CORE_OPTIONS_H_

#include <cstdint>
#include <vector>

#include "absl/status/status.h"
#include "world/geometry.h"

namespace simcov::constellation {

// Caps on request sizes; larger values are rejected as INVALID_ARGUMENT.
inline constexpr int kMaxK = 8;
inline constexpr int kMaxPopulation = 256;
inline constexpr int kMaxGenerations = 500;
inline constexpr int kMaxVertices = 256;        // per polygon
inline constexpr int kMaxWalls = 256;           // per object
inline constexpr int kMaxObstacles = 256;       // in the surroundings
inline constexpr double kMaxCoordinateM = 1e5;  // |x|, |y|, heights
inline constexpr int kMaxPartitions = 20000;    // per request

enum class DeltaMode { kOptimised, kFixed };
enum class RelaxationMode { kDefault, kOn, kOff };

struct Options {
  geo::Camera camera;            // f, w, h, alpha_H (paper's defaults)
  int k = 2;                     // views per constellation, 1..kMaxK
  double lambda = 0.7;           // Eq. (1) weight of J_nc, [0, 1]
  double lambda_as = 1.5;        // Eq. (2) vertical overlap and Eq. (4), >= 1
  double lambda_de = 1.0;        // Eq. (4) weight of the depth error, >= 0
  double lambda_me = 1.0;        // Eq. (4) weight of the matching error, >= 0
  double epsilon_d_px = 1.0;     // disparity error eps_d, pixels, > 0
  double match_a = 0.2;          // J_me scale a (unitless), > 0
  double match_b_per_rad = 2.0;  // J_me steepness b, 1/rad, > 0
  double safe_distance_m = 3.0;  // viewpoint to any surface/obstacle, m, > 0
  double drone_separation_m = 3.0;  // between viewpoints of one group, m, >= 0
  // Eq. (3): least overlap of neighbouring images (fraction of the wider
  // footprint along the partition), [0.5, 0.95].
  double min_overlap_fraction = 0.5;
  DeltaMode delta_mode = DeltaMode::kOptimised;
  double fixed_delta_px_per_m = 0;   // used with kFixed, (0, delta_max]
  double delta_min_px_per_m = 10.0;  // lower delta limit of Eq. (1), px/m
  RelaxationMode relaxation = RelaxationMode::kDefault;  // k >= 3 (Fig. 4)
  // With relaxed distances a camera may come closer than f / delta by up to
  // this fraction of it (a higher resolution never violates delta).
  double relax_distance_fraction = 0.25;
  int population = 32;     // NSGA-II individuals, multiple of 4, [8, cap]
  int generations = 40;    // NSGA-II generations, [1, cap]
  uint64_t seed = 0;       // NSGA-II seed
  int parallel_teams = 1;  // teams covering in parallel; divides J_nc (AD)
  std::vector<int> wall_indices;  // walls to plan; empty = all

  // True when the k >= 3 relaxations apply to this request.
  bool Relaxed() const {
    if (k < 3) return false;
    if (relaxation == RelaxationMode::kDefault) return k == 3;
    return relaxation == RelaxationMode::kOn;
  }
  // OK or INVALID_ARGUMENT naming the field and value.
  absl::Status Validate() const;
};

// A known building or obstacle: `footprint` extruded from 0 to `height_m`.
struct Obstacle {
  geo::Polygon footprint;  // simple polygon, m
  double height_m = 0;     // m
};

// The requester's knowledge of the area around the object.
struct Surroundings {
  bool has_bounds = false;  // viewpoints must lie inside when true
  geo::Vec2 bounds_min = geo::Vec2::Zero();  // m
  geo::Vec2 bounds_max = geo::Vec2::Zero();  // m
  std::vector<Obstacle> others;              // other buildings and obstacles
};

struct Request {
  geo::ObjectModel object;  // footprint + height, or explicit walls
  Surroundings surroundings;
  Options options;
};

// Validates every field of `request` (object, surroundings and options).
absl::Status ValidateRequest(const Request& request);

}  // namespace simcov::constellation

#endif  // SIMCOV_SERVICES_CONSTELLATION_CORE_OPTIONS_H_
