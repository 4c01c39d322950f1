// The Bullet collision world of a mission: ground plane, every object and
// obstacle as convex hull pieces, kept in step with the scene model's
// presence and sway. This is the only part of simcov that includes Bullet.
#ifndef SIMCOV_WORLD_COLLISION_SCENE_H_
#define SIMCOV_WORLD_COLLISION_SCENE_H_

#include <memory>

#include "world/geometry.h"
#include "world/scene_model.h"

namespace simcov::world {

class CollisionScene {
 public:
  // `scene` must outlive the result.
  static std::unique_ptr<CollisionScene> Create(const SceneModel* scene);
  virtual ~CollisionScene() = default;

  // Re-reads presence and sway of every shape from the scene model.
  virtual void Sync() = 0;

  // Distance from `p` to the nearest surface of a present object or
  // obstacle (negative inside), if it is below `radius_m`; otherwise
  // +infinity. `shape` (if not null) receives the shape index or -1.
  virtual double NearestWithin(const geo::Vec3& p, double radius_m,
                               int* shape) const = 0;

  // Bullet's own ray test from `from` to `to`: the fraction of the segment
  // at the first hit (> 1 when none); `shape` gets the shape index, -1 for
  // the ground, -2 for no hit.
  virtual double RayTest(const geo::Vec3& from, const geo::Vec3& to,
                         int* shape) const = 0;
};

}  // namespace simcov::world

#endif  // SIMCOV_WORLD_COLLISION_SCENE_H_
