// Collision-free paths to viewpoints (Sec. 4.5, "obstacle bypass"): fly
// straight when the segment is clear; otherwise go around what the drone
// knows of the obstacle at a safe distance, along the obstacle's inflated
// convex hull (wall following at a fixed clearance, planned ahead).
#ifndef SIMCOV_AGENTS_CORE_NAVIGATION_H_
#define SIMCOV_AGENTS_CORE_NAVIGATION_H_

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <unordered_map>
#include <vector>

#include "world/geometry.h"

namespace simcov::agent {

// Convex hull, counter-clockwise, without repeated points.
geo::Polygon ConvexHull(std::vector<geo::Vec2> points);

// Offsets every edge of a counter-clockwise convex polygon outwards by
// `distance_m`, keeping the vertex count (mitred corners).
geo::Polygon InflateConvex(const geo::Polygon& convex, double distance_m);

// True when segment [a, b] passes through the interior of the
// counter-clockwise convex polygon for more than a touch.
bool SegmentCrossesConvex(const geo::Vec2& a, const geo::Vec2& b,
                          const geo::Polygon& convex);

// Shortest path from `start` to `goal` keeping `clearance_m` from every
// obstacle (convex, counter-clockwise): the waypoints after `start`, ending
// with `goal`. Where `start` or `goal` is nearer an obstacle than the
// clearance (a viewpoint close to a wall, a drone pushed aside), that
// obstacle keeps only the clearance the endpoint has, less 0.1 m; an
// obstacle containing an endpoint is ignored. Waypoints are taken
// `node_margin_m` outside the inflated obstacles. When no path exists,
// returns {goal}.
std::vector<geo::Vec2> PlanPath(const geo::Vec2& start, const geo::Vec2& goal,
                                const std::vector<geo::Polygon>& obstacles,
                                double clearance_m, double node_margin_m);

// What a drone knows of the things to avoid: object footprints from
// announcements and decisions, and points where its camera saw something.
class ObstacleMap {
 public:
  // Adds or replaces the footprint of object `id`, `height_m` tall
  // (infinite when the height is not known yet).
  void SetFootprint(long long id, const geo::Polygon& footprint,
                    double height_m = std::numeric_limits<double>::infinity());
  // Adds a seen point of an obstacle or object of radius `radius_m`;
  // merged with a known point nearer than `radius_m`.
  void AddPoint(const geo::Vec2& p, double radius_m);

  // The tallest known object whose footprint (the polygon itself, not its
  // hull: a drone in an L's inner corner is beside the building, not over
  // it) is within `margin_m` of `p` (horizontally), metres; nullopt when
  // none is. Infinite for an object of unknown height.
  std::optional<double> HeightUnder(const geo::Vec2& p, double margin_m) const;
  // The tallest known object whose footprint hull, grown by `margin_m`,
  // the segment from `a` to `b` enters (horizontally), metres; nullopt when
  // none. Infinite for an object of unknown height.
  std::optional<double> HeightAlong(const geo::Vec2& a, const geo::Vec2& b,
                                    double margin_m) const;

  // Unit vectors from `p` towards every known footprint (its outline) and
  // seen point (its radius) whose edge lies within `radius_m` of `p`,
  // horizontally; footprints no taller than `above_z_m` are left out (a
  // drone that high is over them). `p` inside a footprint gives none for
  // it.
  std::vector<geo::Vec2> DirectionsToNear(const geo::Vec2& p, double radius_m,
                                          double above_z_m) const;
  // Horizontal distance from `p` to the nearest seen point (its centre,
  // not its radius), metres; infinite when no point is known.
  double NearestPointM(const geo::Vec2& p) const;
  // The centres of the seen points within `radius_m` of `p`, nearest
  // first, at most `max_count`.
  std::vector<geo::Vec2> PointsNear(const geo::Vec2& p, double radius_m,
                                    int max_count) const;
  // Forgets the footprint of object `id` (if any).
  void Remove(long long id);
  // Whether the footprint of object `id` is known.
  bool HasFootprint(long long id) const;

  // Convex obstacles: footprint hulls and octagons around seen points.
  std::vector<geo::Polygon> Convex() const;
  // Bumped whenever the map changes, so paths are re-planned.
  int version() const { return version_; }

 private:
  struct Footprint {
    long long id;
    geo::Polygon hull;
    double height_m;
    geo::Polygon outline;  // the footprint itself (may be concave)
  };
  struct Point {
    geo::Vec2 p;
    double radius_m;
  };
  std::vector<Footprint> footprints_;
  std::vector<Point> points_;
  int version_ = 0;
};

// Surface points a drone's camera saw, with their heights: the highest
// point seen in each `cell_m` square. ObstacleMap's points are for flight
// in the plane (they block paths at every height); these answer whether
// something lies near a point in 3-D, such as a roof under a viewpoint.
class SurfaceMap {
 public:
  explicit SurfaceMap(double cell_m = 1.0) : cell_m_(cell_m) {}

  void Add(const geo::Vec3& q);

  // Horizontal distance from `p` to the nearest point at least `min_z_m`
  // high, considering points within `radius_m` only; infinite when none.
  double NearestAbove(const geo::Vec2& p, double min_z_m,
                      double radius_m) const;
  // The height of the highest point within `radius_m` of `p`
  // (horizontally); nullopt when none.
  std::optional<double> HighestWithin(const geo::Vec2& p,
                                      double radius_m) const;
  // Points at least `min_z_m` high within `radius_m` of `p`, nearest
  // first, at most `max_count` (horizontal positions).
  std::vector<geo::Vec2> PointsNearAbove(const geo::Vec2& p, double min_z_m,
                                         double radius_m, int max_count) const;
  size_t size() const { return cells_.size(); }

 private:
  static uint64_t Key(int64_t cx, int64_t cy) {
    return (static_cast<uint64_t>(cx) << 32) ^
           static_cast<uint32_t>(static_cast<uint64_t>(cy));
  }
  int64_t Cell(double v) const {
    return static_cast<int64_t>(std::floor(v / cell_m_));
  }
  // Calls `fn` with every point in the cells within `radius_m` of `p`.
  template <class F>
  void ForEachNear(const geo::Vec2& p, double radius_m, F fn) const;

  double cell_m_;
  std::unordered_map<uint64_t, geo::Vec3> cells_;
};

// Adjusts a desired horizontal velocity (m/s) near peers: for every peer
// nearer than `keep_m` the component towards it is removed and a push away
// is added, growing linearly to `max_speed_mps` at contact. The result is
// capped at `max_speed_mps`.
geo::Vec2 SeparateVelocity(const geo::Vec2& desired_mps,
                           const geo::Vec2& self_m,
                           const std::vector<geo::Vec2>& peers_m, double keep_m,
                           double max_speed_mps);

}  // namespace simcov::agent

#endif  // SIMCOV_AGENTS_CORE_NAVIGATION_H_
