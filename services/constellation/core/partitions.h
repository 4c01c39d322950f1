// Partitions of an object's surfaces (Sec. 4.3): every wall is split into a
// grid of partitions of width <= L_P and height <= H_P; the roof is split
// into strips, each attached to the wall it is seen across and projected
// onto that wall's side; a corner partition is added to the right of each
// wall. Each partition carries the frame its k cameras share.
#ifndef SIMCOV_SERVICES_CONSTELLATION_CORE_PARTITIONS_H_
#define SIMCOV_SERVICES_CONSTELLATION_CORE_PARTITIONS_H_

#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "services/constellation/core/options.h"
#include "world/geometry.h"

namespace simcov::constellation {

enum class PartitionKind { kWall, kRoof, kCorner };
const char* KindName(PartitionKind kind);  // "wall", "roof", "corner"

// A planar rectangle {origin + a u + b v : a in [0, len_u], b in [0, len_v]}
// with orthonormal u, v (metres).
struct Piece {
  geo::Vec3 origin = geo::Vec3::Zero();
  geo::Vec3 u = geo::Vec3::UnitX();
  geo::Vec3 v = geo::Vec3::UnitZ();
  double len_u_m = 0;
  double len_v_m = 0;

  geo::Vec3 At(double a_m, double b_m) const {
    return origin + a_m * u + b_m * v;
  }
  double AreaM2() const { return len_u_m * len_v_m; }
};

struct PartitionGeom {
  PartitionKind kind = PartitionKind::kWall;
  int surface = 0;            // wall index
  int column = 0;             // along the wall
  int row = 0;                // wall row or roof depth slice
  std::vector<Piece> pieces;  // one; two for a corner (both faces)
  // Shared camera frame: every camera looks along `axis` with `right` as
  // its image x axis and lies on the line target + x right - d axis.
  geo::Vec3 target = geo::Vec3::Zero();         // m
  geo::Vec3 axis = geo::Vec3::UnitY();          // unit
  geo::Vec3 right = geo::Vec3::UnitX();         // unit, horizontal, _|_ axis
  std::array<geo::Vec3, 4> corners;             // see constellation.proto
  geo::Vec3 corner_vertex = geo::Vec3::Zero();  // corner partitions only

  geo::Vec3 Up() const { return right.cross(axis); }
  double AreaM2() const;
  std::string Id() const;  // "s<surface>/<kind>/<column>/<row>"
  // Identical for partitions whose pieces are congruent in the camera
  // frame; objectives depend on nothing else.
  std::string GeometryKey() const;
};

struct Layout {
  double distance_m = 0;           // nominal camera distance f / delta, m
  double width_m = 0;              // L_P = distance tan(alpha_H / 2), m
  double height_m = 0;             // H_P = h distance / (lambda_as f), m
  double roof_depression_rad = 0;  // roof cameras look down by this angle
  std::vector<PartitionGeom> partitions;
};

// The walls of `object`: the given ones, else those of its footprint made
// counter-clockwise.
std::vector<geo::Wall> ResolveWalls(const geo::ObjectModel& object);

// Partitions of the walls selected by options.wall_indices (all when empty)
// at resolution `delta_px_per_m`. INVALID_ARGUMENT when more than
// kMaxPartitions would be needed.
absl::StatusOr<Layout> MakeLayout(const geo::ObjectModel& object,
                                  const std::vector<geo::Wall>& walls,
                                  const Options& options,
                                  double delta_px_per_m);

}  // namespace simcov::constellation

#endif  // SIMCOV_SERVICES_CONSTELLATION_CORE_PARTITIONS_H_
