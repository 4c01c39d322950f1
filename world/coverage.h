// Ground-truth coverage: a grid of cells (edge <= 0.5 m) on every wall and
// roof of every object of interest, each covered cell with the resolution
// it was covered at, and an explored-area grid of the ground. Cells live in
// each shape's rest frame, so a swaying wall keeps its cells.
#ifndef SIMCOV_WORLD_COVERAGE_H_
#define SIMCOV_WORLD_COVERAGE_H_

#include <cstdint>
#include <vector>

#include "world/geometry.h"
#include "world/ray_caster.h"
#include "world/scene_model.h"

namespace simcov::world {

struct SurfaceGrid {
  int shape = -1;         // index into SceneModel::shapes()
  bool roof = false;      // roof grid, else wall `wall`
  int wall = -1;          // footprint edge index
  double area_m2 = 0;     // surface area, m^2
  int nu = 0, nv = 0;     // cells along the wall (or x) and up (or y)
  double du = 0, dv = 0;  // cell edge lengths, metres
  geo::Vec2 origin = geo::Vec2::Zero();  // roof: lower-left corner of bbox
  std::vector<uint8_t> inside;  // roof cells whose centre is in the footprint
  std::vector<uint8_t> covered;
  // Per covered cell: the best capture group's lowest pixel density over
  // its cameras on this cell, px/m (0 while uncovered).
  std::vector<float> delta_px_per_m;
  int valid_cells = 0;
  int covered_cells = 0;

  double CoveredFraction() const {
    return valid_cells ? static_cast<double>(covered_cells) / valid_cells : 0;
  }
  double CellAreaM2() const { return valid_cells ? area_m2 / valid_cells : 0; }
};

// One cell of one surface grid.
struct CellRef {
  int grid = -1;  // index into CoverageMap::surfaces()
  int cell = -1;  // row-major index in that grid

  bool operator<(const CellRef& o) const {
    return grid != o.grid ? grid < o.grid : cell < o.cell;
  }
};

class CoverageMap {
 public:
  CoverageMap(const SceneModel& scene, double cell_size_m);

  // The cell under `point` of the surface `hit` names (a wall or roof of an
  // object of interest); false when there is none.
  bool Locate(const RayHit& hit, const geo::Vec3& point, CellRef* cell) const;
  // Marks `cell` covered at resolution `delta_px_per_m` (the cell keeps the
  // highest it was covered at). Returns the area newly covered, m^2.
  // REQUIRES: `cell` came from Locate.
  double Mark(const CellRef& cell, double delta_px_per_m);
  // Locate, then Mark; 0 when `hit` names no cell.
  double Mark(const RayHit& hit, const geo::Vec3& point, double delta_px_per_m);
  // True when the cell under `point` of the surface of `hit` is covered.
  bool IsCovered(const RayHit& hit, const geo::Vec3& point) const;
  double CellAreaM2(const CellRef& cell) const {
    return surfaces_[cell.grid].CellAreaM2();
  }

  const std::vector<SurfaceGrid>& surfaces() const { return surfaces_; }
  // Area-weighted covered fraction of object `shape` (walls and roof).
  double ObjectFraction(int shape) const;
  double WallsFraction() const;
  double RoofsFraction() const;
  double OverallFraction() const;
  // Covered area of every wall and roof, m^2.
  double CoveredAreaM2() const;
  // Area-weighted mean over the covered cells of the resolution each was
  // covered at, px/m; 0 when nothing is covered.
  double MeanDeltaPxPerM() const;

 private:
  const SceneModel* scene_;
  std::vector<SurfaceGrid> surfaces_;
  std::vector<int> roof_of_;        // per shape: surface index of its roof
  std::vector<int> first_wall_of_;  // per shape: surface index of wall 0
};

// Ground cells of the area seen by any depth frame. Cells under a footprint
// can never be seen and are not counted.
class ExploredGrid {
 public:
  ExploredGrid(const SceneModel& scene, double cell_size_m);
  void Mark(const geo::Vec2& ground_point_m);
  double Fraction() const;

 private:
  double cell_m_;
  double half_x_m_, half_y_m_;
  int nx_ = 0, ny_ = 0;
  std::vector<uint8_t> state_;  // 0 unseen, 1 seen, 2 not counted
  int valid_ = 0;
  int seen_ = 0;
};

}  // namespace simcov::world

#endif  // SIMCOV_WORLD_COVERAGE_H_
