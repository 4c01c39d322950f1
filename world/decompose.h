// Convex decomposition of simple polygons, for the collision world and the
// ray caster (which handle convex pieces only).
#ifndef SIMCOV_WORLD_DECOMPOSE_H_
#define SIMCOV_WORLD_DECOMPOSE_H_

#include <vector>

#include "world/geometry.h"

namespace simcov::world {

// True when the counter-clockwise polygon has no reflex vertex (collinear
// vertices allowed).
bool IsConvex(const geo::Polygon& ccw);

// Splits a simple counter-clockwise polygon into convex counter-clockwise
// pieces whose union is the polygon and whose interiors are disjoint:
// ear-clipping triangulation, then Hertel-Mehlhorn merging (removes every
// diagonal whose removal keeps both sides convex; at most 4x the optimal
// number of pieces). A convex input is returned as the only piece.
// Each piece's vertices are vertices of the input; `source_edges` (if not
// null) receives, per piece and per piece edge i (vertex i -> i + 1), the
// index of the input edge it lies on, or -1 for an internal diagonal.
std::vector<geo::Polygon> ConvexDecompose(
    const geo::Polygon& ccw,
    std::vector<std::vector<int>>* source_edges = nullptr);

}  // namespace simcov::world

#endif  // SIMCOV_WORLD_DECOMPOSE_H_
