// Scenario files: the objects of interest, obstacles and events of a
// mission, as users and tests write them by hand (YAML). See docs/world.md
// for the schema.
//
//   name: scenario-a
//   area: {size_x_m: 240, size_y_m: 240}   # centred on the station (0, 0)
//   objects:
//     - id: block-1
//       box: {center_m: [60, -40], size_m: [20, 12], height_m: 18, yaw_deg: 15}
//     - id: hall
//       footprint_m: [[-80, 50], [-50, 50], [-50, 70], [-65, 80], [-80, 70]]
//       height_m: 12
//       sway: {amplitude_m: 0.4, period_s: 8}
//       appears_at_s: 120
//   obstacles:
//     - box: {center_m: [0, 60], size_m: [3, 3], height_m: 30, yaw_deg: 0}
//   events:
//     - {at_s: 300, drone_fails: 2}
//
// Every error names the file, the line, the key path and the value:
// "scenarios/x.yaml:12: objects[1].height_m must be > 0, got -3".
#ifndef SIMCOV_WORLD_SCENARIO_H_
#define SIMCOV_WORLD_SCENARIO_H_

#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "world/geometry.h"

namespace simcov::world {

// Semi-dynamic shape (Sec. 3): the object's top moves horizontally by
// amplitude_m * sin(2 pi t / period_s) along direction_deg, its base stays
// (a shear, as wind bends a tall structure); the position is fixed.
struct SwaySpec {
  double amplitude_m = 0;    // top displacement amplitude, metres; 0 = static
  double period_s = 0;       // seconds
  double direction_deg = 0;  // direction of the displacement, degrees from +x
};

// One object of interest or obstacle: a footprint extruded to a height.
struct ObjectSpec {
  std::string id;          // unique in the scenario; may be empty for obstacles
  geo::Polygon footprint;  // simple, counter-clockwise, metres
  double height_m = 0;     // metres
  SwaySpec sway;
  double appears_at_s = 0;  // not present before this simulated time, seconds
  int line = 0;             // line in the source file (1-based), 0 if none
};

struct EventSpec {
  double at_s = 0;      // simulated time, seconds
  int drone_fails = 0;  // id of the drone that stops and is removed
  int line = 0;         // line in the source file
};

struct ScenarioSpec {
  std::string name;
  std::string source;               // file name used in messages
  double size_x_m = 240;            // area extent along x, centred on 0, metres
  double size_y_m = 240;            // area extent along y, centred on 0, metres
  std::vector<ObjectSpec> objects;  // must be covered
  std::vector<ObjectSpec> obstacles;  // avoided, never covered
  std::vector<EventSpec> events;      // sorted by at_s
};

// Parses and validates a scenario. `source_name` prefixes every message.
absl::StatusOr<ScenarioSpec> ParseScenario(std::string_view yaml_text,
                                           std::string_view source_name);
// Reads the file at `path` and parses it.
absl::StatusOr<ScenarioSpec> LoadScenarioFile(const std::string& path);

// One object in the scenario-file schema (`id`, `box:` or `footprint_m:` +
// `height_m:`, optional `sway`, `appears_at_s`), as a whole file.
absl::StatusOr<ObjectSpec> ParseObject(std::string_view yaml_text,
                                       std::string_view source_name);
absl::StatusOr<ObjectSpec> LoadObjectFile(const std::string& path);

// Checks a scenario built in code the same way files are checked: simple
// footprints, positive sizes, inside the area, no two shapes overlapping or
// touching, unique ids, events in order with drone ids >= 1.
absl::Status ValidateScenario(const ScenarioSpec& scenario);

struct ScenarioTotals {
  int objects = 0;
  int obstacles = 0;
  double wall_area_m2 = 0;  // sum of L_i * H_i over the objects' walls
  double roof_area_m2 = 0;  // sum of the objects' footprint areas
  double min_gap_m = 0;     // smallest free distance between two shapes, m
};
ScenarioTotals Summarize(const ScenarioSpec& scenario);

// The one-screen summary `simcov scenario check` prints.
std::string FormatSummary(const ScenarioSpec& scenario);

// Writes `scenario` in the file schema (footprints as footprint_m).
std::string ToYaml(const ScenarioSpec& scenario);

}  // namespace simcov::world

#endif  // SIMCOV_WORLD_SCENARIO_H_
