#include "world/decompose.h"

#include <algorithm>
#include <list>

namespace simcov::world {
namespace {

double Cross(const geo::Vec2& o, const geo::Vec2& a, const geo::Vec2& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

bool IsConvexIndices(const geo::Polygon& p, const std::vector<int>& idx) {
  const size_t n = idx.size();
  for (size_t i = 0; i < n; ++i) {
    if (Cross(p[idx[i]], p[idx[(i + 1) % n]], p[idx[(i + 2) % n]]) < -1e-9) {
      return false;
    }
  }
  return true;
}

// Point strictly inside or on triangle abc (counter-clockwise).
bool InTriangle(const geo::Vec2& a, const geo::Vec2& b, const geo::Vec2& c,
                const geo::Vec2& p) {
  return Cross(a, b, p) >= -1e-12 && Cross(b, c, p) >= -1e-12 &&
         Cross(c, a, p) >= -1e-12;
}

std::vector<std::vector<int>> Triangulate(const geo::Polygon& p) {
  std::vector<int> remaining(p.size());
  for (size_t i = 0; i < p.size(); ++i) remaining[i] = static_cast<int>(i);
  std::vector<std::vector<int>> triangles;
  while (remaining.size() > 3) {
    const size_t n = remaining.size();
    bool clipped = false;
    for (size_t i = 0; i < n && !clipped; ++i) {
      const int ia = remaining[(i + n - 1) % n], ib = remaining[i],
                ic = remaining[(i + 1) % n];
      const geo::Vec2 &a = p[ia], &b = p[ib], &c = p[ic];
      if (Cross(a, b, c) <= 1e-12) continue;  // reflex or degenerate
      bool empty = true;
      for (int j : remaining) {
        if (j == ia || j == ib || j == ic) continue;
        if (InTriangle(a, b, c, p[j])) {
          empty = false;
          break;
        }
      }
      if (!empty) continue;
      triangles.push_back({ia, ib, ic});
      remaining.erase(remaining.begin() + i);
      clipped = true;
    }
    if (!clipped) {
      // Only collinear runs are left: drop a degenerate vertex.
      for (size_t i = 0; i < n; ++i) {
        const int ia = remaining[(i + n - 1) % n], ib = remaining[i],
                  ic = remaining[(i + 1) % n];
        if (std::abs(Cross(p[ia], p[ib], p[ic])) <= 1e-12) {
          remaining.erase(remaining.begin() + i);
          clipped = true;
          break;
        }
      }
      if (!clipped) break;
    }
  }
  if (remaining.size() == 3) triangles.push_back(remaining);
  return triangles;
}

// Merges pieces a and b along their shared edge (u, v) if the result is
// convex; returns the merged index list or an empty one.
std::vector<int> TryMerge(const geo::Polygon& p, const std::vector<int>& a,
                          const std::vector<int>& b) {
  const size_t na = a.size(), nb = b.size();
  for (size_t i = 0; i < na; ++i) {
    const int u = a[i], v = a[(i + 1) % na];
    for (size_t j = 0; j < nb; ++j) {
      if (b[j] != v || b[(j + 1) % nb] != u) continue;
      // a: ... u v ...; b: ... v u ...  Merged: a from v around to u, then
      // b from u (exclusive) around to v (exclusive).
      std::vector<int> merged;
      for (size_t k = 0; k < na; ++k) merged.push_back(a[(i + 1 + k) % na]);
      for (size_t k = 2; k < nb; ++k) merged.push_back(b[(j + k) % nb]);
      if (IsConvexIndices(p, merged)) return merged;
      return {};
    }
  }
  return {};
}

}  // namespace

bool IsConvex(const geo::Polygon& ccw) {
  std::vector<int> idx(ccw.size());
  for (size_t i = 0; i < ccw.size(); ++i) idx[i] = static_cast<int>(i);
  return IsConvexIndices(ccw, idx);
}

std::vector<geo::Polygon> ConvexDecompose(
    const geo::Polygon& ccw, std::vector<std::vector<int>>* source_edges) {
  const int n = static_cast<int>(ccw.size());
  std::vector<std::vector<int>> pieces;
  if (IsConvex(ccw)) {
    std::vector<int> all(n);
    for (int i = 0; i < n; ++i) all[i] = i;
    pieces.push_back(all);
  } else {
    pieces = Triangulate(ccw);
    bool merged_any = true;
    while (merged_any) {
      merged_any = false;
      for (size_t i = 0; i < pieces.size() && !merged_any; ++i) {
        for (size_t j = i + 1; j < pieces.size() && !merged_any; ++j) {
          std::vector<int> merged = TryMerge(ccw, pieces[i], pieces[j]);
          if (merged.empty()) continue;
          pieces[i] = std::move(merged);
          pieces.erase(pieces.begin() + j);
          merged_any = true;
        }
      }
    }
  }
  std::vector<geo::Polygon> out;
  if (source_edges) source_edges->clear();
  for (const std::vector<int>& idx : pieces) {
    geo::Polygon poly;
    std::vector<int> edges;
    for (size_t k = 0; k < idx.size(); ++k) {
      poly.push_back(ccw[idx[k]]);
      const int a = idx[k], b = idx[(k + 1) % idx.size()];
      edges.push_back((a + 1) % n == b ? a : -1);
    }
    out.push_back(std::move(poly));
    if (source_edges) source_edges->push_back(std::move(edges));
  }
  return out;
}

}  // namespace simcov::world
