// A drone's own map of the space around it, built only from its depth
// frames: a 2.5-D grid whose every column holds what the frames proved of
// the tallest thing standing in it.
//
// The world's buildings and obstacles are extruded prisms standing on flat
// ground, so one number per column describes them exactly: the column's top.
// A frame gives two kinds of evidence. A return off something standing at
// height z proves the column's top is at least z (occupied up to there). A
// ray that passes over a column at height z, or lands on the ground in it,
// proves the top is below z. The map keeps, per column,
//   lower_m: the highest return seen in it (occupied up to there), or none;
//   upper_m: the lowest height a ray passed over it above lower_m, or +inf
//            (unknown) when no ray has.
// The column's worst-case top, Top(), is what planning must assume: upper_m
// when known, +inf (unknown) otherwise, and never below lower_m. A column
// whose top is at or below Options::ground_m is bare ground. Rays that graze
// the free part of a cell below a return there say nothing of its top (a wall
// runs through part of the cell), so a return at z resets a smaller upper_m
// to unknown and later rays count only above the returns. A ray that ends on
// a return counts over a column holding returns only where it is above its
// own: one rising towards a face seen at a slant crosses the free part of
// the face's nearer columns above their highest returns (thinned frames keep
// one point per voxel, not the highest) and would bound walls it is about to
// hit; one descending onto a roof still bounds the roof's other columns.
//
// Not thread-safe. Deterministic: the same frames in the same order give the
// same map.
#ifndef SIMCOV_AGENTS_CORE_NAV_HEIGHT_MAP_H_
#define SIMCOV_AGENTS_CORE_NAV_HEIGHT_MAP_H_

#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "agents/core/nav/map_frame.h"
#include "world/geometry.h"

namespace simcov::agent::nav {

class HeightMap {
 public:
  struct Options {
    // Mapped rectangle, m; rays are clipped to it, queries outside it see
    // unknown columns.
    geo::Vec2 min_m = geo::Vec2(-160, -160);
    geo::Vec2 max_m = geo::Vec2(160, 160);
    double cell_m = 1.0;    // column edge, m
    double ground_m = 0.2;  // a top at or below this is bare ground, m

    // OK when the rectangle is non-empty, the cell positive and the grid at
    // most 4096 x 4096 columns; names the bad field.
    absl::Status Validate() const;
  };

  // REQUIRES: options.Validate().ok().
  explicit HeightMap(const Options& options);

  // Carves the frame's rays (origin to every hit, ground return and miss)
  // and marks its hits. Hits are applied before rays so that a ray grazing a
  // cell beside a return does not clear it.
  void Insert(const MapFrame& frame);
  // The drone itself was at `p_m`: its column holds nothing above
  // p_m.z - body_radius_m.
  void CarveBody(const geo::Vec3& p_m, double body_radius_m);

  // Grid geometry.
  int width() const { return width_; }    // columns along x
  int height() const { return height_; }  // columns along y
  double cell_m() const { return options_.cell_m; }
  const Options& options() const { return options_; }
  bool Contains(int ix, int iy) const {
    return ix >= 0 && iy >= 0 && ix < width_ && iy < height_;
  }
  // Column of a point (may be outside the grid; see Contains).
  int CellX(double x_m) const;
  int CellY(double y_m) const;
  // Centre of a column, m.
  geo::Vec2 CellCenter(int ix, int iy) const;

  // Worst-case top of a column, m: +inf when unknown (and outside the grid).
  // Inline: planners read it for every column around every point they test.
  double Top(int ix, int iy) const {
    return Contains(ix, iy) ? upper_m_[Index(ix, iy)]
                            : std::numeric_limits<double>::infinity();
  }
  double TopAt(const geo::Vec2& p_m) const;
  // Highest return seen in a column, m; -inf when none.
  double Lower(int ix, int iy) const {
    return Contains(ix, iy) ? lower_m_[Index(ix, iy)]
                            : -std::numeric_limits<double>::infinity();
  }
  // Whether anything is known of the column's top (Top() is finite).
  bool Known(int ix, int iy) const {
    return Top(ix, iy) < std::numeric_limits<double>::infinity();
  }
  // Whether a return was seen in the column above the ground.
  bool Occupied(int ix, int iy) const {
    return Lower(ix, iy) > options_.ground_m;
  }

  // Bumped whenever any column's Top() changes.
  int64_t version() const { return version_; }
  // Columns whose Top() changed since version `since` (inclusive bounds;
  // empty when none): a planner re-checks a path that crosses it. Only the
  // last few updates are kept; older `since` gives the whole grid.
  struct Box {
    int x0 = 0, y0 = 0, x1 = -1, y1 = -1;
    bool empty() const { return x1 < x0 || y1 < y0; }
  };
  Box ChangedSince(int64_t since) const;

  // A temporary occupant for one plan (a peer hovering in the way): column
  // (ix, iy) reads as a thing reaching up to top_m until Restore(saved).
  // Neither changes version(). Restore in one call what was saved since
  // the last Restore.
  struct Saved {
    int index = 0;
    float lower = 0, upper = 0;
  };
  void Occupy(int ix, int iy, double top_m, std::vector<Saved>* saved);
  void Restore(const std::vector<Saved>& saved);

 private:
  // Lowers the column's upper bound to z_m if z_m is above its returns.
  void Pass(int ix, int iy, double z_m);
  void Hit(int ix, int iy, double z_m);
  void Touch(int ix, int iy);  // Top() of the column changed
  // Traverses the columns from `from_m` to `to_m`; the column holding
  // `to_m` is passed only when `ends_free` (a ground return or a miss).
  void Ray(const geo::Vec3& from_m, const geo::Vec3& to_m, bool ends_free);
  void EndUpdate();  // records the columns touched since the last one
  int Index(int ix, int iy) const { return iy * width_ + ix; }

  Options options_;
  int width_ = 0;
  int height_ = 0;
  std::vector<float> lower_m_;  // -inf: no return
  // +inf: unknown. Invariant: upper_m_ >= lower_m_, so Top() is upper_m_.
  std::vector<float> upper_m_;
  int64_t version_ = 0;
  // Per update (Insert/CarveBody that changed something): version, box.
  std::vector<std::pair<int64_t, Box>> changes_;
  Box pending_;  // columns touched by the update under way
};

}  // namespace simcov::agent::nav

#endif  // SIMCOV_AGENTS_CORE_NAV_HEIGHT_MAP_H_
