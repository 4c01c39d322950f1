// What a drone knows of the area it has seen: a coarse grid of ground cells
// its own camera's view has covered, merged with what peers report in
// their heartbeats. For the explored end of a mission (Sec. 3: "the
// specified area is fully explored"), judged by the drone itself.
#ifndef SIMCOV_AGENTS_CORE_EXPLORED_MAP_H_
#define SIMCOV_AGENTS_CORE_EXPLORED_MAP_H_

#include <cstdint>
#include <string>
#include <vector>

#include "world/geometry.h"

namespace simcov::agent {

// The camera as the drone knows its specification.
struct CameraView {
  geo::Vec3 position_m = geo::Vec3::Zero();
  double yaw_rad = 0;    // heading of the optical axis
  double pitch_rad = 0;  // elevation of the optical axis, 0 = level
  double hfov_rad = 1.0471975511965976;  // horizontal field of view
  double vfov_rad = 0.6283185;           // vertical: 2 atan(540 / 1662.8)
  double range_m = 120;                  // depth range
};

class ExploredMap {
 public:
  // The area rectangle in cells of `cell_m` (the last row and column may
  // stick out). REQUIRES: max > min, cell_m > 0.
  ExploredMap(const geo::Vec2& area_min_m, const geo::Vec2& area_max_m,
              double cell_m);

  // Marks the cells whose centre (on the ground) lies in the camera's view:
  // within both fields of view and the range. Nothing it cannot know is
  // used, so cells behind a building count as seen: the estimate errs on
  // the explored side.
  void MarkView(const CameraView& view);

  // Cells seen, as a bitmap (row-major, bit i of byte i / 8): what a
  // heartbeat carries.
  const std::string& bits() const { return bits_; }
  // ORs a peer's bitmap in; one of another size (another area or cell
  // size) is ignored. Returns false then.
  bool Merge(const std::string& bits);

  double Fraction() const;  // cells seen / cells, 0..1
  int cols() const { return cols_; }
  int rows() const { return rows_; }
  bool Seen(int col, int row) const;

 private:
  geo::Vec2 min_m_;
  double cell_m_;
  int cols_ = 0, rows_ = 0;
  int seen_ = 0;
  std::string bits_;
};

}  // namespace simcov::agent

#endif  // SIMCOV_AGENTS_CORE_EXPLORED_MAP_H_
