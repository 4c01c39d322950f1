#include "services/constellation/core/options.h"

#include <cmath>
#include <string>

#include "absl/strings/str_cat.h"

namespace simcov::constellation {
namespace {

bool Finite(double v) { return std::isfinite(v); }

absl::Status Bad(const std::string& field, const std::string& rule,
                 double value) {
  return absl::InvalidArgumentError(
      absl::StrCat(field, " must be ", rule, ", got ", value));
}

absl::Status CheckPoint(const std::string& field, const geo::Vec2& p) {
  for (int i = 0; i < 2; ++i) {
    const double v = p[i];
    const std::string name = absl::StrCat(field, i == 0 ? ".x" : ".y");
    if (!Finite(v)) return Bad(name, "finite", v);
    if (std::abs(v) > kMaxCoordinateM) {
      return Bad(name, absl::StrCat("within +-", kMaxCoordinateM, " m"), v);
    }
  }
  return absl::OkStatus();
}

absl::Status CheckPolygon(const std::string& field,
                          const geo::Polygon& polygon) {
  if (polygon.size() < 3 || polygon.size() > kMaxVertices) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, " must have 3..", kMaxVertices, " vertices, got ",
                     polygon.size()));
  }
  for (size_t i = 0; i < polygon.size(); ++i) {
    if (auto s = CheckPoint(absl::StrCat(field, "[", i, "]"), polygon[i]);
        !s.ok()) {
      return s;
    }
  }
  if (auto s = geo::CheckSimple(polygon); !s.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, " is not a simple polygon: ", s.message()));
  }
  return absl::OkStatus();
}

absl::Status CheckHeight(const std::string& field, double v) {
  if (!Finite(v) || v <= 0 || v > kMaxCoordinateM) {
    return Bad(field, absl::StrCat("finite and in (0, ", kMaxCoordinateM, "]"),
               v);
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status Options::Validate() const {
  if (auto s = camera.Validate(); !s.ok()) return s;
  if (k < 1 || k > kMaxK) return Bad("k", absl::StrCat("in 1..", kMaxK), k);
  if (!Finite(lambda) || lambda < 0 || lambda > 1) {
    return Bad("lambda", "in [0, 1]", lambda);
  }
  if (!Finite(lambda_as) || lambda_as < 1 || lambda_as > 100) {
    return Bad("lambda_as", "in [1, 100]", lambda_as);
  }
  if (!Finite(lambda_de) || lambda_de < 0 || lambda_de > 1e6) {
    return Bad("lambda_de", "in [0, 1e6]", lambda_de);
  }
  if (!Finite(lambda_me) || lambda_me < 0 || lambda_me > 1e6) {
    return Bad("lambda_me", "in [0, 1e6]", lambda_me);
  }
  if (!Finite(epsilon_d_px) || epsilon_d_px <= 0 || epsilon_d_px > 1e3) {
    return Bad("epsilon_d_px", "in (0, 1000]", epsilon_d_px);
  }
  if (!Finite(match_a) || match_a <= 0 || match_a > 1e6) {
    return Bad("match_a", "in (0, 1e6]", match_a);
  }
  if (!Finite(match_b_per_rad) || match_b_per_rad <= 0 ||
      match_b_per_rad > 1e3) {
    return Bad("match_b_per_rad", "in (0, 1000]", match_b_per_rad);
  }
  if (!Finite(safe_distance_m) || safe_distance_m <= 0 ||
      safe_distance_m > 1e3) {
    return Bad("safe_distance_m", "in (0, 1000]", safe_distance_m);
  }
  if (!Finite(min_overlap_fraction) || min_overlap_fraction < 0.5 ||
      min_overlap_fraction > 0.95) {
    return Bad("min_overlap_fraction", "in [0.5, 0.95]", min_overlap_fraction);
  }
  if (!Finite(drone_separation_m) || drone_separation_m < 0 ||
      drone_separation_m > 1e3) {
    return Bad("drone_separation_m", "in [0, 1000]", drone_separation_m);
  }
  const double delta_max = camera.DeltaMaxPxPerM(safe_distance_m);
  if (!Finite(delta_min_px_per_m) || delta_min_px_per_m <= 0 ||
      delta_min_px_per_m >= delta_max) {
    return Bad("delta_min_px_per_m",
               absl::StrCat("in (0, delta_max = ", delta_max, ")"),
               delta_min_px_per_m);
  }
  if (delta_mode == DeltaMode::kFixed &&
      (!Finite(fixed_delta_px_per_m) || fixed_delta_px_per_m <= 0 ||
       fixed_delta_px_per_m > delta_max * (1 + 1e-9))) {
    return Bad("delta_px_per_m",
               absl::StrCat("in (0, delta_max = ", delta_max, "]"),
               fixed_delta_px_per_m);
  }
  if (!Finite(relax_distance_fraction) || relax_distance_fraction < 0 ||
      relax_distance_fraction > 0.5) {
    return Bad("relax_distance_fraction", "in [0, 0.5]",
               relax_distance_fraction);
  }
  if (population < 8 || population > kMaxPopulation || population % 4 != 0) {
    return Bad("budget.population",
               absl::StrCat("a multiple of 4 in [8, ", kMaxPopulation, "]"),
               population);
  }
  if (generations < 1 || generations > kMaxGenerations) {
    return Bad("budget.generations",
               absl::StrCat("in [1, ", kMaxGenerations, "]"), generations);
  }
  if (parallel_teams < 1 || parallel_teams > 1000) {
    return Bad("parallel_teams", "in [1, 1000]", parallel_teams);
  }
  return absl::OkStatus();
}

absl::Status ValidateRequest(const Request& request) {
  if (auto s = request.options.Validate(); !s.ok()) return s;
  const geo::ObjectModel& object = request.object;
  if (object.walls.empty()) {
    if (auto s = CheckPolygon("object.footprint", object.footprint); !s.ok()) {
      return s;
    }
    if (auto s = CheckHeight("object.height", object.height_m); !s.ok()) {
      return s;
    }
  } else {
    if (object.walls.size() > kMaxWalls) {
      return absl::InvalidArgumentError(
          absl::StrCat("object.walls must have at most ", kMaxWalls,
                       " walls, got ", object.walls.size()));
    }
    for (size_t i = 0; i < object.walls.size(); ++i) {
      const geo::Wall& w = object.walls[i];
      const std::string f = absl::StrCat("object.walls[", i, "]");
      if (auto s = CheckPoint(f + ".start", w.start); !s.ok()) return s;
      if (auto s = CheckPoint(f + ".end", w.end); !s.ok()) return s;
      if (!(w.LengthM() > 1e-3)) {
        return Bad(f + ".length", "> 0.001 m", w.LengthM());
      }
      if (!Finite(w.base_z_m) || w.base_z_m < 0 ||
          w.base_z_m > kMaxCoordinateM) {
        return Bad(f + ".base_z", "finite and >= 0", w.base_z_m);
      }
      if (auto s = CheckHeight(f + ".height", w.height_m); !s.ok()) return s;
    }
    if (!object.footprint.empty()) {
      if (auto s = CheckPolygon("object.footprint", object.footprint);
          !s.ok()) {
        return s;
      }
      if (auto s = CheckHeight("object.height", object.height_m); !s.ok()) {
        return s;
      }
    }
  }
  const size_t wall_count =
      object.walls.empty() ? object.footprint.size() : object.walls.size();
  for (size_t i = 0; i < request.options.wall_indices.size(); ++i) {
    const int index = request.options.wall_indices[i];
    if (index < 0 || static_cast<size_t>(index) >= wall_count) {
      return Bad(absl::StrCat("wall_indices[", i, "]"),
                 absl::StrCat("in [0, ", wall_count, ")"), index);
    }
  }
  const Surroundings& sur = request.surroundings;
  if (sur.has_bounds) {
    if (auto s = CheckPoint("surroundings.bounds_min", sur.bounds_min);
        !s.ok()) {
      return s;
    }
    if (auto s = CheckPoint("surroundings.bounds_max", sur.bounds_max);
        !s.ok()) {
      return s;
    }
    for (int i = 0; i < 2; ++i) {
      if (!(sur.bounds_max[i] > sur.bounds_min[i])) {
        return Bad(absl::StrCat("surroundings.bounds_max.", i == 0 ? "x" : "y"),
                   absl::StrCat("> bounds_min (", sur.bounds_min[i], ")"),
                   sur.bounds_max[i]);
      }
    }
  }
  if (sur.others.size() > kMaxObstacles) {
    return absl::InvalidArgumentError(
        absl::StrCat("surroundings.others must have at most ", kMaxObstacles,
                     " entries, got ", sur.others.size()));
  }
  for (size_t i = 0; i < sur.others.size(); ++i) {
    const std::string f = absl::StrCat("surroundings.others[", i, "]");
    if (auto s = CheckPolygon(f + ".footprint", sur.others[i].footprint);
        !s.ok()) {
      return s;
    }
    if (auto s = CheckHeight(f + ".height", sur.others[i].height_m); !s.ok()) {
      return s;
    }
  }
  return absl::OkStatus();
}

}  // namespace simcov::constellation
