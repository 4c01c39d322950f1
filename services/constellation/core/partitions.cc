#include "services/constellation/core/partitions.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "absl/strings/str_cat.h"

namespace simcov::constellation {
namespace {

using geo::Vec2;
using geo::Vec3;

Vec3 Lift(const Vec2& p, double z) { return Vec3(p.x(), p.y(), z); }
Vec3 Horizontal(const Vec2& d) { return Vec3(d.x(), d.y(), 0); }

int Count(double length, double limit) {
  return std::max(1, static_cast<int>(std::ceil(length / limit - 1e-9)));
}

// Roof region of one footprint edge: along-edge range [t0, t1] and depth
// [0, depth] behind the edge (m).
struct Strip {
  double t0 = 0, t1 = 0, depth = 0;
  bool used = false;
};

// Assigns every roof point to its nearest footprint edge (sampled on a grid)
// and returns, per edge, the rectangle in the edge frame holding its points,
// padded by one grid step so that points between samples are covered too.
std::vector<Strip> RoofStrips(const geo::Polygon& footprint) {
  Vec2 lo = footprint[0], hi = footprint[0];
  for (const Vec2& p : footprint) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  // Grid steps that divide the bounding box exactly, so that symmetric
  // footprints get symmetric strips (and share optimisations).
  const double extent = std::max(hi.x() - lo.x(), hi.y() - lo.y());
  const double target = std::max(extent / 96.0, 1e-3);
  const int nx =
      std::max(1, static_cast<int>(std::ceil((hi.x() - lo.x()) / target)));
  const int ny =
      std::max(1, static_cast<int>(std::ceil((hi.y() - lo.y()) / target)));
  const double sx = (hi.x() - lo.x()) / nx, sy = (hi.y() - lo.y()) / ny;
  const double step = std::max(sx, sy);
  const size_t n = footprint.size();
  std::vector<Strip> strips(n);
  for (size_t i = 0; i < n; ++i) {
    strips[i].t1 = (footprint[(i + 1) % n] - footprint[i]).norm();
  }
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      const Vec2 p(lo.x() + (ix + 0.5) * sx, lo.y() + (iy + 0.5) * sy);
      if (!geo::PointInPolygon(footprint, p)) continue;
      double best_d = std::numeric_limits<double>::infinity();
      for (size_t i = 0; i < n; ++i) {
        best_d = std::min(best_d, geo::DistanceToSegment(
                                      footprint[i], footprint[(i + 1) % n], p));
      }
      // Ties (points on a bisector) go to every nearest edge.
      for (size_t i = 0; i < n; ++i) {
        const Vec2 a = footprint[i], b = footprint[(i + 1) % n];
        if (geo::DistanceToSegment(a, b, p) > best_d + 1e-9 * step) continue;
        const Vec2 u = (b - a).normalized();
        const Vec2 inward(-u.y(), u.x());  // left of a CCW edge
        Strip& s = strips[i];
        s.used = true;
        s.t0 = std::min(s.t0, (p - a).dot(u));
        s.t1 = std::max(s.t1, (p - a).dot(u));
        s.depth = std::max(s.depth, (p - a).dot(inward));
      }
    }
  }
  const double pad = 1.5 * step;
  for (size_t i = 0; i < n; ++i) {
    Strip& s = strips[i];
    const double length = (footprint[(i + 1) % n] - footprint[i]).norm();
    if (s.t0 < 0) s.t0 -= pad;
    if (s.t1 > length) s.t1 += pad;
    s.depth = s.used ? s.depth + pad : pad;
    s.used = true;
  }
  return strips;
}

}  // namespace

const char* KindName(PartitionKind kind) {
  switch (kind) {
    case PartitionKind::kWall:
      return "wall";
    case PartitionKind::kRoof:
      return "roof";
    case PartitionKind::kCorner:
      return "corner";
  }
  return "wall";
}

double PartitionGeom::AreaM2() const {
  double sum = 0;
  for (const Piece& p : pieces) sum += p.AreaM2();
  return sum;
}

std::string PartitionGeom::Id() const {
  return absl::StrCat("s", surface, "/", KindName(kind), "/", column, "/", row);
}

std::string PartitionGeom::GeometryKey() const {
  const Vec3 up = Up();
  std::string key = KindName(kind);
  auto add = [&](const Vec3& p) {
    const Vec3 d = p - target;
    for (double c : {d.dot(right), d.dot(up), d.dot(axis)}) {
      absl::StrAppend(&key, ",", std::llround(c * 1e6));
    }
  };
  for (const Piece& piece : pieces) {
    absl::StrAppend(&key, ";");
    add(piece.At(0, 0));
    add(piece.At(piece.len_u_m, 0));
    add(piece.At(0, piece.len_v_m));
  }
  return key;
}

std::vector<geo::Wall> ResolveWalls(const geo::ObjectModel& object) {
  if (!object.walls.empty()) return object.walls;
  return geo::WallsFromFootprint(geo::MakeCounterClockwise(object.footprint),
                                 object.height_m);
}

absl::StatusOr<Layout> MakeLayout(const geo::ObjectModel& object,
                                  const std::vector<geo::Wall>& walls,
                                  const Options& options,
                                  double delta_px_per_m) {
  const geo::Camera& cam = options.camera;
  Layout layout;
  layout.distance_m = cam.focal_px / delta_px_per_m;
  // Sec. 4.3 with PAPER-NOTES item 2: y_P - y_i = L_P / tan(alpha_H / 2),
  // i.e. the image footprint w y / f is twice the partition width.
  layout.width_m = layout.distance_m * std::tan(cam.hfov_rad / 2);
  layout.height_m =
      cam.height_px * layout.distance_m / (options.lambda_as * cam.focal_px);
  const double closest =
      layout.distance_m *
      (1 - (options.Relaxed() ? options.relax_distance_fraction : 0));
  layout.roof_depression_rad =
      std::max(std::numbers::pi / 4,
               std::asin(std::min(1.0, options.safe_distance_m / closest)));

  std::vector<bool> selected(walls.size(), options.wall_indices.empty());
  for (int i : options.wall_indices) selected[i] = true;

  // Count first so that a huge object cannot allocate without bound.
  const double lp = layout.width_m, hp = layout.height_m;
  double count = 0;
  for (size_t i = 0; i < walls.size(); ++i) {
    if (!selected[i]) continue;
    const double cols = Count(walls[i].LengthM(), lp);
    count += cols * Count(walls[i].height_m, hp) * 2.0;  // wall + corner
  }
  std::vector<Strip> strips;
  const bool has_roof = object.footprint.size() >= 3 && object.height_m > 0;
  const geo::Polygon footprint =
      has_roof ? geo::MakeCounterClockwise(object.footprint) : geo::Polygon{};
  if (has_roof) {
    strips = RoofStrips(footprint);
    for (size_t e = 0; e < strips.size(); ++e) {
      count += static_cast<double>(Count(strips[e].t1 - strips[e].t0, lp)) *
               Count(strips[e].depth, hp);
    }
  }
  if (count > kMaxPartitions) {
    return absl::InvalidArgumentError(absl::StrCat(
        "object needs about ", count, " partitions at delta = ", delta_px_per_m,
        " px/m, more than the cap of ", kMaxPartitions));
  }

  // Walls.
  for (size_t i = 0; i < walls.size(); ++i) {
    if (!selected[i]) continue;
    const geo::Wall& w = walls[i];
    const Vec3 u = Horizontal(w.Direction());
    const Vec3 normal = Horizontal(w.OutwardNormal());
    const int cols = Count(w.LengthM(), lp), rows = Count(w.height_m, hp);
    const double s = w.LengthM() / cols, t = w.height_m / rows;
    for (int c = 0; c < cols; ++c) {
      for (int r = 0; r < rows; ++r) {
        PartitionGeom p;
        p.kind = PartitionKind::kWall;
        p.surface = static_cast<int>(i);
        p.column = c;
        p.row = r;
        Piece piece;
        piece.origin = Lift(w.start, w.base_z_m + r * t) + c * s * u;
        piece.u = u;
        piece.v = Vec3::UnitZ();
        piece.len_u_m = s;
        piece.len_v_m = t;
        p.pieces = {piece};
        p.target = piece.At(s / 2, t / 2);
        p.axis = -normal;
        p.right = u;
        p.corners = {piece.At(0, 0), piece.At(s, 0), piece.At(s, t),
                     piece.At(0, t)};
        layout.partitions.push_back(std::move(p));
      }
    }
  }

  // Roof strips, each projected onto the side of the wall it borders.
  if (has_roof) {
    const size_t n = footprint.size();
    const double psi = layout.roof_depression_rad;
    for (size_t e = 0; e < n; ++e) {
      const Vec2 a = footprint[e], b = footprint[(e + 1) % n];
      // The wall this edge belongs to: the selected wall nearest to it.
      int surface = -1;
      double best = std::numeric_limits<double>::infinity();
      for (size_t i = 0; i < walls.size(); ++i) {
        const double d =
            (walls[i].start - a).norm() + (walls[i].end - b).norm();
        if (d < best) {
          best = d;
          surface = static_cast<int>(i);
        }
      }
      if (surface < 0 || !selected[surface]) continue;
      const Strip& st = strips[e];
      const Vec2 dir = (b - a).normalized();
      const Vec3 u = Horizontal(dir);
      const Vec3 inward(-dir.y(), dir.x(), 0);
      const int cols = Count(st.t1 - st.t0, lp), rows = Count(st.depth, hp);
      const double s = (st.t1 - st.t0) / cols, t = st.depth / rows;
      for (int c = 0; c < cols; ++c) {
        for (int r = 0; r < rows; ++r) {
          PartitionGeom p;
          p.kind = PartitionKind::kRoof;
          p.surface = surface;
          p.column = c;
          p.row = r;
          Piece piece;
          piece.origin =
              Lift(a, object.height_m) + (st.t0 + c * s) * u + r * t * inward;
          piece.u = u;
          piece.v = inward;
          piece.len_u_m = s;
          piece.len_v_m = t;
          p.pieces = {piece};
          p.target = piece.At(s / 2, t / 2);
          p.axis = std::cos(psi) * inward - std::sin(psi) * Vec3::UnitZ();
          p.right = u;
          p.corners = {piece.At(0, 0), piece.At(s, 0), piece.At(s, t),
                       piece.At(0, t)};
          layout.partitions.push_back(std::move(p));
        }
      }
    }
  }

  // Corner partitions: the end of wall i and the start of the wall that
  // continues from its end point, seen along the bisector of both normals.
  for (size_t i = 0; i < walls.size(); ++i) {
    if (!selected[i]) continue;
    const geo::Wall& wi = walls[i];
    int next = -1;
    for (size_t j = 0; j < walls.size(); ++j) {
      if (j != i && (walls[j].start - wi.end).norm() <=
                        1e-6 * std::max(1.0, wi.LengthM())) {
        next = static_cast<int>(j);
        break;
      }
    }
    if (next < 0) continue;
    const geo::Wall& wj = walls[next];
    const Vec3 ni = Horizontal(wi.OutwardNormal());
    const Vec3 nj = Horizontal(wj.OutwardNormal());
    const Vec3 bisector = ni + nj;
    if (bisector.norm() < 1e-6) continue;  // walls fold back on each other
    const double base = std::max(wi.base_z_m, wj.base_z_m);
    const double top =
        std::min(wi.base_z_m + wi.height_m, wj.base_z_m + wj.height_m);
    if (top - base <= 1e-6) continue;
    const double ai = std::min(lp / 2, wi.LengthM() / 2);
    const double aj = std::min(lp / 2, wj.LengthM() / 2);
    const Vec3 ui = Horizontal(wi.Direction());
    const Vec3 uj = Horizontal(wj.Direction());
    const int rows = Count(top - base, hp);
    const double t = (top - base) / rows;
    for (int r = 0; r < rows; ++r) {
      PartitionGeom p;
      p.kind = PartitionKind::kCorner;
      p.surface = static_cast<int>(i);
      p.column = 0;
      p.row = r;
      const double z = base + r * t;
      Piece a;
      a.origin = Lift(wi.end, z) - ai * ui;
      a.u = ui;
      a.v = Vec3::UnitZ();
      a.len_u_m = ai;
      a.len_v_m = t;
      Piece b;
      b.origin = Lift(wj.start, z);
      b.u = uj;
      b.v = Vec3::UnitZ();
      b.len_u_m = aj;
      b.len_v_m = t;
      p.pieces = {a, b};
      p.corner_vertex = Lift(wi.end, z + t / 2);
      p.target = p.corner_vertex;
      p.axis = -bisector.normalized();
      p.right = Vec3(p.axis.y(), -p.axis.x(), 0);
      p.corners = {a.At(0, 0), b.At(aj, 0), b.At(aj, t), a.At(0, t)};
      layout.partitions.push_back(std::move(p));
    }
  }
  return layout;
}

}  // namespace simcov::constellation
