#include "world/scenario_generator.h"

#include <cmath>
#include <limits>
#include <random>

#include "absl/strings/str_cat.h"

namespace simcov::world {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Uniform doubles from a fixed engine, independent of the standard
// library's distribution implementations.
class Uniform {
 public:
  explicit Uniform(uint64_t seed) : engine_(seed) {}
  double operator()(double lo, double hi) {
    const double u =
        static_cast<double>(engine_() >> 11) * (1.0 / 9007199254740992.0);
    return lo + (hi - lo) * u;
  }

 private:
  std::mt19937_64 engine_;
};

double Gap(const geo::Polygon& a, const geo::Polygon& b) {
  if (geo::PolygonsIntersect(a, b)) return 0;
  double best = std::numeric_limits<double>::infinity();
  for (const geo::Vec2& p : a)
    best = std::min(best, geo::DistanceToBoundary(b, p));
  for (const geo::Vec2& p : b)
    best = std::min(best, geo::DistanceToBoundary(a, p));
  return best;
}

}  // namespace

absl::Status GeneratorOptions::Validate() const {
  if (objects < 1 || objects > 200) {
    return absl::InvalidArgumentError(
        absl::StrCat("objects must be in [1, 200], got ", objects));
  }
  if (obstacles < 0 || obstacles > 200) {
    return absl::InvalidArgumentError(
        absl::StrCat("obstacles must be in [0, 200], got ", obstacles));
  }
  for (auto [name, v] : {std::pair{"size_x_m", size_x_m},
                         {"size_y_m", size_y_m},
                         {"min_side_m", min_side_m},
                         {"max_side_m", max_side_m},
                         {"min_height_m", min_height_m},
                         {"max_height_m", max_height_m}}) {
    if (!std::isfinite(v) || v <= 0) {
      return absl::InvalidArgumentError(
          absl::StrCat(name, " must be > 0, got ", v));
    }
  }
  if (max_side_m < min_side_m || max_height_m < min_height_m) {
    return absl::InvalidArgumentError("max_* must be >= min_*");
  }
  return absl::OkStatus();
}

absl::StatusOr<ScenarioSpec> GenerateScenario(const GeneratorOptions& o,
                                              uint64_t seed) {
  if (absl::Status s = o.Validate(); !s.ok()) return s;
  Uniform rnd(seed);
  ScenarioSpec s;
  s.name = absl::StrCat("generated-", o.objects, "-", seed);
  s.source = s.name;
  s.size_x_m = o.size_x_m;
  s.size_y_m = o.size_y_m;
  std::vector<geo::Polygon> placed;
  auto fits = [&](const geo::Polygon& p, double gap) {
    for (const geo::Vec2& v : p) {
      if (std::abs(v.x()) > o.size_x_m / 2 - o.margin_m ||
          std::abs(v.y()) > o.size_y_m / 2 - o.margin_m) {
        return false;
      }
    }
    if (geo::PointInPolygon(p, geo::Vec2::Zero()) ||
        geo::DistanceToBoundary(p, geo::Vec2::Zero()) < o.station_clearance_m) {
      return false;
    }
    for (const geo::Polygon& q : placed) {
      if (Gap(p, q) < gap) return false;
    }
    return true;
  };
  const int total = o.objects + o.obstacles;
  for (int i = 0; i < total; ++i) {
    const bool obstacle = i >= o.objects;
    bool done = false;
    for (int attempt = 0; attempt < 5000 && !done; ++attempt) {
      const geo::Vec2 c(rnd(-o.size_x_m / 2, o.size_x_m / 2),
                        rnd(-o.size_y_m / 2, o.size_y_m / 2));
      const geo::Vec2 size = obstacle
                                 ? geo::Vec2(rnd(2, 4), rnd(2, 4))
                                 : geo::Vec2(rnd(o.min_side_m, o.max_side_m),
                                             rnd(o.min_side_m, o.max_side_m));
      const double yaw = rnd(-kPi / 4, kPi / 4);
      const double h =
          obstacle ? rnd(10, 40) : rnd(o.min_height_m, o.max_height_m);
      const geo::Polygon p = geo::BoxFootprint(c, size, yaw);
      if (!fits(p, obstacle ? o.min_gap_m * 0.7 : o.min_gap_m)) continue;
      ObjectSpec spec;
      spec.id = obstacle ? absl::StrCat("obstacle-", i - o.objects + 1)
                         : absl::StrCat("block-", i + 1);
      spec.footprint = p;
      spec.height_m = std::round(h * 10) / 10;
      (obstacle ? s.obstacles : s.objects).push_back(spec);
      placed.push_back(p);
      done = true;
    }
    if (!done) {
      return absl::ResourceExhaustedError(absl::StrCat(
          "could not place ", obstacle ? "obstacle " : "object ", i + 1, " of ",
          total, " with a gap of ", o.min_gap_m, " m; use fewer"));
    }
  }
  if (absl::Status v = ValidateScenario(s); !v.ok()) return v;
  return s;
}

}  // namespace simcov::world
