#include "services/dashboard/core/scene.h"

namespace simcov::dashboard {
namespace {

nlohmann::json ShapeJson(const world::ObjectSpec& shape) {
  nlohmann::json footprint = nlohmann::json::array();
  for (const geo::Vec2& v : shape.footprint) {
    footprint.push_back({v.x(), v.y()});
  }
  return {{"id", shape.id},
          {"footprint_m", std::move(footprint)},
          {"height_m", shape.height_m}};
}

}  // namespace

nlohmann::json SceneJson(const world::ScenarioSpec& scenario) {
  nlohmann::json objects = nlohmann::json::array();
  for (const world::ObjectSpec& o : scenario.objects)
    objects.push_back(ShapeJson(o));
  nlohmann::json obstacles = nlohmann::json::array();
  for (const world::ObjectSpec& o : scenario.obstacles) {
    obstacles.push_back(ShapeJson(o));
  }
  return {{"size_x_m", scenario.size_x_m},
          {"size_y_m", scenario.size_y_m},
          {"objects", std::move(objects)},
          {"obstacles", std::move(obstacles)}};
}

}  // namespace simcov::dashboard
