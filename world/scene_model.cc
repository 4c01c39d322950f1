#include "world/scene_model.h"

#include <cmath>

#include "world/decompose.h"

namespace simcov::world {
namespace {

constexpr double kPi = 3.14159265358979323846;

Shape MakeShape(const ObjectSpec& spec, ShapeKind kind) {
  Shape s;
  s.id = spec.id;
  s.kind = kind;
  s.footprint = geo::MakeCounterClockwise(spec.footprint);
  s.height_m = spec.height_m;
  s.sway = spec.sway;
  s.appears_at_s = spec.appears_at_s;
  s.walls = geo::WallsFromFootprint(s.footprint, s.height_m);
  std::vector<std::vector<int>> edges;
  const std::vector<geo::Polygon> polys = ConvexDecompose(s.footprint, &edges);
  for (size_t k = 0; k < polys.size(); ++k) {
    Piece p;
    p.polygon = polys[k];
    p.wall_index = edges[k];
    geo::Vec2 c = geo::Vec2::Zero();
    for (const geo::Vec2& v : p.polygon) c += v;
    p.center = c / static_cast<double>(p.polygon.size());
    for (size_t i = 0; i < p.polygon.size(); ++i) {
      const geo::Vec2& a = p.polygon[i];
      const geo::Vec2& b = p.polygon[(i + 1) % p.polygon.size()];
      const geo::Vec2 d = (b - a).normalized();
      const geo::Vec2 n(d.y(), -d.x());
      p.normal.push_back(n);
      p.offset.push_back(n.dot(a));
      p.radius = std::max(p.radius, (a - p.center).norm());
    }
    s.pieces.push_back(std::move(p));
  }
  s.present = spec.appears_at_s <= 0;
  return s;
}

}  // namespace

SceneModel::SceneModel(const ScenarioSpec& scenario)
    : object_count_(static_cast<int>(scenario.objects.size())),
      size_x_m_(scenario.size_x_m),
      size_y_m_(scenario.size_y_m) {
  for (const ObjectSpec& o : scenario.objects) {
    shapes_.push_back(MakeShape(o, ShapeKind::kObject));
  }
  for (const ObjectSpec& o : scenario.obstacles) {
    shapes_.push_back(MakeShape(o, ShapeKind::kObstacle));
  }
  Update(0);
}

bool SceneModel::Update(double t_s) {
  bool changed = false;
  for (Shape& s : shapes_) {
    const bool present = t_s >= s.appears_at_s;
    if (present != s.present) {
      s.present = present;
      changed = true;
    }
    if (s.sway.amplitude_m > 0) {
      const double a =
          s.sway.amplitude_m * std::sin(2 * kPi * t_s / s.sway.period_s);
      const double dir = s.sway.direction_deg * kPi / 180;
      s.top_offset_m = geo::Vec2(a * std::cos(dir), a * std::sin(dir));
      changed = true;
    }
  }
  return changed;
}

}  // namespace simcov::world
