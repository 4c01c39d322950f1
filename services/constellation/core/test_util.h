// Fixtures shared by the constellation core tests.
#ifndef SIMCOV_SERVICES_CONSTELLATION_CORE_TEST_UTIL_H_
#define SIMCOV_SERVICES_CONSTELLATION_CORE_TEST_UTIL_H_

#include "services/constellation/core/options.h"
#include "world/geometry.h"

namespace simcov::constellation::testing {

// A box object of `size` (m) centred at `center` with height `height_m`.
inline Request BoxRequest(const geo::Vec2& center, const geo::Vec2& size,
                          double height_m, int k) {
  Request r;
  r.object.footprint = geo::BoxFootprint(center, size, 0.0);
  r.object.height_m = height_m;
  r.options.k = k;
  r.options.seed = 7;
  return r;
}

// An L-shaped footprint (one reflex corner), counter-clockwise, metres.
inline geo::Polygon LShape() {
  return {{0, 0}, {20, 0}, {20, 8}, {8, 8}, {8, 16}, {0, 16}};
}

}  // namespace simcov::constellation::testing

#endif  // SIMCOV_SERVICES_CONSTELLATION_CORE_TEST_UTIL_H_
