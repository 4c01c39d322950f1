// Latency of the perception core on synthetic scenes: Detect on one frame
// at the world's default size, and Abstract for one wall-following loop
// (points back-projected from the loop's depth frames).
#include <benchmark/benchmark.h>

#include <cstdio>

#include "services/perception/core/abstraction.h"
#include "services/perception/core/detection.h"
#include "services/perception/core/testing/synthetic_scene.h"

namespace simcov::perception {
namespace {

testing::Scene Street() {
  testing::Scene scene;
  scene.prisms.push_back({geo::BoxFootprint({25, 0}, {10, 14}, 0.3), 18});
  scene.prisms.push_back(
      {geo::BoxFootprint({40, 20}, {8, 8}, 0), 12, PixelClass::kObstacle});
  scene.prisms.push_back(
      {geo::BoxFootprint({15, -12}, {3, 3}, 0), 6, PixelClass::kObstacle});
  return scene;
}

void BM_Detect(benchmark::State& state) {
  testing::RenderOptions options;
  options.width_px = static_cast<int>(state.range(0));
  options.height_px = static_cast<int>(state.range(1));
  options.noise_sigma_m = 0.05;
  const DepthFrame frame =
      testing::Render(Street(), CameraPose{Vec3(0, 0, 3), 0.1, 0}, options);
  const DetectionConfig config;
  size_t detections = 0;
  for (auto _ : state) {
    absl::StatusOr<DetectionResult> r = Detect(frame, config);
    detections = r->detections.size();
    benchmark::DoNotOptimize(r);
  }
  state.counters["detections"] = static_cast<double>(detections);
  state.counters["pixels"] = static_cast<double>(frame.depth_m.size());
}
BENCHMARK(BM_Detect)
    ->Args({160, 90})
    ->Args({320, 180})
    ->Args({640, 360})
    ->Unit(benchmark::kMicrosecond);

// One observation loop around an L-shaped building: frames every 2 m of the
// loop at 6 m standoff, an ascent of 11 frames.
ObservationSamples LoopSamples(int width_px, int height_px) {
  const testing::Prism l{{{0, 0}, {20, 0}, {20, 8}, {8, 8}, {8, 18}, {0, 18}},
                         15};
  const testing::Scene scene{{l}};
  testing::RenderOptions options;
  options.width_px = width_px;
  options.height_px = height_px;
  options.noise_sigma_m = 0.05;
  std::vector<double> yaws;
  const std::vector<Vec3> loop = testing::LoopViewpoints(l, 6, 8, 2.0, &yaws);
  ObservationSamples s;
  s.viewpoints_m = loop;
  for (size_t i = 0; i < loop.size(); ++i) {
    options.seed = i + 1;
    const std::vector<Vec3> pts = BackProject(
        testing::Render(scene, CameraPose{loop[i], yaws[i], 0}, options),
        PixelClass::kObject, 30);
    s.wall_points_m.insert(s.wall_points_m.end(), pts.begin(), pts.end());
  }
  for (double z = 8; z <= 18; z += 1) {
    Vec3 p = loop[0];
    p.z() = z;
    const std::vector<Vec3> pts =
        BackProject(testing::Render(scene, CameraPose{p, yaws[0], 0}, options),
                    PixelClass::kObject, 30);
    s.ascent_points_m.insert(s.ascent_points_m.end(), pts.begin(), pts.end());
  }
  return s;
}

void BM_AbstractLoop(benchmark::State& state) {
  const ObservationSamples s = LoopSamples(static_cast<int>(state.range(0)),
                                           static_cast<int>(state.range(1)));
  const AbstractionConfig config;
  for (auto _ : state) {
    absl::StatusOr<Abstraction> r = Abstract(s, config);
    if (!r.ok()) state.SkipWithError(std::string(r.status().message()).c_str());
    benchmark::DoNotOptimize(r);
  }
  state.counters["points"] =
      static_cast<double>(s.wall_points_m.size() + s.ascent_points_m.size());
}
BENCHMARK(BM_AbstractLoop)
    ->Args({160, 90})
    ->Args({320, 180})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace simcov::perception

BENCHMARK_MAIN();
