#include "services/perception/core/abstraction.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "services/perception/core/config.h"
#include "services/perception/core/testing/synthetic_scene.h"

namespace simcov::perception {
namespace {

using geo::Polygon;
using testing::Prism;
using testing::SampleWalls;
using testing::WallSampling;

constexpr double kVertexTolM = 0.5;  // issue bound on vertex error
constexpr double kHeightTolM = 0.5;  // issue bound on height error

Polygon LShape() {
  return {{0, 0}, {20, 0}, {20, 8}, {8, 8}, {8, 18}, {0, 18}};
}

Polygon Pentagon(Vec2 center, double radius_m, double phase_rad) {
  Polygon p;
  for (int i = 0; i < 5; ++i) {
    const double a = phase_rad + 2 * M_PI * i / 5;
    p.push_back(center + radius_m * Vec2(std::cos(a), std::sin(a)));
  }
  return p;
}

// Largest distance from a true vertex to the nearest estimated vertex and
// from an estimated vertex to the nearest true one, m.
double VertexError(const Polygon& truth, const Polygon& estimate) {
  auto one_way = [](const Polygon& from, const Polygon& to) {
    double worst = 0;
    for (const Vec2& p : from) {
      double best = std::numeric_limits<double>::infinity();
      for (const Vec2& q : to) best = std::min(best, (p - q).norm());
      worst = std::max(worst, best);
    }
    return worst;
  };
  return std::max(one_way(truth, estimate), one_way(estimate, truth));
}

ObservationSamples Samples(const Prism& prism, const WallSampling& sampling) {
  ObservationSamples s;
  s.wall_points_m = SampleWalls(prism, sampling);
  s.viewpoints_m =
      testing::LoopViewpoints(prism, 5, prism.height_m / 2, 1.0, nullptr);
  return s;
}

Abstraction MustAbstract(const ObservationSamples& samples,
                         const AbstractionConfig& config = {}) {
  absl::StatusOr<Abstraction> r = Abstract(samples, config);
  EXPECT_TRUE(r.ok()) << r.status();
  return r.ok() ? *r : Abstraction{};
}

// Checks an abstraction against a known prism: vertex count and error,
// height, and that every wall's outward normal points away from the
// footprint with L_i and H_i consistent.
void ExpectMatches(const Prism& truth, const Abstraction& a,
                   const std::string& label) {
  SCOPED_TRACE(label);
  ASSERT_EQ(a.model.footprint.size(), truth.footprint.size());
  EXPECT_LE(VertexError(truth.footprint, a.model.footprint), kVertexTolM);
  EXPECT_NEAR(a.model.height_m, truth.height_m, kHeightTolM);
  EXPECT_NEAR(geo::SignedArea(a.model.footprint),
              geo::SignedArea(truth.footprint),
              0.05 * geo::SignedArea(truth.footprint));
  ASSERT_EQ(a.model.walls.size(), a.model.footprint.size());
  ASSERT_EQ(a.fits.size(), a.model.walls.size());
  for (const geo::Wall& w : a.model.walls) {
    const Vec2 mid = (w.start + w.end) / 2;
    EXPECT_FALSE(
        geo::PointInPolygon(truth.footprint, mid + 0.8 * w.OutwardNormal()));
    EXPECT_TRUE(
        geo::PointInPolygon(truth.footprint, mid - 0.8 * w.OutwardNormal()));
    EXPECT_NEAR(w.height_m, a.model.height_m, 1e-12);
    EXPECT_GT(w.LengthM(), 1.0);
  }
}

struct ShapeCase {
  const char* name;
  Prism prism;
};

std::vector<ShapeCase> Shapes() {
  return {
      {"box", Prism{geo::BoxFootprint({30, -10}, {16, 10}, 0), 12}},
      {"rotated box", Prism{geo::BoxFootprint({-40, 25}, {14, 9}, 0.52), 20}},
      {"L-shape", Prism{LShape(), 15}},
      {"pentagon", Prism{Pentagon({5, 60}, 9, 0.3), 25}},
  };
}

TEST(Abstraction, KnownFootprintsNoiseOff) {
  for (const ShapeCase& c : Shapes()) {
    const Abstraction a = MustAbstract(Samples(c.prism, {}));
    ExpectMatches(c.prism, a, c.name);
    EXPECT_LT(VertexError(c.prism.footprint, a.model.footprint), 0.1) << c.name;
    EXPECT_LT(a.sway_amplitude_m, 0.05) << c.name;
    EXPECT_NEAR(std::abs(a.loop_winding_rad), 2 * M_PI, 0.1) << c.name;
  }
}

TEST(Abstraction, KnownFootprintsNoiseOn) {
  for (const ShapeCase& c : Shapes()) {
    for (uint64_t seed : {1u, 2u, 3u}) {
      WallSampling sampling;
      sampling.noise_sigma_m = 0.1;
      sampling.seed = seed;
      ExpectMatches(c.prism, MustAbstract(Samples(c.prism, sampling)),
                    std::string(c.name) + " seed " + std::to_string(seed));
    }
  }
}

TEST(Abstraction, BoxesHaveFourWallsWithTrueLengths) {
  const Prism box{geo::BoxFootprint({0, 0}, {16, 10}, 0.2), 12};
  WallSampling sampling;
  sampling.noise_sigma_m = 0.05;
  const Abstraction a = MustAbstract(Samples(box, sampling));
  ASSERT_EQ(a.model.walls.size(), 4u);
  std::vector<double> lengths;
  for (const geo::Wall& w : a.model.walls) lengths.push_back(w.LengthM());
  std::sort(lengths.begin(), lengths.end());
  EXPECT_NEAR(lengths[0], 10, 0.3);
  EXPECT_NEAR(lengths[1], 10, 0.3);
  EXPECT_NEAR(lengths[2], 16, 0.3);
  EXPECT_NEAR(lengths[3], 16, 0.3);
  for (const WallFit& f : a.fits) {
    EXPECT_GT(f.point_count, 100);
    EXPECT_NEAR(f.rms_m, 0.05, 0.03);
    EXPECT_GT(f.coverage, 0.95);
  }
}

TEST(Abstraction, SwayingObjectIsFittedAtItsMedianAndReportsAmplitude) {
  const Prism tower{geo::BoxFootprint({10, 10}, {12, 12}, 0.4), 30};
  for (double amplitude : {0.3, 0.6}) {
    WallSampling sampling;
    sampling.sway_amplitude_m = amplitude;
    sampling.noise_sigma_m = 0.03;
    const Abstraction a = MustAbstract(Samples(tower, sampling));
    ExpectMatches(tower, a, "sway " + std::to_string(amplitude));
    EXPECT_NEAR(a.sway_amplitude_m, amplitude, 0.15);
  }
}

TEST(Abstraction, AscentReadingsGiveTheHeightRobustly) {
  const Prism box{geo::BoxFootprint({0, 0}, {10, 10}, 0), 18};
  ObservationSamples s = Samples(box, {});
  s.ascent_heights_m = {18.1, 17.9, 18.0, 40.0, 18.2};  // one outlier
  const Abstraction a = MustAbstract(s);
  EXPECT_NEAR(a.model.height_m, 18.1, 1e-9);
}

TEST(Abstraction, FramesAroundAnLShapeGiveItsModel) {
  // The full chain: depth frames rendered along a wall-following loop and an
  // ascent, back-projected, then abstracted.
  const Prism l{LShape(), 15};
  testing::Scene scene{{l}};
  testing::RenderOptions options;
  options.noise_sigma_m = 0.05;
  std::vector<double> yaws;
  const double standoff_m = 6;
  const std::vector<Vec3> loop =
      testing::LoopViewpoints(l, standoff_m, 8, 2.0, &yaws);
  ObservationSamples s;
  for (size_t i = 0; i < loop.size(); ++i) {
    options.seed = i + 1;
    const DepthFrame f =
        testing::Render(scene, CameraPose{loop[i], yaws[i], 0}, options);
    const std::vector<Vec3> pts = BackProject(f, PixelClass::kObject, 30);
    s.wall_points_m.insert(s.wall_points_m.end(), pts.begin(), pts.end());
  }
  s.viewpoints_m = loop;
  // Ascent at the start of the loop, to 3 m above the roof.
  for (double z = 8; z <= 18; z += 1) {
    Vec3 p = loop[0];
    p.z() = z;
    const DepthFrame f =
        testing::Render(scene, CameraPose{p, yaws[0], 0}, options);
    const std::vector<Vec3> pts = BackProject(f, PixelClass::kObject, 30);
    s.ascent_points_m.insert(s.ascent_points_m.end(), pts.begin(), pts.end());
  }
  ExpectMatches(l, MustAbstract(s), "frames");
}

TEST(Abstraction, PicksTheObjectWithMostPoints) {
  const Prism big{geo::BoxFootprint({0, 0}, {12, 12}, 0), 10};
  const Prism far{geo::BoxFootprint({60, 0}, {4, 4}, 0), 10};
  ObservationSamples s = Samples(big, {});
  const std::vector<Vec3> other = SampleWalls(far, {});
  s.wall_points_m.insert(s.wall_points_m.end(), other.begin(), other.end());
  s.viewpoints_m.clear();
  ExpectMatches(big, MustAbstract(s), "two objects");
}

TEST(Abstraction, EmptyAndNonFiniteSamplesAreInvalid) {
  ObservationSamples s;
  absl::StatusOr<Abstraction> r = Abstract(s, {});
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("wall_points"), std::string::npos);

  s = Samples(Prism{geo::BoxFootprint({0, 0}, {10, 10}, 0), 10}, {});
  s.wall_points_m[5].y() = std::nan("");
  r = Abstract(s, {});
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("wall_points[5]"), std::string::npos);

  s = Samples(Prism{geo::BoxFootprint({0, 0}, {10, 10}, 0), 10}, {});
  s.ascent_heights_m = {12, std::numeric_limits<double>::infinity()};
  r = Abstract(s, {});
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("ascent_heights[1]"), std::string::npos);

  s = Samples(Prism{geo::BoxFootprint({0, 0}, {10, 10}, 0), 10}, {});
  s.viewpoints_m[2].x() = std::nan("");
  EXPECT_EQ(Abstract(s, {}).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(Abstraction, TooFewPointsAreInvalid) {
  ObservationSamples s;
  s.wall_points_m = {{0, 0, 1}, {1, 0, 2}, {1, 1, 5}, {0, 1, 3}};
  absl::StatusOr<Abstraction> r = Abstract(s, {});
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("min_points"), std::string::npos);
}

TEST(Abstraction, OpenLoopsFail) {
  const Prism box{geo::BoxFootprint({0, 0}, {16, 10}, 0), 12};
  // Points of three walls only: the fourth side was never seen.
  ObservationSamples s = Samples(box, {});
  std::vector<Vec3> three;
  for (const Vec3& p : s.wall_points_m) {
    if (p.y() < 4.9) three.push_back(p);
  }
  s.wall_points_m = three;
  s.viewpoints_m.clear();
  absl::StatusOr<Abstraction> r = Abstract(s, {});
  EXPECT_EQ(r.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(r.status().message().find("does not close"), std::string::npos)
      << r.status();

  // All walls, but the drone flew only half way round.
  s = Samples(box, {});
  s.viewpoints_m.resize(s.viewpoints_m.size() / 2);
  r = Abstract(s, {});
  EXPECT_EQ(r.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(r.status().message().find("wind"), std::string::npos);

  // A gap wider than the closing distance in one wall.
  s = Samples(box, {});
  std::vector<Vec3> gapped;
  for (const Vec3& p : s.wall_points_m) {
    if (!(p.y() > 4.9 && std::abs(p.x()) < 2)) gapped.push_back(p);
  }
  s.wall_points_m = gapped;
  s.viewpoints_m.clear();
  r = Abstract(s, {});
  EXPECT_EQ(r.status().code(), absl::StatusCode::kFailedPrecondition)
      << r.status();
}

TEST(Abstraction, NoWallAboveGroundFails) {
  ObservationSamples s;
  for (int i = 0; i < 100; ++i) s.wall_points_m.push_back({i * 0.1, 0, 0.05});
  EXPECT_EQ(Abstract(s, {}).status().code(),
            absl::StatusCode::kFailedPrecondition);
}

TEST(Abstraction, SimplifyClosedKeepsCornersOfAStaircase) {
  // A 10 x 6 rectangle whose edges are staircases of 0.25 m steps.
  Polygon ring;
  for (double x = 0; x < 10; x += 0.5) {
    ring.push_back({x, 0});
    ring.push_back({x + 0.25, 0.1});
  }
  ring.push_back({10, 0});
  ring.push_back({10, 6});
  ring.push_back({0, 6});
  const Polygon simple = SimplifyClosed(ring, 0.3);
  EXPECT_EQ(simple.size(), 4u);
  EXPECT_LE(VertexError({{0, 0}, {10, 0}, {10, 6}, {0, 6}}, simple), 0.3);
}

TEST(Abstraction, ConfigValidation) {
  EXPECT_TRUE(AbstractionConfig{}.Validate().ok());
  AbstractionConfig c;
  c.cell_m = 0;
  EXPECT_NE(c.Validate().message().find("cell_m"), std::string::npos);
  c = {};
  c.min_wall_coverage = 1.5;
  EXPECT_FALSE(c.Validate().ok());
  c = {};
  c.sway_quantile_low = 0.9;
  c.sway_quantile_high = 0.1;
  EXPECT_FALSE(c.Validate().ok());
  c = {};
  c.merge_angle_rad = 2;
  EXPECT_FALSE(c.Validate().ok());
}

TEST(Config, ValidateNamesThePart) {
  EXPECT_TRUE(Config{}.Validate().ok());
  Config c;
  c.abstraction.gap_closing_m = -1;
  EXPECT_NE(c.Validate().message().find("abstraction.gap_closing_m"),
            std::string::npos);
  c = {};
  c.detection.min_cluster_px = 0;
  EXPECT_NE(c.Validate().message().find("detection.min_cluster_px"),
            std::string::npos);
  c = {};
  c.frame_max_range_m = 0;
  EXPECT_FALSE(c.Validate().ok());
  c = {};
  c.world_timeout_ms = 0;
  EXPECT_FALSE(c.Validate().ok());
}

}  // namespace
}  // namespace simcov::perception
