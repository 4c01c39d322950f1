#include "agents/core/known_models.h"

namespace simcov::agent {

void KnownModels::SetFootprint(long long id, const geo::Polygon& footprint,
                               double height_m) {
  if (footprint.size() < 3) return;
  if (!(height_m > 0)) height_m = std::numeric_limits<double>::infinity();
  for (Footprint& f : footprints_) {
    if (f.id == id) {
      f.outline = footprint;
      f.height_m = height_m;
      return;
    }
  }
  footprints_.push_back({id, footprint, height_m});
}

void KnownModels::Remove(long long id) {
  std::erase_if(footprints_, [id](const Footprint& f) { return f.id == id; });
}

std::optional<double> KnownModels::HeightUnder(const geo::Vec2& p,
                                               double margin_m) const {
  std::optional<double> tallest;
  for (const Footprint& f : footprints_) {
    if (!geo::PointInPolygon(f.outline, p) &&
        geo::DistanceToBoundary(f.outline, p) > margin_m) {
      continue;
    }
    if (!tallest || f.height_m > *tallest) tallest = f.height_m;
  }
  return tallest;
}

}  // namespace simcov::agent
