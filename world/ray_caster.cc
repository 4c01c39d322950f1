#include "world/ray_caster.h"

#include <cmath>

namespace simcov::world {

RayCaster::RayCaster(const SceneModel* scene) : scene_(scene) {
  const std::vector<Shape>& shapes = scene_->shapes();
  for (size_t s = 0; s < shapes.size(); ++s) {
    for (size_t p = 0; p < shapes[s].pieces.size(); ++p) {
      all_.push_back(static_cast<int>(pieces_.size()));
      pieces_.push_back({static_cast<int>(s), static_cast<int>(p)});
    }
  }
}

RayHit RayCaster::Cast(const geo::Vec3& origin, const geo::Vec3& dir,
                       double max_t, const std::vector<Sphere>& spheres) const {
  return CastSome(origin, dir, max_t, all_, spheres);
}

void RayCaster::Candidates(const geo::Vec2& origin_xy, const geo::Vec2& dir_xy,
                           double max_xy_m, std::vector<int>* out) const {
  out->clear();
  const std::vector<Shape>& shapes = scene_->shapes();
  const double len = dir_xy.norm();
  for (size_t i = 0; i < pieces_.size(); ++i) {
    const Shape& shape = shapes[pieces_[i].shape];
    if (!shape.present) continue;
    const Piece& piece = shape.pieces[pieces_[i].piece];
    const double r = piece.radius + shape.sway.amplitude_m + 1e-6;
    const geo::Vec2 rel = piece.center - origin_xy;
    if (len < 1e-12) {
      if (rel.squaredNorm() <= r * r) out->push_back(static_cast<int>(i));
      continue;
    }
    const geo::Vec2 u = dir_xy / len;
    const double along = rel.dot(u);
    if (along < -r || along > max_xy_m + r) continue;
    const double perp = rel.x() * u.y() - rel.y() * u.x();
    if (std::abs(perp) <= r) out->push_back(static_cast<int>(i));
  }
}

void RayCaster::CastPiece(const PieceRef& ref, const geo::Vec3& o,
                          const geo::Vec3& d, RayHit* best) const {
  const Shape& shape = scene_->shapes()[ref.shape];
  const Piece& piece = shape.pieces[ref.piece];
  const double h = shape.height_m;
  // Shear: the piece is {(x, y) - s z in polygon, 0 <= z <= h}; in sheared
  // coordinates the ray stays a straight line a + t b.
  const geo::Vec2 s = shape.top_offset_m / h;
  const geo::Vec2 a(o.x() - s.x() * o.z(), o.y() - s.y() * o.z());
  const geo::Vec2 b(d.x() - s.x() * d.z(), d.y() - s.y() * d.z());
  double t_in = -std::numeric_limits<double>::infinity();
  double t_out = best->t;
  int face = -3;  // -3 inside at the origin, -2 roof, -1 bottom, >= 0 edge
  if (std::abs(d.z()) < 1e-15) {
    if (o.z() < 0 || o.z() > h) return;
  } else {
    const double t0 = -o.z() / d.z();
    const double t1 = (h - o.z()) / d.z();
    if (d.z() > 0) {
      if (t0 > t_in) t_in = t0, face = -1;
      t_out = std::min(t_out, t1);
    } else {
      if (t1 > t_in) t_in = t1, face = -2;
      t_out = std::min(t_out, t0);
    }
  }
  const size_t n = piece.polygon.size();
  for (size_t i = 0; i < n; ++i) {
    const geo::Vec2& nrm = piece.normal[i];
    const double num = piece.offset[i] - nrm.dot(a);
    const double den = nrm.dot(b);
    if (std::abs(den) < 1e-15) {
      if (num < 0) return;
      continue;
    }
    const double t = num / den;
    if (den < 0) {
      if (t > t_in) t_in = t, face = static_cast<int>(i);
    } else {
      t_out = std::min(t_out, t);
    }
    if (t_in > t_out) return;
  }
  if (t_in > t_out || t_out < 0) return;
  const double t_hit = std::max(t_in, 0.0);
  if (t_hit >= best->t) return;
  best->t = t_hit;
  best->cls = shape.kind == ShapeKind::kObject ? PixelClass::kObject
                                               : PixelClass::kObstacle;
  best->shape = ref.shape;
  best->drone_id = 0;
  best->roof = face == -2;
  best->wall = face >= 0 ? piece.wall_index[face] : -1;
  if (face >= 0 && best->wall < 0) {
    // Grazed an internal diagonal: attribute to the nearest footprint edge.
    const geo::Vec3 p = o + t_hit * d;
    const geo::Vec2 q = p.head<2>() - shape.OffsetAt(p.z());
    double best_d = std::numeric_limits<double>::infinity();
    for (size_t e = 0; e < shape.footprint.size(); ++e) {
      const double de = geo::DistanceToSegment(
          shape.footprint[e], shape.footprint[(e + 1) % shape.footprint.size()],
          q);
      if (de < best_d) best_d = de, best->wall = static_cast<int>(e);
    }
  }
}

RayHit RayCaster::CastSome(const geo::Vec3& origin, const geo::Vec3& dir,
                           double max_t, const std::vector<int>& pieces,
                           const std::vector<Sphere>& spheres) const {
  RayHit best;
  best.t = max_t;
  bool any = false;
  if (origin.z() <= 0) {
    best.t = 0;
    best.cls = PixelClass::kGround;
    return best;
  }
  if (dir.z() < 0) {
    const double t = -origin.z() / dir.z();
    if (t <= best.t) {
      best.t = t;
      best.cls = PixelClass::kGround;
      any = true;
    }
  }
  const double before = best.t;
  const std::vector<Shape>& shapes = scene_->shapes();
  for (int i : pieces) {
    if (!shapes[pieces_[i].shape].present) continue;
    CastPiece(pieces_[i], origin, dir, &best);
  }
  if (best.t < before || (best.shape >= 0)) any = true;
  const double dd = dir.squaredNorm();
  for (const Sphere& s : spheres) {
    const geo::Vec3 oc = origin - s.center;
    const double bq = oc.dot(dir);
    const double c = oc.squaredNorm() - s.radius_m * s.radius_m;
    const double disc = bq * bq - dd * c;
    if (disc < 0) continue;
    double t = (-bq - std::sqrt(disc)) / dd;
    if (t < 0) t = c <= 0 ? 0 : (-bq + std::sqrt(disc)) / dd;
    if (t < 0 || t >= best.t) continue;
    best = RayHit{};
    best.t = t;
    best.cls = PixelClass::kDrone;
    best.drone_id = s.drone_id;
    any = true;
  }
  if (!any) return RayHit{};
  return best;
}

}  // namespace simcov::world
