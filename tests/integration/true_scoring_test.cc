// Honest scoring still lets exact plans cover the paper's scenarios: for
// every object of scenarios A and B the constellation core plans from the
// true footprint and height (paper parameters, k = 1, 2, 3, the other
// shapes and the area as known surroundings), k cameras are placed exactly
// at each feasible partition's viewpoints, and the world's CaptureValidator
// scores each group on the true surfaces. Each object's covered fraction
// must reach what the scoring before true-surface checks gave on the same
// plans.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "services/constellation/core/planner.h"
#include "world/capture.h"
#include "world/coverage.h"
#include "world/ray_caster.h"
#include "world/scenario.h"
#include "world/scene_model.h"

namespace simcov {
namespace {

namespace cs = constellation;

// Covered fractions per object under the scoring before true-surface
// checks (one lead ray hitting any object made a group valid, every check
// ran on the requested partition), measured on the same plans:
//  - `as_planned`: corner partitions sent as the plan gives them (the chord
//    across the corner); the chord lies inside the building, so those
//    groups were refused as occluded;
//  - `projected`: corner partitions as the agents sent them then, the chord
//    projected from the rig's centre onto the plane through the vertex.
struct Baseline {
  const char* scenario;
  int k;
  std::vector<double> as_planned;
  std::vector<double> projected;
};
const Baseline kBaselines[] = {
    {"a",
     1,
     {0.9357, 0.6880, 1.0000, 0.7468},
     {0.9357, 0.6880, 1.0000, 0.7468}},
    {"a",
     2,
     {1.0000, 0.5836, 0.7711, 0.8913},
     {1.0000, 0.6253, 0.8498, 0.8913}},
    {"a",
     3,
     {1.0000, 0.8552, 0.7711, 0.8913},
     {1.0000, 0.9680, 0.8580, 0.8913}},
    {"b",
     1,
     {0.9357, 0.6140, 1.0000, 0.7468, 0.6897, 0.5676},
     {0.9357, 0.6587, 1.0000, 0.7468, 0.7543, 0.5676}},
    {"b",
     2,
     {1.0000, 0.5964, 0.7711, 0.8913, 0.8161, 0.3784},
     {1.0000, 0.6531, 0.8498, 0.8913, 0.8161, 0.4125}},
    {"b",
     3,
     {1.0000, 0.6574, 0.7711, 0.8913, 0.8161, 0.6216},
     {1.0000, 0.7521, 0.8580, 0.8913, 0.8707, 0.6655}},
};

const world::ScenarioSpec& Scenario(const std::string& name) {
  static std::map<std::string, world::ScenarioSpec> cache;
  auto it = cache.find(name);
  if (it == cache.end()) {
    absl::StatusOr<world::ScenarioSpec> spec = world::LoadScenarioFile(
        std::string(SIMCOV_SOURCE_DIR) + "/scenarios/" + name + ".yaml");
    EXPECT_TRUE(spec.ok()) << spec.status();
    it = cache.emplace(name, spec.ok() ? *spec : world::ScenarioSpec{}).first;
  }
  return it->second;
}

// The plan of every object of `name` at `k`, once per process.
const std::vector<cs::Plan>& Plans(const std::string& name, int k) {
  static std::map<std::pair<std::string, int>, std::vector<cs::Plan>> cache;
  auto it = cache.find({name, k});
  if (it != cache.end()) return it->second;
  const world::ScenarioSpec& spec = Scenario(name);
  const world::SceneModel scene(spec);
  const std::vector<world::Shape>& shapes = scene.shapes();
  std::vector<cs::Plan> plans;
  for (int o = 0; o < scene.object_count(); ++o) {
    cs::Request req;  // paper parameters by default
    req.object.footprint = shapes[o].footprint;
    req.object.height_m = shapes[o].height_m;
    req.options.k = k;
    req.options.seed = 7;
    req.surroundings.has_bounds = true;
    req.surroundings.bounds_min =
        geo::Vec2(-spec.size_x_m / 2, -spec.size_y_m / 2);
    req.surroundings.bounds_max =
        geo::Vec2(spec.size_x_m / 2, spec.size_y_m / 2);
    for (size_t s = 0; s < shapes.size(); ++s) {
      if (static_cast<int>(s) == o) continue;
      req.surroundings.others.push_back(
          {shapes[s].footprint, shapes[s].height_m});
    }
    absl::StatusOr<cs::Plan> plan = cs::ComputePlan(req);
    EXPECT_TRUE(plan.ok()) << plan.status();
    plans.push_back(plan.ok() ? *std::move(plan) : cs::Plan{});
  }
  return cache.emplace(std::pair{name, k}, std::move(plans)).first->second;
}

struct Score {
  std::vector<double> fraction;  // per object
  int groups = 0;
  int valid = 0;
  double mean_delta_px_per_m = 0;
};

// Every feasible partition of every plan captured from its viewpoints;
// groups that cover nothing are printed with `print_failures`.
Score Capture(const std::string& name, int k, const world::WorldConfig& config,
              bool print_failures) {
  const world::ScenarioSpec& spec = Scenario(name);
  world::SceneModel scene(spec);
  world::RayCaster caster(&scene);
  world::CoverageMap coverage(scene, config.cell_size_m);
  world::CaptureValidator validator(&caster, &coverage, config);
  const std::vector<cs::Plan>& plans = Plans(name, k);
  Score score;
  int64_t tick = 0;
  for (size_t o = 0; o < plans.size(); ++o) {
    for (const cs::PartitionPlan& p : plans[o].partitions) {
      if (p.status != cs::PartitionStatus::kFeasible) continue;
      world::CaptureRequest request;
      request.group_id = scene.shapes()[o].id + "/" + p.geom.Id();
      for (int i = 0; i < 4; ++i) request.partition[i] = p.geom.corners[i];
      if (p.geom.kind == cs::PartitionKind::kCorner) {
        request.corner_vertex = p.geom.corner_vertex;
      }
      request.delta_px_per_m = plans[o].delta.delta_px_per_m;
      request.k = k;
      std::vector<world::CaptureMember> members;
      std::vector<world::Sphere> bodies;
      for (const cs::Viewpoint& v : p.viewpoints) {
        const int id = static_cast<int>(members.size()) + 1;
        members.push_back({id,
                           world::CameraPose{v.pose.position, v.pose.YawRad(),
                                             v.pose.PitchRad()},
                           request});
        bodies.push_back({v.pose.position, config.limits.radius_m, id});
      }
      const world::GroupResult g =
          validator.Evaluate(members, k, bodies, ++tick);
      ++score.groups;
      if (g.outcome == world::CaptureOutcome::kValid) {
        ++score.valid;
      } else if (print_failures) {
        std::printf("  %s at k = %d: %s: %s\n", request.group_id.c_str(), k,
                    world::CaptureOutcomeName(g.outcome), g.reason.c_str());
      }
    }
  }
  for (int o = 0; o < scene.object_count(); ++o) {
    score.fraction.push_back(coverage.ObjectFraction(o));
  }
  score.mean_delta_px_per_m = coverage.MeanDeltaPxPerM();
  return score;
}

// Capture with the default config, once per process.
const Score& DefaultScore(const std::string& name, int k) {
  static std::map<std::pair<std::string, int>, Score> cache;
  auto it = cache.find({name, k});
  if (it == cache.end()) {
    it = cache.emplace(std::pair{name, k}, Capture(name, k, {}, true)).first;
  }
  return it->second;
}

void Print(const char* label, const Baseline& b, const Score& s) {
  std::printf(
      "scenario %s k=%d %s: %d of %d groups valid, mean delta %.1f "
      "px/m, covered:",
      b.scenario, b.k, label, s.valid, s.groups, s.mean_delta_px_per_m);
  for (double f : s.fraction) std::printf(" %.4f", f);
  std::printf("\n");
}

TEST(TrueScoringTest, ExactPlansStillCoverThePaperScenarios) {
  for (const Baseline& b : kBaselines) {
    SCOPED_TRACE(absl::StrCat("scenario ", b.scenario, ", k = ", b.k));
    const Score& s = DefaultScore(b.scenario, b.k);
    Print("true surfaces", b, s);
    ASSERT_EQ(s.fraction.size(), b.as_planned.size());
    // Nearly every feasible partition still covers true cells.
    EXPECT_GE(s.valid, s.groups - 1);
    for (size_t o = 0; o < s.fraction.size(); ++o) {
      SCOPED_TRACE(absl::StrCat("block-", o + 1));
      const double before = std::max(b.as_planned[o], b.projected[o]);
      if (before >= 0.99) {
        EXPECT_GE(s.fraction[o], 0.99);
      }
      EXPECT_GE(s.fraction[o], b.as_planned[o]);
      // The projected corner counted wall points seen beyond the chord's
      // ends, off the partition (block-3 at k = 2: 0.8498 before, 0.8447
      // now); the true-surface rule no longer does.
      EXPECT_GE(s.fraction[o], b.projected[o] - 0.01);
    }
  }
}

TEST(TrueScoringTest, SurfaceDensityThresholdCostsTheObliqueViews) {
  // The planned delta checked against the density on the true surface
  // rather than f / z: roofs (seen at >= 45 degrees) and corners fall
  // below the plan, fronto-parallel walls do not.
  world::WorldConfig strict;
  strict.delta_check = world::DeltaCheck::kSurfaceDensity;
  for (const Baseline& b : kBaselines) {
    SCOPED_TRACE(absl::StrCat("scenario ", b.scenario, ", k = ", b.k));
    const Score& planar = DefaultScore(b.scenario, b.k);
    const Score surface = Capture(b.scenario, b.k, strict, false);
    Print("surface-density threshold", b, surface);
    double lost = 0;
    for (size_t o = 0; o < planar.fraction.size(); ++o) {
      EXPECT_LE(surface.fraction[o], planar.fraction[o] + 1e-9);
      lost += planar.fraction[o] - surface.fraction[o];
    }
    EXPECT_GT(lost / static_cast<double>(planar.fraction.size()), 0.05);
    EXPECT_LT(surface.valid, planar.valid);
  }
}

}  // namespace
}  // namespace simcov
