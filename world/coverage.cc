#include "world/coverage.h"

#include <algorithm>
#include <cmath>

namespace simcov::world {

CoverageMap::CoverageMap(const SceneModel& scene, double cell_size_m)
    : scene_(&scene) {
  const std::vector<Shape>& shapes = scene.shapes();
  roof_of_.assign(shapes.size(), -1);
  first_wall_of_.assign(shapes.size(), -1);
  for (int s = 0; s < scene.object_count(); ++s) {
    const Shape& shape = shapes[s];
    first_wall_of_[s] = static_cast<int>(surfaces_.size());
    for (size_t w = 0; w < shape.walls.size(); ++w) {
      SurfaceGrid g;
      g.shape = s;
      g.wall = static_cast<int>(w);
      const double len = shape.walls[w].LengthM();
      g.nu = std::max(1, static_cast<int>(std::ceil(len / cell_size_m - 1e-9)));
      g.nv = std::max(
          1, static_cast<int>(std::ceil(shape.height_m / cell_size_m - 1e-9)));
      g.du = len / g.nu;
      g.dv = shape.height_m / g.nv;
      g.area_m2 = len * shape.height_m;
      g.covered.assign(static_cast<size_t>(g.nu) * g.nv, 0);
      g.delta_px_per_m.assign(g.covered.size(), 0.f);
      g.inside.assign(g.covered.size(), 1);
      g.valid_cells = g.nu * g.nv;
      surfaces_.push_back(std::move(g));
    }
    SurfaceGrid roof;
    roof.shape = s;
    roof.roof = true;
    geo::Vec2 lo = shape.footprint[0], hi = shape.footprint[0];
    for (const geo::Vec2& v : shape.footprint) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    roof.origin = lo;
    roof.nu = std::max(
        1, static_cast<int>(std::ceil((hi.x() - lo.x()) / cell_size_m)));
    roof.nv = std::max(
        1, static_cast<int>(std::ceil((hi.y() - lo.y()) / cell_size_m)));
    roof.du = (hi.x() - lo.x()) / roof.nu;
    roof.dv = (hi.y() - lo.y()) / roof.nv;
    roof.area_m2 = std::abs(geo::SignedArea(shape.footprint));
    roof.covered.assign(static_cast<size_t>(roof.nu) * roof.nv, 0);
    roof.delta_px_per_m.assign(roof.covered.size(), 0.f);
    roof.inside.assign(roof.covered.size(), 0);
    for (int j = 0; j < roof.nv; ++j) {
      for (int i = 0; i < roof.nu; ++i) {
        const geo::Vec2 c =
            lo + geo::Vec2((i + 0.5) * roof.du, (j + 0.5) * roof.dv);
        if (geo::PointInPolygon(shape.footprint, c)) {
          roof.inside[static_cast<size_t>(j) * roof.nu + i] = 1;
          ++roof.valid_cells;
        }
      }
    }
    roof_of_[s] = static_cast<int>(surfaces_.size());
    surfaces_.push_back(std::move(roof));
  }
}

bool CoverageMap::Locate(const RayHit& hit, const geo::Vec3& point,
                         CellRef* out) const {
  if (hit.shape < 0 || hit.shape >= scene_->object_count()) return false;
  const Shape& shape = scene_->shapes()[hit.shape];
  const geo::Vec2 q = point.head<2>() - shape.OffsetAt(point.z());
  if (hit.roof) {
    const SurfaceGrid& g = surfaces_[roof_of_[hit.shape]];
    const int i =
        std::clamp(static_cast<int>(std::floor((q.x() - g.origin.x()) / g.du)),
                   0, g.nu - 1);
    const int j =
        std::clamp(static_cast<int>(std::floor((q.y() - g.origin.y()) / g.dv)),
                   0, g.nv - 1);
    const int c = j * g.nu + i;
    if (!g.inside[c]) return false;
    *out = {roof_of_[hit.shape], c};
    return true;
  }
  if (hit.wall < 0) return false;
  const int gi = first_wall_of_[hit.shape] + hit.wall;
  const SurfaceGrid& g = surfaces_[gi];
  const geo::Wall& w = shape.walls[hit.wall];
  const double u = (q - w.start).dot(w.Direction());
  const int i = std::clamp(static_cast<int>(std::floor(u / g.du)), 0, g.nu - 1);
  const int j =
      std::clamp(static_cast<int>(std::floor(point.z() / g.dv)), 0, g.nv - 1);
  *out = {gi, j * g.nu + i};
  return true;
}

double CoverageMap::Mark(const CellRef& cell, double delta_px_per_m) {
  SurfaceGrid& g = surfaces_[cell.grid];
  float& d = g.delta_px_per_m[cell.cell];
  d = std::max(d, static_cast<float>(delta_px_per_m));
  if (g.covered[cell.cell]) return 0;
  g.covered[cell.cell] = 1;
  ++g.covered_cells;
  return g.CellAreaM2();
}

double CoverageMap::Mark(const RayHit& hit, const geo::Vec3& point,
                         double delta_px_per_m) {
  CellRef cell;
  if (!Locate(hit, point, &cell)) return 0;
  return Mark(cell, delta_px_per_m);
}

bool CoverageMap::IsCovered(const RayHit& hit, const geo::Vec3& point) const {
  CellRef cell;
  if (!Locate(hit, point, &cell)) return false;
  return surfaces_[cell.grid].covered[cell.cell] != 0;
}

double CoverageMap::CoveredAreaM2() const {
  double sum = 0;
  for (const SurfaceGrid& g : surfaces_)
    sum += g.covered_cells * g.CellAreaM2();
  return sum;
}

double CoverageMap::MeanDeltaPxPerM() const {
  double area = 0, weighted = 0;
  for (const SurfaceGrid& g : surfaces_) {
    const double a = g.CellAreaM2();
    for (size_t c = 0; c < g.covered.size(); ++c) {
      if (!g.covered[c]) continue;
      area += a;
      weighted += a * g.delta_px_per_m[c];
    }
  }
  return area > 0 ? weighted / area : 0;
}

double CoverageMap::ObjectFraction(int shape) const {
  double area = 0, covered = 0;
  for (const SurfaceGrid& g : surfaces_) {
    if (g.shape != shape) continue;
    area += g.area_m2;
    covered += g.area_m2 * g.CoveredFraction();
  }
  return area > 0 ? covered / area : 0;
}

namespace {
template <class Pred>
double Fraction(const std::vector<SurfaceGrid>& surfaces, Pred pred) {
  double area = 0, covered = 0;
  for (const SurfaceGrid& g : surfaces) {
    if (!pred(g)) continue;
    area += g.area_m2;
    covered += g.area_m2 * g.CoveredFraction();
  }
  return area > 0 ? covered / area : 0;
}
}  // namespace

double CoverageMap::WallsFraction() const {
  return Fraction(surfaces_, [](const SurfaceGrid& g) { return !g.roof; });
}
double CoverageMap::RoofsFraction() const {
  return Fraction(surfaces_, [](const SurfaceGrid& g) { return g.roof; });
}
double CoverageMap::OverallFraction() const {
  return Fraction(surfaces_, [](const SurfaceGrid&) { return true; });
}

ExploredGrid::ExploredGrid(const SceneModel& scene, double cell_size_m)
    : cell_m_(cell_size_m),
      half_x_m_(scene.size_x_m() / 2),
      half_y_m_(scene.size_y_m() / 2) {
  nx_ = std::max(1, static_cast<int>(std::ceil(scene.size_x_m() / cell_m_)));
  ny_ = std::max(1, static_cast<int>(std::ceil(scene.size_y_m() / cell_m_)));
  state_.assign(static_cast<size_t>(nx_) * ny_, 0);
  for (int j = 0; j < ny_; ++j) {
    for (int i = 0; i < nx_; ++i) {
      const geo::Vec2 c(-half_x_m_ + (i + 0.5) * cell_m_,
                        -half_y_m_ + (j + 0.5) * cell_m_);
      bool under = false;
      for (const Shape& s : scene.shapes()) {
        if (geo::PointInPolygon(s.footprint, c)) {
          under = true;
          break;
        }
      }
      state_[static_cast<size_t>(j) * nx_ + i] = under ? 2 : 0;
      if (!under) ++valid_;
    }
  }
}

void ExploredGrid::Mark(const geo::Vec2& p) {
  const int i = static_cast<int>(std::floor((p.x() + half_x_m_) / cell_m_));
  const int j = static_cast<int>(std::floor((p.y() + half_y_m_) / cell_m_));
  if (i < 0 || j < 0 || i >= nx_ || j >= ny_) return;
  uint8_t& s = state_[static_cast<size_t>(j) * nx_ + i];
  if (s == 0) {
    s = 1;
    ++seen_;
  }
}

double ExploredGrid::Fraction() const {
  return valid_ ? static_cast<double>(seen_) / valid_ : 0;
}

}  // namespace simcov::world
