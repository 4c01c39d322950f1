// The "scene" a mission's config carries for the dashboard's map: the area
// and the footprints of the scenario's objects and obstacles.
//
//   {"size_x_m": 240, "size_y_m": 240,
//    "objects":   [{"id": "block-1", "footprint_m": [[x, y], ...],
//                   "height_m": 18}, ...],
//    "obstacles": [{"id": "", "footprint_m": [...], "height_m": 30}, ...]}
//
// Footprints are counter-clockwise, metres, in the world frame (x east,
// y north, the ground station at the origin).
#ifndef SIMCOV_SERVICES_DASHBOARD_CORE_SCENE_H_
#define SIMCOV_SERVICES_DASHBOARD_CORE_SCENE_H_

#include "nlohmann/json.hpp"
#include "world/scenario.h"

namespace simcov::dashboard {

nlohmann::json SceneJson(const world::ScenarioSpec& scenario);

}  // namespace simcov::dashboard

#endif  // SIMCOV_SERVICES_DASHBOARD_CORE_SCENE_H_
