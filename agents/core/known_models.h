// The models of objects a drone was told of (its own Abstract results, the
// footprints in peers' announcements and decisions), for the one question
// its map cannot answer before it has seen the place: whether a planned
// viewpoint lies in or on a building whose model is known.
#ifndef SIMCOV_AGENTS_CORE_KNOWN_MODELS_H_
#define SIMCOV_AGENTS_CORE_KNOWN_MODELS_H_

#include <limits>
#include <optional>
#include <vector>

#include "world/geometry.h"

namespace simcov::agent {

class KnownModels {
 public:
  // Adds or replaces the footprint of object `id`, `height_m` tall
  // (infinite when the height is not known yet, or not positive). A
  // footprint of fewer than three points is ignored.
  void SetFootprint(long long id, const geo::Polygon& footprint,
                    double height_m = std::numeric_limits<double>::infinity());
  // Forgets the footprint of object `id` (if any).
  void Remove(long long id);

  // The tallest known object whose footprint (the polygon itself, not its
  // hull: a drone in an L's inner corner is beside the building, not over
  // it) is within `margin_m` of `p` (horizontally), metres; nullopt when
  // none is. Infinite for an object of unknown height.
  std::optional<double> HeightUnder(const geo::Vec2& p, double margin_m) const;

 private:
  struct Footprint {
    long long id;
    geo::Polygon outline;
    double height_m;
  };
  std::vector<Footprint> footprints_;
};

}  // namespace simcov::agent

#endif  // SIMCOV_AGENTS_CORE_KNOWN_MODELS_H_
