#include "agents/core/nav/height_map.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"

namespace simcov::agent::nav {
namespace {

constexpr float kInfF = std::numeric_limits<float>::infinity();
constexpr double kMaxColumns = 4096;
// Updates whose boxes ChangedSince can still answer; a planner that re-checks
// its path after every frame asks about the last one or two.
constexpr size_t kChangesKept = 32;

// Columns along one axis, as a double so that absurd extents do not overflow.
double Columns(double min_m, double max_m, double cell_m) {
  return std::ceil((max_m - min_m) / cell_m - 1e-9);
}

// floor(v) as an int in [lo, hi]; NaN gives lo.
int FloorClamped(double v, int lo, int hi) {
  if (!(v >= lo)) return lo;
  if (v >= hi) return hi;
  return static_cast<int>(std::floor(v));
}

}  // namespace

absl::Status HeightMap::Options::Validate() const {
  const char* names[2] = {"x", "y"};
  for (int a = 0; a < 2; ++a) {
    if (!std::isfinite(min_m[a])) {
      return absl::InvalidArgumentError(
          absl::StrCat("min_m.", names[a], " must be finite, got ", min_m[a]));
    }
    if (!std::isfinite(max_m[a]) || !(max_m[a] > min_m[a])) {
      return absl::InvalidArgumentError(
          absl::StrCat("max_m.", names[a], " must be finite and > min_m.",
                       names[a], " = ", min_m[a], ", got ", max_m[a]));
    }
  }
  if (!std::isfinite(cell_m) || !(cell_m > 0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("cell_m must be > 0, got ", cell_m));
  }
  if (!std::isfinite(ground_m)) {
    return absl::InvalidArgumentError(
        absl::StrCat("ground_m must be finite, got ", ground_m));
  }
  const double w = Columns(min_m.x(), max_m.x(), cell_m);
  const double h = Columns(min_m.y(), max_m.y(), cell_m);
  if (w > kMaxColumns || h > kMaxColumns) {
    return absl::InvalidArgumentError(absl::StrCat(
        "cell_m = ", cell_m, " gives ", w, " x ", h,
        " columns, at most 4096 x 4096 allowed (raise cell_m or shrink "
        "min_m/max_m)"));
  }
  return absl::OkStatus();
}

HeightMap::HeightMap(const Options& options)
    : options_(options),
      width_(static_cast<int>(
          Columns(options.min_m.x(), options.max_m.x(), options.cell_m))),
      height_(static_cast<int>(
          Columns(options.min_m.y(), options.max_m.y(), options.cell_m))),
      lower_m_(static_cast<size_t>(width_) * height_, -kInfF),
      upper_m_(static_cast<size_t>(width_) * height_, kInfF) {}

int HeightMap::CellX(double x_m) const {
  return FloorClamped((x_m - options_.min_m.x()) / options_.cell_m, -1, width_);
}

int HeightMap::CellY(double y_m) const {
  return FloorClamped((y_m - options_.min_m.y()) / options_.cell_m, -1,
                      height_);
}

geo::Vec2 HeightMap::CellCenter(int ix, int iy) const {
  return geo::Vec2(options_.min_m.x() + (ix + 0.5) * options_.cell_m,
                   options_.min_m.y() + (iy + 0.5) * options_.cell_m);
}

double HeightMap::TopAt(const geo::Vec2& p_m) const {
  return Top(CellX(p_m.x()), CellY(p_m.y()));
}

void HeightMap::Touch(int ix, int iy) {
  if (pending_.empty()) {
    pending_ = Box{ix, iy, ix, iy};
    return;
  }
  pending_.x0 = std::min(pending_.x0, ix);
  pending_.y0 = std::min(pending_.y0, iy);
  pending_.x1 = std::max(pending_.x1, ix);
  pending_.y1 = std::max(pending_.y1, iy);
}

inline void HeightMap::Pass(int ix, int iy, double z_m) {
  const int i = Index(ix, iy);
  const float z = static_cast<float>(z_m);
  if (z > lower_m_[i] && z < upper_m_[i]) {
    upper_m_[i] = z;
    Touch(ix, iy);
  }
}

void HeightMap::Hit(int ix, int iy, double z_m) {
  const int i = Index(ix, iy);
  const float z = static_cast<float>(z_m);
  if (!(z > lower_m_[i])) return;
  lower_m_[i] = z;
  // The rays that set a lower bound passed over the free part of the cell:
  // a wall runs through it, so they said nothing of its top.
  if (upper_m_[i] < z) {
    upper_m_[i] = kInfF;
    Touch(ix, iy);
  }
}

void HeightMap::Ray(const geo::Vec3& from_m, const geo::Vec3& to_m,
                    bool ends_free) {
  // Grid coordinates: column ix spans u in [ix, ix + 1).
  const double inv = 1.0 / options_.cell_m;
  const double u0 = (from_m.x() - options_.min_m.x()) * inv;
  const double v0 = (from_m.y() - options_.min_m.y()) * inv;
  const double du = (to_m.x() - from_m.x()) * inv;
  const double dv = (to_m.y() - from_m.y()) * inv;
  const double inv_du = 1 / du, inv_dv = 1 / dv;  // +-inf along an axis
  // The parameter range [0, 1], clipped to the grid (Liang-Barsky) unless
  // both ends are inside, as they nearly always are.
  double t0 = 0, t1 = 1;
  const double u1 = u0 + du, v1 = v0 + dv;
  if (!(u0 >= 0 && v0 >= 0 && u0 < width_ && v0 < height_ && u1 >= 0 &&
        v1 >= 0 && u1 < width_ && v1 < height_)) {
    auto clip = [&](double lo, double hi, double p0, double d, double inv_d) {
      if (d == 0) return p0 >= lo && p0 <= hi;
      double ta = (lo - p0) * inv_d, tb = (hi - p0) * inv_d;
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      return t0 <= t1;
    };
    if (!clip(0, width_, u0, du, inv_du) || !clip(0, height_, v0, dv, inv_dv)) {
      return;
    }
  }
  const bool end_inside = t1 >= 1;
  int ix = FloorClamped(u0 + t0 * du, 0, width_ - 1);
  int iy = FloorClamped(v0 + t0 * dv, 0, height_ - 1);
  const int ex = FloorClamped(u0 + t1 * du, 0, width_ - 1);
  const int ey = FloorClamped(v0 + t1 * dv, 0, height_ - 1);
  const int sx = du > 0 ? 1 : -1, sy = dv > 0 ? 1 : -1;
  // Parameter at the next x (y) column edge and between two of them. An
  // axis with no extent never steps: its end column is its start column.
  double tx = (ix + (sx > 0) - u0) * inv_du;
  double ty = (iy + (sy > 0) - v0) * inv_dv;
  const double dtx = std::abs(inv_du), dty = std::abs(inv_dv);
  const double z0 = from_m.z(), dz = to_m.z() - from_m.z();
  const bool rising = dz >= 0;
  // Exactly one step per column edge crossed; once a coordinate reaches its
  // end column it never steps again, so rounding at a corner cannot carry
  // the walk past the end. Written without branches on the step's axis
  // (selects, not jumps): on a diagonal ray it is a coin toss per column.
  int nx = std::abs(ex - ix), ny = std::abs(ey - iy);
  int idx = Index(ix, iy);
  const int didx_x = sx, didx_y = sy * width_;
  const float* lower = lower_m_.data();
  float* upper = upper_m_.data();
  // A ray that ends on a return says nothing of a column that holds
  // returns where it passes below its own: rising towards a face seen at a
  // slant, it crosses the free part of the face's nearer columns just above
  // their highest returns (perception keeps one point per voxel, not the
  // highest), and would bound walls it is about to hit. Descending onto a
  // roof, it passes above its return and bounds the roof's other columns.
  const float occupied_floor =
      ends_free ? -kInfF : static_cast<float>(to_m.z());
  auto pass = [&](int i, float z) {
    if (z > lower[i] && z < upper[i] &&
        (z > occupied_floor || lower[i] == -kInfF)) {
      upper[i] = z;
      Touch(i % width_, i / width_);
    }
  };
  double t_in = t0;
  while (nx + ny > 0) {
    const bool step_x = ny == 0 || (nx != 0 && tx < ty);
    const double t_out = std::min(step_x ? tx : ty, t1);
    // The lowest height of the ray inside the column.
    pass(idx, static_cast<float>(z0 + dz * (rising ? t_in : t_out)));
    t_in = std::max(t_in, t_out);
    idx += step_x ? didx_x : didx_y;
    tx += step_x ? dtx : 0.0;
    ty += step_x ? 0.0 : dty;
    nx -= step_x;
    ny -= !step_x;
  }
  // The last column holds the ray's end unless the ray left the grid.
  if (!end_inside || ends_free) {
    pass(idx, static_cast<float>(z0 + dz * (rising ? t_in : t1)));
  }
}

void HeightMap::EndUpdate() {
  if (pending_.empty()) return;
  ++version_;
  changes_.emplace_back(version_, pending_);
  if (changes_.size() > kChangesKept) changes_.erase(changes_.begin());
  pending_ = Box{};
}

void HeightMap::Insert(const MapFrame& frame) {
  for (const geo::Vec3& h : frame.hits_m) {
    const int ix = CellX(h.x()), iy = CellY(h.y());
    if (Contains(ix, iy)) Hit(ix, iy, h.z());
  }
  for (const geo::Vec3& h : frame.hits_m) Ray(frame.origin_m, h, false);
  for (const geo::Vec3& g : frame.ground_m) Ray(frame.origin_m, g, true);
  for (const geo::Vec3& m : frame.misses_m) Ray(frame.origin_m, m, true);
  EndUpdate();
}

void HeightMap::CarveBody(const geo::Vec3& p_m, double body_radius_m) {
  const int ix = CellX(p_m.x()), iy = CellY(p_m.y());
  if (Contains(ix, iy)) Pass(ix, iy, p_m.z() - body_radius_m);
  EndUpdate();
}

HeightMap::Box HeightMap::ChangedSince(int64_t since) const {
  if (since >= version_) return Box{};
  // Versions are consecutive, one per recorded update.
  if (changes_.empty() || since < changes_.front().first - 1) {
    return Box{0, 0, width_ - 1, height_ - 1};
  }
  Box out;
  for (const auto& [v, b] : changes_) {
    if (v <= since) continue;
    if (out.empty()) {
      out = b;
      continue;
    }
    out.x0 = std::min(out.x0, b.x0);
    out.y0 = std::min(out.y0, b.y0);
    out.x1 = std::max(out.x1, b.x1);
    out.y1 = std::max(out.y1, b.y1);
  }
  return out;
}

void HeightMap::Occupy(int ix, int iy, double top_m,
                       std::vector<Saved>* saved) {
  if (!Contains(ix, iy)) return;
  const int i = Index(ix, iy);
  saved->push_back({i, lower_m_[i], upper_m_[i]});
  const float top = static_cast<float>(top_m);
  lower_m_[i] = std::max(lower_m_[i], top);
  upper_m_[i] = std::max(upper_m_[i], lower_m_[i]);
}

void HeightMap::Restore(const std::vector<Saved>& saved) {
  for (auto it = saved.rbegin(); it != saved.rend(); ++it) {
    lower_m_[it->index] = it->lower;
    upper_m_[it->index] = it->upper;
  }
}

}  // namespace simcov::agent::nav
