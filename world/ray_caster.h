// Exact ray casting against the scene's prism pieces (sheared while they
// sway), the ground plane z = 0 and drone spheres. It renders depth frames
// and answers the capture checks' visibility tests. It is analytic rather
// than Bullet's ray test because a mission casts tens of millions of rays:
// a convex prism is a handful of half-spaces (Cyrus-Beck clipping).
#ifndef SIMCOV_WORLD_RAY_CASTER_H_
#define SIMCOV_WORLD_RAY_CASTER_H_

#include <limits>
#include <vector>

#include "world/geometry.h"
#include "world/scene_model.h"

namespace simcov::world {

struct Sphere {
  geo::Vec3 center = geo::Vec3::Zero();  // metres
  double radius_m = 0;                   // metres
  int drone_id = 0;
};

struct RayHit {
  // Ray parameter of the hit: point = origin + t * dir. Infinity = no hit.
  double t = std::numeric_limits<double>::infinity();
  PixelClass cls = PixelClass::kSky;
  int shape = -1;     // index into SceneModel::shapes(), -1 if none
  int wall = -1;      // footprint edge index of a wall hit, else -1
  bool roof = false;  // hit the shape's top
  int drone_id = 0;   // drone sphere hit, else 0

  bool hit() const { return t != std::numeric_limits<double>::infinity(); }
};

class RayCaster {
 public:
  // `scene` must outlive the caster; its current state (presence, sway) is
  // read at every cast.
  explicit RayCaster(const SceneModel* scene);

  // First hit of origin + t * dir for 0 <= t <= max_t over every present
  // piece, the ground and `spheres`. `dir` need not be unit length.
  RayHit Cast(const geo::Vec3& origin, const geo::Vec3& dir, double max_t,
              const std::vector<Sphere>& spheres = {}) const;

  // Pieces (indices into pieces()) that a ray whose ground-plane projection
  // starts at `origin_xy` along `dir_xy` may hit within horizontal distance
  // `max_xy_m`. A zero `dir_xy` selects the pieces within reach of the
  // vertical line through the origin.
  void Candidates(const geo::Vec2& origin_xy, const geo::Vec2& dir_xy,
                  double max_xy_m, std::vector<int>* out) const;

  // Like Cast, over the given pieces only.
  RayHit CastSome(const geo::Vec3& origin, const geo::Vec3& dir, double max_t,
                  const std::vector<int>& pieces,
                  const std::vector<Sphere>& spheres) const;

  struct PieceRef {
    int shape;
    int piece;
  };
  const std::vector<PieceRef>& pieces() const { return pieces_; }
  const SceneModel& scene() const { return *scene_; }

 private:
  void CastPiece(const PieceRef& ref, const geo::Vec3& o, const geo::Vec3& d,
                 RayHit* best) const;

  const SceneModel* scene_;
  std::vector<PieceRef> pieces_;
  std::vector<int> all_;
};

}  // namespace simcov::world

#endif  // SIMCOV_WORLD_RAY_CASTER_H_
