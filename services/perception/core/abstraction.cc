#include "services/perception/core/abstraction.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <unordered_map>
#include <unordered_set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "services/perception/core/robust.h"

namespace simcov::perception {
namespace {

using geo::Polygon;

// Largest grid accepted, cells (an object of about 1 km at 0.25 m cells).
constexpr int64_t kMaxGridCells = 16'000'000;

std::string Str(const Vec2& p) {
  return absl::StrFormat("(%.2f, %.2f)", p.x(), p.y());
}

absl::Status CheckFinite(const std::vector<Vec3>& points, const char* name) {
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) {
      return absl::InvalidArgumentError(
          absl::StrFormat("%s[%d] must be finite, got (%g, %g, %g)", name, i,
                          points[i].x(), points[i].y(), points[i].z()));
    }
  }
  return absl::OkStatus();
}

// An occupancy grid over the ground plane; cell (i, j) covers
// [origin + cell * (i, j), origin + cell * (i + 1, j + 1)).
struct Grid {
  Vec2 origin_m = Vec2::Zero();
  double cell_m = 0;
  int nx = 0;
  int ny = 0;
  std::vector<uint8_t> data;

  int Index(int i, int j) const { return j * nx + i; }
  bool Inside(int i, int j) const {
    return i >= 0 && j >= 0 && i < nx && j < ny;
  }
  bool At(int i, int j) const { return Inside(i, j) && data[Index(i, j)] != 0; }
  std::array<int, 2> CellOf(const Vec2& p) const {
    return {static_cast<int>(std::floor((p.x() - origin_m.x()) / cell_m)),
            static_cast<int>(std::floor((p.y() - origin_m.y()) / cell_m))};
  }
};

std::vector<std::array<int, 2>> DiskOffsets(int radius_cells) {
  std::vector<std::array<int, 2>> offsets;
  for (int dj = -radius_cells; dj <= radius_cells; ++dj) {
    for (int di = -radius_cells; di <= radius_cells; ++di) {
      if (di * di + dj * dj <= radius_cells * radius_cells) {
        offsets.push_back({di, dj});
      }
    }
  }
  return offsets;
}

std::vector<uint8_t> Dilate(const Grid& grid, int radius_cells) {
  const auto offsets = DiskOffsets(radius_cells);
  std::vector<uint8_t> out(grid.data.size(), 0);
  for (int j = 0; j < grid.ny; ++j) {
    for (int i = 0; i < grid.nx; ++i) {
      if (!grid.data[grid.Index(i, j)]) continue;
      for (const auto& o : offsets) {
        if (grid.Inside(i + o[0], j + o[1])) {
          out[grid.Index(i + o[0], j + o[1])] = 1;
        }
      }
    }
  }
  return out;
}

std::vector<uint8_t> Erode(const Grid& grid, int radius_cells) {
  const auto offsets = DiskOffsets(radius_cells);
  std::vector<uint8_t> out(grid.data.size(), 0);
  for (int j = 0; j < grid.ny; ++j) {
    for (int i = 0; i < grid.nx; ++i) {
      if (!grid.data[grid.Index(i, j)]) continue;
      bool all = true;
      for (const auto& o : offsets) {
        if (!grid.At(i + o[0], j + o[1])) {
          all = false;
          break;
        }
      }
      out[grid.Index(i, j)] = all ? 1 : 0;
    }
  }
  return out;
}

// 4-connected flood fill of the cells equal to `value` from `seeds`; marks
// them in `reached`.
void Flood(const Grid& grid, const std::vector<uint8_t>& cells, uint8_t value,
           std::vector<int> seeds, std::vector<uint8_t>& reached) {
  while (!seeds.empty()) {
    const int c = seeds.back();
    seeds.pop_back();
    const int i = c % grid.nx;
    const int j = c / grid.nx;
    const std::array<std::array<int, 2>, 4> next = {
        {{i - 1, j}, {i + 1, j}, {i, j - 1}, {i, j + 1}}};
    for (const auto& n : next) {
      if (!grid.Inside(n[0], n[1])) continue;
      const int k = grid.Index(n[0], n[1]);
      if (reached[k] || cells[k] != value) continue;
      reached[k] = 1;
      seeds.push_back(k);
    }
  }
}

// The outline of the mask cells of `grid`, traced counter-clockwise on cell
// corners; the loop of largest area when pinches split it. Corner vertices
// only.
Polygon TraceOutline(const Grid& grid) {
  // Directed boundary edges with the mask on their left, keyed by start
  // corner * 4 + direction (0 = +x, 1 = +y, 2 = -x, 3 = -y).
  const int64_t corners_x = grid.nx + 1;
  std::unordered_map<int64_t, bool> edges;  // value: already traced
  auto key = [&](int i, int j, int dir) {
    return (static_cast<int64_t>(j) * corners_x + i) * 4 + dir;
  };
  for (int j = 0; j < grid.ny; ++j) {
    for (int i = 0; i < grid.nx; ++i) {
      if (!grid.At(i, j)) continue;
      if (!grid.At(i, j - 1)) edges[key(i, j, 0)] = false;
      if (!grid.At(i + 1, j)) edges[key(i + 1, j, 1)] = false;
      if (!grid.At(i, j + 1)) edges[key(i + 1, j + 1, 2)] = false;
      if (!grid.At(i - 1, j)) edges[key(i, j + 1, 3)] = false;
    }
  }
  constexpr int kDi[4] = {1, 0, -1, 0};
  constexpr int kDj[4] = {0, 1, 0, -1};
  // Deterministic start order.
  std::vector<int64_t> starts;
  starts.reserve(edges.size());
  for (const auto& e : edges) starts.push_back(e.first);
  std::sort(starts.begin(), starts.end());

  Polygon best;
  double best_area = 0;
  for (int64_t start : starts) {
    if (edges[start]) continue;
    std::vector<std::array<int, 2>> corners;
    int64_t current = start;
    int prev_dir = -1;
    while (true) {
      edges[current] = true;
      const int dir = static_cast<int>(current % 4);
      const int64_t corner = current / 4;
      const int i = static_cast<int>(corner % corners_x);
      const int j = static_cast<int>(corner / corners_x);
      if (dir != prev_dir) corners.push_back({i, j});
      prev_dir = dir;
      const int ni = i + kDi[dir];
      const int nj = j + kDj[dir];
      // Left turn first keeps diagonal pinches apart.
      int64_t next = -1;
      for (int turn : {1, 0, 3}) {
        const int64_t k = key(ni, nj, (dir + turn) % 4);
        auto it = edges.find(k);
        if (it != edges.end() && (!it->second || k == start)) {
          next = k;
          break;
        }
      }
      if (next < 0 || next == start) {
        if (next == start && static_cast<int>(start % 4) == prev_dir &&
            corners.size() > 1) {
          corners.erase(corners.begin());  // the start was not a corner
        }
        break;
      }
      current = next;
    }
    Polygon loop;
    loop.reserve(corners.size());
    for (const auto& c : corners) {
      loop.push_back(grid.origin_m + grid.cell_m * Vec2(c[0], c[1]));
    }
    if (loop.size() < 3) continue;
    const double area = geo::SignedArea(loop);
    if (area > best_area) {
      best_area = area;
      best = std::move(loop);
    }
  }
  return best;
}

void SimplifyChain(const Polygon& ring, size_t first, size_t last,
                   double tolerance_m, std::vector<uint8_t>& keep) {
  // `last` may wrap past the end of the ring.
  const size_t n = ring.size();
  const Vec2& a = ring[first % n];
  const Vec2& b = ring[last % n];
  double worst = -1;
  size_t worst_index = first;
  for (size_t k = first + 1; k < last; ++k) {
    const double d = geo::DistanceToSegment(a, b, ring[k % n]);
    if (d > worst) {
      worst = d;
      worst_index = k;
    }
  }
  if (worst > tolerance_m) {
    keep[worst_index % n] = 1;
    SimplifyChain(ring, first, worst_index, tolerance_m, keep);
    SimplifyChain(ring, worst_index, last, tolerance_m, keep);
  }
}

// Intersection of lines {x : n1.x = c1} and {x : n2.x = c2}; false when they
// are (nearly) parallel.
bool IntersectLines(const Vec2& n1, double c1, const Vec2& n2, double c2,
                    Vec2* out) {
  const double det = n1.x() * n2.y() - n1.y() * n2.x();
  if (std::abs(det) < 1e-9) return false;
  *out = Vec2((c1 * n2.y() - c2 * n1.y()) / det,
              (n1.x() * c2 - n2.x() * c1) / det);
  return true;
}

double TurnAngle(const Vec2& in, const Vec2& out) {
  return std::abs(std::atan2(in.x() * out.y() - in.y() * out.x(), in.dot(out)));
}

// Removes vertices where the outline turns by less than `merge_angle_rad`
// and edges shorter than `min_length_m`, until neither is left.
Polygon MergeWalls(Polygon p, double merge_angle_rad, double min_length_m) {
  bool changed = true;
  while (changed && p.size() >= 3) {
    changed = false;
    const size_t n = p.size();
    for (size_t i = 0; i < n; ++i) {
      const Vec2 in = p[i] - p[(i + n - 1) % n];
      const Vec2 out = p[(i + 1) % n] - p[i];
      if (in.norm() == 0 || out.norm() == 0 ||
          TurnAngle(in, out) < merge_angle_rad) {
        p.erase(p.begin() + i);
        changed = true;
        break;
      }
    }
    if (changed || p.size() < 4) continue;
    // Shortest edge first.
    size_t shortest = 0;
    double shortest_m = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < p.size(); ++i) {
      const double l = (p[(i + 1) % p.size()] - p[i]).norm();
      if (l < shortest_m) {
        shortest_m = l;
        shortest = i;
      }
    }
    if (shortest_m >= min_length_m) break;
    const size_t m = p.size();
    const size_t a = shortest;
    const size_t b = (shortest + 1) % m;
    const Vec2 before = p[a] - p[(a + m - 1) % m];
    const Vec2 after = p[(b + 1) % m] - p[b];
    Vec2 joined = (p[a] + p[b]) / 2;
    const Vec2 n1(before.y(), -before.x());
    const Vec2 n2(after.y(), -after.x());
    Vec2 cross;
    if (IntersectLines(n1, n1.dot(p[a]), n2, n2.dot(p[b]), &cross) &&
        (cross - joined).norm() <= 2 * min_length_m) {
      joined = cross;
    }
    p[a] = joined;
    p.erase(p.begin() + b);
    changed = true;
  }
  return p;
}

struct LineFit {
  Vec2 direction = Vec2::UnitX();
  Vec2 normal = -Vec2::UnitY();  // outward: right of direction
  double offset_m = 0;           // normal . x on the line, m
  std::vector<double> residuals_m;
};

// Principal axis direction (oriented like `hint`) and median offset of
// `points`. REQUIRES: points.size() >= 2.
LineFit FitLine(const std::vector<Vec2>& points, const Vec2& hint) {
  Vec2 mean = Vec2::Zero();
  for (const Vec2& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const Vec2& p : points) cov += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> solver(cov);
  LineFit fit;
  fit.direction = solver.eigenvectors().col(1).normalized();
  if (fit.direction.dot(hint) < 0) fit.direction = -fit.direction;
  fit.normal = Vec2(fit.direction.y(), -fit.direction.x());
  std::vector<double> offsets;
  offsets.reserve(points.size());
  for (const Vec2& p : points) offsets.push_back(fit.normal.dot(p));
  std::vector<double> copy = offsets;
  fit.offset_m = Median(copy);
  fit.residuals_m.reserve(points.size());
  for (double o : offsets) fit.residuals_m.push_back(o - fit.offset_m);
  return fit;
}

// Index of the polygon edge nearest to `p` and its distance, m.
std::pair<size_t, double> NearestEdge(const Polygon& polygon, const Vec2& p) {
  size_t best = 0;
  double best_m = std::numeric_limits<double>::infinity();
  for (size_t e = 0; e < polygon.size(); ++e) {
    const double d = geo::DistanceToSegment(
        polygon[e], polygon[(e + 1) % polygon.size()], p);
    if (d < best_m) {
      best_m = d;
      best = e;
    }
  }
  return {best, best_m};
}

// Points assigned to edge `e` of `outline` (nearest edge, within band, away
// from the ends by the trim).
std::vector<Vec2> EdgePoints(const Polygon& outline, size_t e,
                             const std::vector<Vec2>& points,
                             const std::vector<size_t>& nearest,
                             const std::vector<double>& distance_m,
                             const AbstractionConfig& config) {
  const Vec2& a = outline[e];
  const Vec2& b = outline[(e + 1) % outline.size()];
  const double length_m = (b - a).norm();
  const Vec2 dir = (b - a) / length_m;
  const double trim_m = std::min(config.fit_trim_m, length_m / 4);
  std::vector<Vec2> out;
  for (size_t k = 0; k < points.size(); ++k) {
    if (nearest[k] != e || distance_m[k] > config.fit_band_m) continue;
    const double t = (points[k] - a).dot(dir);
    if (t < trim_m || t > length_m - trim_m) continue;
    out.push_back(points[k]);
  }
  return out;
}

}  // namespace

absl::Status AbstractionConfig::Validate() const {
  auto positive = [](double v, const char* name) -> absl::Status {
    if (!std::isfinite(v) || v <= 0) {
      return absl::InvalidArgumentError(
          absl::StrCat(name, " must be > 0, got ", v));
    }
    return absl::OkStatus();
  };
  for (auto [v, name] : std::initializer_list<std::pair<double, const char*>>{
           {cell_m, "cell_m"},
           {gap_closing_m, "gap_closing_m"},
           {simplify_tolerance_m, "simplify_tolerance_m"},
           {merge_angle_rad, "merge_angle_rad"},
           {min_wall_length_m, "min_wall_length_m"},
           {fit_band_m, "fit_band_m"},
           {min_wall_coverage, "min_wall_coverage"},
           {max_loop_gap_rad, "max_loop_gap_rad"}}) {
    if (absl::Status s = positive(v, name); !s.ok()) return s;
  }
  for (auto [v, name] : std::initializer_list<std::pair<double, const char*>>{
           {fit_trim_m, "fit_trim_m"},
           {thin_voxel_m, "thin_voxel_m"},
           {ground_clearance_m, "ground_clearance_m"},
           {roof_margin_m, "roof_margin_m"}}) {
    if (!std::isfinite(v) || v < 0) {
      return absl::InvalidArgumentError(
          absl::StrCat(name, " must be >= 0, got ", v));
    }
  }
  if (merge_angle_rad >= M_PI / 2) {
    return absl::InvalidArgumentError(
        absl::StrCat("merge_angle_rad must be < pi/2, got ", merge_angle_rad));
  }
  if (min_wall_coverage > 1) {
    return absl::InvalidArgumentError(absl::StrCat(
        "min_wall_coverage must be <= 1, got ", min_wall_coverage));
  }
  if (max_loop_gap_rad >= 2 * M_PI) {
    return absl::InvalidArgumentError(absl::StrCat(
        "max_loop_gap_rad must be < 2 pi, got ", max_loop_gap_rad));
  }
  if (min_points < 3) {
    return absl::InvalidArgumentError(
        absl::StrCat("min_points must be >= 3, got ", min_points));
  }
  if (min_points_per_wall < 2) {
    return absl::InvalidArgumentError(absl::StrCat(
        "min_points_per_wall must be >= 2, got ", min_points_per_wall));
  }
  if (height_rank < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("height_rank must be >= 1, got ", height_rank));
  }
  if (!(sway_quantile_low >= 0 && sway_quantile_low < sway_quantile_high &&
        sway_quantile_high <= 1)) {
    return absl::InvalidArgumentError(
        absl::StrCat("sway quantiles must satisfy 0 <= low < high <= 1, got ",
                     sway_quantile_low, " and ", sway_quantile_high));
  }
  return absl::OkStatus();
}

Polygon SimplifyClosed(const Polygon& ring, double tolerance_m) {
  const size_t n = ring.size();
  if (n < 4) return ring;
  // Anchor at the vertex farthest from vertex 0, and the vertex farthest
  // from that one.
  auto farthest_from = [&](const Vec2& p) {
    size_t best = 0;
    for (size_t i = 1; i < n; ++i) {
      if ((ring[i] - p).squaredNorm() > (ring[best] - p).squaredNorm()) {
        best = i;
      }
    }
    return best;
  };
  const size_t a = farthest_from(ring[0]);
  const size_t b = farthest_from(ring[a]);
  const size_t first = std::min(a, b);
  const size_t second = std::max(a, b);
  std::vector<uint8_t> keep(n, 0);
  keep[first] = keep[second] = 1;
  SimplifyChain(ring, first, second, tolerance_m, keep);
  SimplifyChain(ring, second, first + n, tolerance_m, keep);
  Polygon out;
  for (size_t i = 0; i < n; ++i) {
    if (keep[i]) out.push_back(ring[i]);
  }
  return out;
}

namespace {

// Non-empty wall points; every coordinate and height finite.
absl::Status CheckSamples(const ObservationSamples& samples) {
  if (samples.wall_points_m.empty()) {
    return absl::InvalidArgumentError("wall_points is empty");
  }
  if (absl::Status s = CheckFinite(samples.wall_points_m, "wall_points");
      !s.ok()) {
    return s;
  }
  if (absl::Status s = CheckFinite(samples.ascent_points_m, "ascent_points");
      !s.ok()) {
    return s;
  }
  if (absl::Status s = CheckFinite(samples.viewpoints_m, "viewpoints");
      !s.ok()) {
    return s;
  }
  for (size_t i = 0; i < samples.ascent_heights_m.size(); ++i) {
    const double h = samples.ascent_heights_m[i];
    if (!std::isfinite(h) || h <= 0) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "ascent_heights[%d] must be finite and > 0, got %g", i, h));
    }
  }
  return absl::OkStatus();
}

// Median of the ascent readings, else a high order statistic of the point
// heights, m.
absl::StatusOr<double> EstimateHeight(const ObservationSamples& samples,
                                      const AbstractionConfig& config) {
  double height_m = 0;
  if (!samples.ascent_heights_m.empty()) {
    std::vector<double> h = samples.ascent_heights_m;
    height_m = Median(h);
  } else {
    std::vector<double> z;
    z.reserve(samples.wall_points_m.size() + samples.ascent_points_m.size());
    for (const Vec3& p : samples.wall_points_m) z.push_back(p.z());
    for (const Vec3& p : samples.ascent_points_m) z.push_back(p.z());
    const size_t rank = static_cast<size_t>(config.height_rank);
    if (z.size() < rank) {
      return absl::InvalidArgumentError(absl::StrCat(
          "only ", z.size(), " points for the height, height_rank = ", rank,
          " needed"));
    }
    std::nth_element(z.begin(), z.begin() + (rank - 1), z.end(),
                     std::greater<double>());
    height_m = z[rank - 1];
  }
  if (height_m <= config.ground_clearance_m + config.roof_margin_m) {
    return absl::FailedPreconditionError(absl::StrFormat(
        "estimated height %.2f m is not above ground_clearance_m + "
        "roof_margin_m = %.2f m: no wall was observed",
        height_m, config.ground_clearance_m + config.roof_margin_m));
  }
  return height_m;
}

// Points between the ground and the roof projected to the ground (and their
// heights), thinned to one per voxel.
absl::Status GatherFootprintPoints(const ObservationSamples& samples,
                                   const AbstractionConfig& config,
                                   double height_m, std::vector<Vec2>& points,
                                   std::vector<double>& points_z_m) {
  points.reserve(samples.wall_points_m.size() + samples.ascent_points_m.size());
  auto add_points = [&](const std::vector<Vec3>& source) {
    for (const Vec3& p : source) {
      if (p.z() >= config.ground_clearance_m &&
          p.z() <= height_m - config.roof_margin_m) {
        points.push_back(p.head<2>());
        points_z_m.push_back(p.z());
      }
    }
  };
  add_points(samples.wall_points_m);
  add_points(samples.ascent_points_m);
  if (static_cast<int>(points.size()) < config.min_points) {
    return absl::InvalidArgumentError(absl::StrCat(
        "only ", points.size(),
        " wall points lie between the ground and the roof, min_points = ",
        config.min_points, " needed"));
  }

  // Thin to one point per voxel: frames overlap heavily along a loop, and
  // a spatially even sample weights every part of a wall alike.
  if (config.thin_voxel_m > 0) {
    std::unordered_set<int64_t> seen;
    seen.reserve(points.size());
    size_t kept = 0;
    for (size_t k = 0; k < points.size(); ++k) {
      const int64_t ix =
          static_cast<int64_t>(std::floor(points[k].x() / config.thin_voxel_m));
      const int64_t iy =
          static_cast<int64_t>(std::floor(points[k].y() / config.thin_voxel_m));
      const int64_t iz =
          static_cast<int64_t>(std::floor(points_z_m[k] / config.thin_voxel_m));
      const int64_t key =
          ((ix & 0x1FFFFF) << 42) | ((iy & 0x1FFFFF) << 21) | (iz & 0x1FFFFF);
      if (!seen.insert(key).second) continue;
      points[kept] = points[k];
      points_z_m[kept] = points_z_m[k];
      ++kept;
    }
    points.resize(kept);
    points_z_m.resize(kept);
  }
  return absl::OkStatus();
}

// Winding of the viewpoints around the points' centroid, radians; 0 with
// fewer than two viewpoints. FAILED_PRECONDITION when the loop is open.
absl::StatusOr<double> LoopWinding(const std::vector<Vec3>& viewpoints_m,
                                   const std::vector<Vec2>& points,
                                   const AbstractionConfig& config) {
  if (viewpoints_m.size() < 2) return 0.0;
  Vec2 center = Vec2::Zero();
  for (const Vec2& p : points) center += p;
  center /= static_cast<double>(points.size());
  double winding = 0;
  for (size_t i = 1; i < viewpoints_m.size(); ++i) {
    const Vec2 a = viewpoints_m[i - 1].head<2>() - center;
    const Vec2 b = viewpoints_m[i].head<2>() - center;
    winding +=
        WrapAngleRad(std::atan2(b.y(), b.x()) - std::atan2(a.y(), a.x()));
  }
  if (std::abs(winding) < 2 * M_PI - config.max_loop_gap_rad) {
    return absl::FailedPreconditionError(absl::StrFormat(
        "the loop does not close: viewpoints wind %.1f deg around the "
        "object, at least %.1f deg needed",
        std::abs(winding) * 180 / M_PI,
        (2 * M_PI - config.max_loop_gap_rad) * 180 / M_PI));
  }
  return winding;
}

// Outline of the region the wall points enclose: occupancy grid, closing,
// fill, trace, Douglas-Peucker, merged straight walls.
absl::StatusOr<Polygon> TracedOutline(const std::vector<Vec2>& points,
                                      const AbstractionConfig& config) {
  // Occupancy grid, closing and filling.
  Vec2 lo = points[0];
  Vec2 hi = points[0];
  for (const Vec2& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const int radius_cells =
      static_cast<int>(std::ceil(config.gap_closing_m / 2 / config.cell_m));
  const double margin_m = (radius_cells + 3) * config.cell_m;
  Grid grid;
  grid.cell_m = config.cell_m;
  grid.origin_m = lo - Vec2(margin_m, margin_m);
  const double nx = std::ceil((hi.x() - lo.x() + 2 * margin_m) / config.cell_m);
  const double ny = std::ceil((hi.y() - lo.y() + 2 * margin_m) / config.cell_m);
  if (nx * ny > static_cast<double>(kMaxGridCells)) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "wall points spread over %.1f m x %.1f m, more than one object "
        "(grid of %.0f cells > %d)",
        hi.x() - lo.x(), hi.y() - lo.y(), nx * ny, kMaxGridCells));
  }
  grid.nx = static_cast<int>(nx);
  grid.ny = static_cast<int>(ny);
  grid.data.assign(static_cast<size_t>(grid.nx) * grid.ny, 0);
  std::vector<int> points_in_cell(grid.data.size(), 0);
  for (const Vec2& p : points) {
    const auto c = grid.CellOf(p);
    grid.data[grid.Index(c[0], c[1])] = 1;
    ++points_in_cell[grid.Index(c[0], c[1])];
  }
  const std::vector<uint8_t> ring = Dilate(grid, radius_cells);
  std::vector<uint8_t> outside(ring.size(), 0);
  std::vector<int> seeds;
  for (int i = 0; i < grid.nx; ++i) {
    for (int j : {0, grid.ny - 1}) seeds.push_back(grid.Index(i, j));
  }
  for (int j = 0; j < grid.ny; ++j) {
    for (int i : {0, grid.nx - 1}) seeds.push_back(grid.Index(i, j));
  }
  for (int s : seeds) outside[s] = 1;
  Flood(grid, ring, 0, seeds, outside);
  int interior_cells = 0;
  Grid filled = grid;
  for (size_t c = 0; c < ring.size(); ++c) {
    filled.data[c] = outside[c] ? 0 : 1;
    if (!outside[c] && !ring[c]) ++interior_cells;
  }
  if (interior_cells == 0) {
    return absl::FailedPreconditionError(absl::StrFormat(
        "the loop does not close: the %d wall points enclose no area (gaps "
        "wider than gap_closing_m = %.2f m)",
        points.size(), config.gap_closing_m));
  }
  filled.data = Erode(filled, radius_cells);

  // Keep the filled component that holds the most points.
  {
    std::vector<uint8_t> seen(filled.data.size(), 0);
    std::vector<uint8_t> best_cells;
    int64_t best_points = -1;
    for (size_t c = 0; c < filled.data.size(); ++c) {
      if (!filled.data[c] || seen[c]) continue;
      std::vector<uint8_t> component(filled.data.size(), 0);
      component[c] = 1;
      seen[c] = 1;
      Flood(filled, filled.data, 1, {static_cast<int>(c)}, component);
      int64_t count = 0;
      for (size_t k = 0; k < component.size(); ++k) {
        if (component[k]) {
          seen[k] = 1;
          count += points_in_cell[k];
        }
      }
      if (count > best_points) {
        best_points = count;
        best_cells = std::move(component);
      }
    }
    if (best_points <= 0) {
      return absl::FailedPreconditionError(
          "the loop does not close: no filled region holds wall points");
    }
    filled.data = std::move(best_cells);
  }

  // Outline, simplification, merged straight walls.
  Polygon outline = TraceOutline(filled);
  if (outline.size() < 3) {
    return absl::FailedPreconditionError(
        "no outline could be traced around the wall points");
  }
  outline = SimplifyClosed(outline, config.simplify_tolerance_m);
  outline =
      MergeWalls(outline, config.merge_angle_rad, config.min_wall_length_m);
  return outline;
}

// Fits a line to the points of each outline edge and intersects them into
// `footprint`, merging and dropping walls until stable; `outline` is
// updated alongside.
absl::Status FitFootprint(const std::vector<Vec2>& points,
                          const AbstractionConfig& config, Polygon& outline,
                          std::vector<LineFit>& lines, Polygon& footprint) {
  // Merge walls whose fitted lines turn by less than the merge angle or
  // that come out shorter than min_wall_length_m, and refit.
  while (true) {
    if (outline.size() < 3) {
      return absl::FailedPreconditionError(
          absl::StrCat("the outline has ", outline.size(),
                       " walls after merging, a polygon needs at least 3"));
    }
    const size_t n = outline.size();
    std::vector<size_t> nearest(points.size());
    std::vector<double> distance_m(points.size());
    for (size_t k = 0; k < points.size(); ++k) {
      std::tie(nearest[k], distance_m[k]) = NearestEdge(outline, points[k]);
    }
    lines.assign(n, LineFit());
    for (size_t e = 0; e < n; ++e) {
      const Vec2 hint = outline[(e + 1) % n] - outline[e];
      std::vector<Vec2> near =
          EdgePoints(outline, e, points, nearest, distance_m, config);
      if (static_cast<int>(near.size()) >= 2) {
        // Second pass: the points near the first fitted line.
        const LineFit first = FitLine(near, hint);
        std::vector<Vec2> refined;
        for (const Vec2& p : near) {
          if (std::abs(first.normal.dot(p) - first.offset_m) <=
              config.fit_band_m / 2) {
            refined.push_back(p);
          }
        }
        if (refined.size() >= 2) near = std::move(refined);
      }
      if (static_cast<int>(near.size()) < config.min_points_per_wall) {
        return absl::FailedPreconditionError(absl::StrFormat(
            "the loop does not close: wall %d from %s to %s has %d points "
            "within fit_band_m = %.2f m, min_points_per_wall = %d needed",
            e, Str(outline[e]), Str(outline[(e + 1) % n]), near.size(),
            config.fit_band_m, config.min_points_per_wall));
      }
      lines[e] = FitLine(near, hint);
    }
    size_t merge_at = n;
    for (size_t e = 0; e < n; ++e) {
      const size_t prev = (e + n - 1) % n;
      if (TurnAngle(lines[prev].direction, lines[e].direction) <
          config.merge_angle_rad) {
        merge_at = e;
        break;
      }
    }
    if (merge_at < n) {
      outline.erase(outline.begin() + merge_at);
      continue;
    }
    footprint.assign(n, Vec2::Zero());
    for (size_t e = 0; e < n; ++e) {
      const size_t prev = (e + n - 1) % n;
      if (!IntersectLines(lines[prev].normal, lines[prev].offset_m,
                          lines[e].normal, lines[e].offset_m, &footprint[e])) {
        footprint[e] = outline[e];
      }
    }
    // A wall that comes out shorter than min_wall_length_m is a corner
    // artefact (e.g. the envelope of a swaying corner): drop it and refit.
    size_t short_at = n;
    for (size_t e = 0; e < n && n > 3; ++e) {
      if ((footprint[(e + 1) % n] - footprint[e]).norm() <
          config.min_wall_length_m) {
        short_at = e;
        break;
      }
    }
    if (short_at < n) {
      const size_t next = (short_at + 1) % n;
      outline[short_at] = (outline[short_at] + outline[next]) / 2;
      outline.erase(outline.begin() + next);
      continue;
    }
    break;
  }
  if (absl::Status s = geo::CheckSimple(footprint); !s.ok()) {
    return absl::FailedPreconditionError(absl::StrCat(
        "the fitted footprint is not a simple polygon: ", s.message()));
  }
  if (geo::SignedArea(footprint) <= 0) {
    return absl::FailedPreconditionError(
        "the fitted footprint is not counter-clockwise");
  }
  return absl::OkStatus();
}

// Coverage and sway of every wall of result.model, and the object's sway.
absl::Status AddWallEvidence(const std::vector<Vec2>& points,
                             const std::vector<double>& points_z_m,
                             const std::vector<LineFit>& lines,
                             const AbstractionConfig& config,
                             Abstraction& result) {
  const Polygon& footprint = result.model.footprint;
  const double height_m = result.model.height_m;
  const size_t n = footprint.size();
  std::vector<std::vector<double>> along(n);
  std::vector<std::vector<double>> residual(n);
  // Residuals of the upper half scaled to the roof: the sway is a top
  // displacement growing linearly with height.
  std::vector<std::vector<double>> top_residual(n);
  for (size_t k = 0; k < points.size(); ++k) {
    const Vec2& p = points[k];
    const auto [e, d] = NearestEdge(footprint, p);
    if (d > config.fit_band_m) continue;
    const geo::Wall& wall = result.model.walls[e];
    const double t = (p - wall.start).dot(wall.Direction());
    along[e].push_back(t);
    const double trim_m = std::min(config.fit_trim_m, wall.LengthM() / 4);
    if (t >= trim_m && t <= wall.LengthM() - trim_m) {
      const double r = lines[e].normal.dot(p) - lines[e].offset_m;
      residual[e].push_back(r);
      if (points_z_m[k] >= height_m / 2) {
        top_residual[e].push_back(r * height_m / points_z_m[k]);
      }
    }
  }
  const double bin_m = std::max(config.cell_m, config.gap_closing_m / 2);
  for (size_t e = 0; e < n; ++e) {
    WallFit fit;
    fit.wall = result.model.walls[e];
    const double length_m = fit.wall.LengthM();
    const int bins = std::max(1, static_cast<int>(std::ceil(length_m / bin_m)));
    std::vector<uint8_t> hit(bins, 0);
    for (double t : along[e]) {
      const int b = static_cast<int>(std::floor(t / length_m * bins));
      if (b >= 0 && b < bins) hit[b] = 1;
    }
    fit.coverage =
        static_cast<double>(std::count(hit.begin(), hit.end(), 1)) / bins;
    if (fit.coverage < config.min_wall_coverage) {
      return absl::FailedPreconditionError(absl::StrFormat(
          "the loop does not close: wall %d from %s to %s is observed over "
          "%.0f%% of its length, min_wall_coverage = %.0f%% needed",
          e, Str(fit.wall.start), Str(fit.wall.end), 100 * fit.coverage,
          100 * config.min_wall_coverage));
    }
    fit.point_count = static_cast<int>(residual[e].size());
    if (!residual[e].empty()) {
      double sum_sq = 0;
      for (double r : residual[e]) sum_sq += r * r;
      fit.rms_m = std::sqrt(sum_sq / residual[e].size());
      fit.upper_half_observed = static_cast<int>(top_residual[e].size()) >=
                                config.min_points_per_wall;
      // Without points in the upper half the unscaled spread is a lower
      // bound of the wall's top displacement.
      std::vector<double> r =
          fit.upper_half_observed ? top_residual[e] : residual[e];
      const double high = Quantile(r, config.sway_quantile_high);
      const double low = Quantile(r, config.sway_quantile_low);
      fit.sway_amplitude_m = (high - low) / 2;
    }
    result.fits.push_back(fit);
  }
  // The object shears along one unknown direction u with top amplitude A, so
  // wall i sees a_i = A |u . n_i|. Over walls whose normals are spread
  // evenly in their second moment (boxes, L-shapes, regular polygons) the
  // mean of cos^2 is 1/2, hence A = sqrt(2 mean a_i^2).
  // Only walls seen in their upper half take part; without any, the
  // largest lower bound is reported.
  {
    double sum_sq = 0;
    int count = 0;
    for (const WallFit& f : result.fits) {
      if (!f.upper_half_observed) continue;
      sum_sq += f.sway_amplitude_m * f.sway_amplitude_m;
      ++count;
    }
    if (count > 0) {
      result.sway_amplitude_m = std::sqrt(2 * sum_sq / count);
    } else {
      for (const WallFit& f : result.fits) {
        result.sway_amplitude_m =
            std::max(result.sway_amplitude_m, f.sway_amplitude_m);
      }
    }
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<Abstraction> Abstract(const ObservationSamples& samples,
                                     const AbstractionConfig& config) {
  if (absl::Status s = CheckSamples(samples); !s.ok()) return s;
  const absl::StatusOr<double> height_m = EstimateHeight(samples, config);
  if (!height_m.ok()) return height_m.status();
  std::vector<Vec2> points;
  std::vector<double> points_z_m;
  if (absl::Status s =
          GatherFootprintPoints(samples, config, *height_m, points, points_z_m);
      !s.ok()) {
    return s;
  }
  Abstraction result;
  result.points_used = static_cast<int>(points.size());
  const absl::StatusOr<double> winding =
      LoopWinding(samples.viewpoints_m, points, config);
  if (!winding.ok()) return winding.status();
  result.loop_winding_rad = *winding;

  absl::StatusOr<Polygon> outline = TracedOutline(points, config);
  if (!outline.ok()) return outline.status();
  std::vector<LineFit> lines;
  Polygon footprint;
  if (absl::Status s = FitFootprint(points, config, *outline, lines, footprint);
      !s.ok()) {
    return s;
  }
  result.model.footprint = footprint;
  result.model.height_m = *height_m;
  result.model.walls = geo::WallsFromFootprint(footprint, *height_m);
  if (absl::Status s =
          AddWallEvidence(points, points_z_m, lines, config, result);
      !s.ok()) {
    return s;
  }
  return result;
}

}  // namespace simcov::perception
