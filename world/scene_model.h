// The world's geometry as plain data: every object of interest and obstacle
// as convex prism pieces, with its presence and sway at the current time.
// The ray caster and the Bullet collision world are both built from it.
#ifndef SIMCOV_WORLD_SCENE_MODEL_H_
#define SIMCOV_WORLD_SCENE_MODEL_H_

#include <string>
#include <vector>

#include "world/geometry.h"
#include "world/scenario.h"

namespace simcov::world {

// Segmentation class of a depth-frame pixel (numbers match the proto).
enum class PixelClass : uint8_t {
  kSky = 1,
  kGround = 2,
  kObject = 3,
  kObstacle = 4,
  kDrone = 5,
};

enum class ShapeKind { kObject, kObstacle };

// A convex piece of a footprint, extruded from z = 0 to the shape height.
struct Piece {
  geo::Polygon polygon;           // counter-clockwise, metres
  std::vector<int> wall_index;    // per edge: footprint edge index, -1 inside
  std::vector<geo::Vec2> normal;  // per edge: outward unit normal
  std::vector<double> offset;     // per edge: normal . vertex, metres
  geo::Vec2 center;               // bounding circle centre, metres
  double radius = 0;              // bounding circle radius (at rest), metres
};

struct Shape {
  std::string id;
  ShapeKind kind = ShapeKind::kObject;
  geo::Polygon footprint;  // counter-clockwise, metres
  double height_m = 0;     // metres
  SwaySpec sway;
  double appears_at_s = 0;  // seconds
  std::vector<Piece> pieces;
  std::vector<geo::Wall> walls;  // one per footprint edge, at rest

  // State at the current time.
  bool present = true;
  geo::Vec2 top_offset_m = geo::Vec2::Zero();  // sway displacement of the top

  // Horizontal displacement of the shape at height z (a shear), metres.
  geo::Vec2 OffsetAt(double z_m) const {
    return top_offset_m * (z_m / height_m);
  }
};

class SceneModel {
 public:
  // REQUIRES: `scenario` passed ValidateScenario.
  explicit SceneModel(const ScenarioSpec& scenario);

  // Presence (appears_at_s) and sway offsets at simulated time `t_s`.
  // Returns true when any shape changed.
  bool Update(double t_s);

  const std::vector<Shape>& shapes() const { return shapes_; }
  // Index range of the objects of interest: [0, object_count()).
  int object_count() const { return object_count_; }
  double size_x_m() const { return size_x_m_; }
  double size_y_m() const { return size_y_m_; }

 private:
  std::vector<Shape> shapes_;
  int object_count_ = 0;
  double size_x_m_ = 0;
  double size_y_m_ = 0;
};

}  // namespace simcov::world

#endif  // SIMCOV_WORLD_SCENE_MODEL_H_
