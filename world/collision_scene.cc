#include "world/collision_scene.h"

#include <BulletCollision/NarrowPhaseCollision/btRaycastCallback.h>
#include <btBulletCollisionCommon.h>

#include <limits>
#include <vector>

namespace simcov::world {
namespace {

constexpr int kGroundGroup = 1 << 6;
constexpr int kShapeGroup = 1 << 7;
constexpr int kQueryGroup = 1 << 8;
constexpr double kMargin = 0.01;  // Bullet collision margin, metres

class BulletScene final : public CollisionScene {
 public:
  explicit BulletScene(const SceneModel* scene)
      : scene_(scene),
        dispatcher_(&config_),
        world_(&dispatcher_, &broadphase_, &config_),
        ground_shape_(btVector3(0, 0, 1), 0) {
    ground_.setCollisionShape(&ground_shape_);
    ground_.setUserIndex(-1);
    world_.addCollisionObject(&ground_, kGroundGroup, kQueryGroup);
    const std::vector<Shape>& shapes = scene_->shapes();
    for (size_t s = 0; s < shapes.size(); ++s) {
      for (size_t p = 0; p < shapes[s].pieces.size(); ++p) {
        auto piece = std::make_unique<PieceBody>();
        piece->shape = static_cast<int>(s);
        piece->piece = static_cast<int>(p);
        const geo::Polygon& poly = shapes[s].pieces[p].polygon;
        for (const geo::Vec2& v : poly) {
          piece->hull.addPoint(btVector3(v.x(), v.y(), 0), false);
        }
        for (const geo::Vec2& v : poly) {
          piece->hull.addPoint(btVector3(v.x(), v.y(), shapes[s].height_m),
                               false);
        }
        piece->hull.setMargin(kMargin);
        piece->hull.recalcLocalAabb();
        piece->object.setCollisionShape(&piece->hull);
        piece->object.setUserIndex(static_cast<int>(s));
        pieces_.push_back(std::move(piece));
      }
    }
    query_shape_ = std::make_unique<btSphereShape>(1.0);
    query_.setCollisionShape(query_shape_.get());
    Sync();
  }

  ~BulletScene() override {
    for (auto& p : pieces_) {
      if (p->in_world) world_.removeCollisionObject(&p->object);
    }
    world_.removeCollisionObject(&ground_);
  }

  void Sync() override {
    const std::vector<Shape>& shapes = scene_->shapes();
    for (auto& p : pieces_) {
      const Shape& s = shapes[p->shape];
      if (s.present != p->in_world) {
        if (s.present) {
          world_.addCollisionObject(&p->object, kShapeGroup, kQueryGroup);
        } else {
          world_.removeCollisionObject(&p->object);
        }
        p->in_world = s.present;
      }
      if (s.sway.amplitude_m > 0) {
        const geo::Polygon& poly = s.pieces[p->piece].polygon;
        btVector3* pts = p->hull.getUnscaledPoints();
        const size_t n = poly.size();
        for (size_t i = 0; i < n; ++i) {
          const geo::Vec2 top = poly[i] + s.top_offset_m;
          pts[n + i] = btVector3(top.x(), top.y(), s.height_m);
        }
        p->hull.recalcLocalAabb();
        if (p->in_world) world_.updateSingleAabb(&p->object);
      }
    }
  }

  double NearestWithin(const geo::Vec3& p, double radius_m,
                       int* shape) const override {
    struct Callback : btCollisionWorld::ContactResultCallback {
      double best = std::numeric_limits<double>::infinity();
      int shape = -1;
      const btCollisionObject* self = nullptr;
      btScalar addSingleResult(btManifoldPoint& cp,
                               const btCollisionObjectWrapper* a, int, int,
                               const btCollisionObjectWrapper* b, int,
                               int) override {
        const btCollisionObject* other = a->getCollisionObject() == self
                                             ? b->getCollisionObject()
                                             : a->getCollisionObject();
        if (cp.getDistance() < best) {
          best = cp.getDistance();
          shape = other->getUserIndex();
        }
        return 0;
      }
    };
    query_shape_->setUnscaledRadius(static_cast<btScalar>(radius_m));
    btTransform t;
    t.setIdentity();
    t.setOrigin(btVector3(p.x(), p.y(), p.z()));
    query_.setWorldTransform(t);
    Callback cb;
    cb.self = &query_;
    cb.m_collisionFilterGroup = kQueryGroup;
    cb.m_collisionFilterMask = kShapeGroup;
    world_.contactTest(&query_, cb);
    if (shape) *shape = cb.shape;
    if (cb.best > 0) return std::numeric_limits<double>::infinity();
    // Surface distance: the sphere radius minus the penetration depth; the
    // hull's margin inflates it by kMargin.
    return radius_m + cb.best - kMargin;
  }

  double RayTest(const geo::Vec3& from, const geo::Vec3& to,
                 int* shape) const override {
    const btVector3 a(from.x(), from.y(), from.z()), b(to.x(), to.y(), to.z());
    btCollisionWorld::ClosestRayResultCallback cb(a, b);
    cb.m_collisionFilterGroup = kQueryGroup;
    cb.m_collisionFilterMask = kShapeGroup | kGroundGroup;
    cb.m_flags |= btTriangleRaycastCallback::kF_UseGjkConvexCastRaytest;
    world_.rayTest(a, b, cb);
    if (!cb.hasHit()) {
      if (shape) *shape = -2;
      return 2;
    }
    if (shape) *shape = cb.m_collisionObject->getUserIndex();
    return cb.m_closestHitFraction;
  }

 private:
  struct PieceBody {
    int shape = 0;
    int piece = 0;
    btConvexHullShape hull;
    btCollisionObject object;
    bool in_world = false;
  };

  const SceneModel* scene_;
  btDefaultCollisionConfiguration config_;
  btCollisionDispatcher dispatcher_;
  btDbvtBroadphase broadphase_;
  mutable btCollisionWorld world_;
  btStaticPlaneShape ground_shape_;
  btCollisionObject ground_;
  std::vector<std::unique_ptr<PieceBody>> pieces_;
  std::unique_ptr<btSphereShape> query_shape_;
  mutable btCollisionObject query_;
};

}  // namespace

std::unique_ptr<CollisionScene> CollisionScene::Create(
    const SceneModel* scene) {
  return std::make_unique<BulletScene>(scene);
}

}  // namespace simcov::world
