// Cost of the world's hot paths in scenario B: rays per second, one depth
// frame at the default resolution, and lockstep ticks per second with 8 and
// 64 scripted drones, with and without depth frames; and the scoring of one
// capture group on the true surfaces.
#include <benchmark/benchmark.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdlib>
#include <random>

#include "absl/strings/str_format.h"
#include "world/capture.h"
#include "world/depth_camera.h"
#include "world/ray_caster.h"
#include "world/scenario.h"
#include "world/simulation.h"

namespace simcov::world {
namespace {

const ScenarioSpec& ScenarioB() {
  static const ScenarioSpec spec = [] {
    absl::StatusOr<ScenarioSpec> s =
        LoadScenarioFile(std::string(SIMCOV_SOURCE_DIR) + "/scenarios/b.yaml");
    if (!s.ok()) std::abort();
    return *s;
  }();
  return spec;
}

// Camera poses spread over the area, level, at 10 m.
std::vector<CameraPose> Poses(int n) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> xy(-100, 100), yaw(-M_PI, M_PI);
  std::vector<CameraPose> out;
  while (static_cast<int>(out.size()) < n) {
    const geo::Vec2 p(xy(rng), xy(rng));
    bool inside = false;
    for (const ObjectSpec& o : ScenarioB().objects) {
      inside |= geo::PointInPolygon(o.footprint, p) ||
                geo::DistanceToBoundary(o.footprint, p) < 5;
    }
    if (!inside) out.push_back({{p.x(), p.y(), 10}, yaw(rng), 0});
  }
  return out;
}

void BM_RayCast(benchmark::State& state) {
  SceneModel scene(ScenarioB());
  RayCaster caster(&scene);
  const std::vector<CameraPose> poses = Poses(64);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> d(-1, 1);
  std::vector<geo::Vec3> dirs(1024);
  for (geo::Vec3& v : dirs)
    v = geo::Vec3(d(rng), d(rng), 0.4 * d(rng)).normalized();
  size_t i = 0;
  for (auto _ : state) {
    const CameraPose& p = poses[i % poses.size()];
    benchmark::DoNotOptimize(
        caster.Cast(p.position, dirs[i % dirs.size()], 120));
    ++i;
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel("rays (items/s), scenario B, single cast over all pieces");
}
BENCHMARK(BM_RayCast);

void BM_DepthFrame(benchmark::State& state) {
  SceneModel scene(ScenarioB());
  RayCaster caster(&scene);
  WorldConfig config;  // 160 x 90 rays
  DepthCamera camera(&caster, config);
  const std::vector<CameraPose> poses = Poses(64);
  DepthFrame frame;
  size_t i = 0;
  for (auto _ : state) {
    camera.Render(poses[i % poses.size()], {}, i, &frame);
    ++i;
    benchmark::DoNotOptimize(frame.depth_m.data());
  }
  state.SetItemsProcessed(state.iterations() * config.frame_width *
                          config.frame_height);
  state.SetLabel("one 160 x 90 frame per iteration; items/s = rays/s");
}
BENCHMARK(BM_DepthFrame)->Unit(benchmark::kMicrosecond);

// Ticks of a whole world with m scripted drones circling around the area.
void BM_Ticks(benchmark::State& state) {
  const int m = static_cast<int>(state.range(0));
  const bool frames = state.range(1) != 0;
  WorldConfig config;
  if (!frames) config.camera_rate_hz = 1e-9;  // only the frame at tick 0
  config.max_sim_time_s = 1e9;
  config.spawn_spacing_m = 4;
  auto sim = *Simulation::Create(ScenarioB(), m, 1, config);
  std::map<int, DroneCommand> commands;
  for (auto _ : state) {
    const double t = sim->sim_time_s();
    for (int id = 1; id <= m; ++id) {
      const double a = 0.1 * t + id;
      commands[id] = DroneCommand{
          sim->tick(),
          Setpoint::Velocity({4 * std::cos(a), 4 * std::sin(a),
                              sim->drone(id).position_m.z() < 12 ? 1.0 : 0.0},
                             0.3),
          std::nullopt};
    }
    sim->Step(commands);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["x_realtime"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * config.tick_s,
      benchmark::Counter::kIsRate);
  state.SetLabel(frames ? "with 2 Hz 160x90 frames" : "without frames");
}
BENCHMARK(BM_Ticks)
    ->Args({8, 1})
    ->Args({8, 0})
    ->Args({64, 1})
    ->Args({64, 0})
    ->ArgNames({"drones", "frames"})
    ->Unit(benchmark::kMicrosecond);

// Scoring one k = 2 group on a wall at distance d, partitions sized as the
// constellation service plans them (L_P = d tan 30 deg, H_P = h d /
// (1.5 f)): every sample's lead ray, the other camera's view of each true
// point, and the two 96 x 54 overlap grids.
void BM_CaptureGroup(benchmark::State& state) {
  const double d = static_cast<double>(state.range(0));
  ScenarioSpec spec;
  spec.source = "bench";
  ObjectSpec box;
  box.id = "box";
  box.footprint = geo::BoxFootprint({30, 0}, {10, 120}, 0);
  box.height_m = 60;
  spec.objects.push_back(box);
  SceneModel scene(spec);
  RayCaster caster(&scene);
  WorldConfig config;
  CoverageMap coverage(scene, config.cell_size_m);
  CaptureValidator validator(&caster, &coverage, config);
  const double lp = d * std::tan(M_PI / 6), hp = 1080 * d / (1.5 * 1662.8);
  CaptureRequest r;
  r.group_id = "g";
  r.k = 2;
  r.delta_px_per_m = 1662.8 / d;
  const double z = 30;
  r.partition = {
      geo::Vec3(25, lp / 2, z - hp / 2), geo::Vec3(25, -lp / 2, z - hp / 2),
      geo::Vec3(25, -lp / 2, z + hp / 2), geo::Vec3(25, lp / 2, z + hp / 2)};
  const double b = 0.4 * lp;
  const std::vector<CaptureMember> members = {
      {1, CameraPose{{25 - d, -b / 2, z}, 0, 0}, r},
      {2, CameraPose{{25 - d, b / 2, z}, 0, 0}, r}};
  const std::vector<Sphere> bodies = {{members[0].pose.position, 0.5, 1},
                                      {members[1].pose.position, 0.5, 2}};
  int64_t tick = 0;
  for (auto _ : state) {
    const GroupResult g = validator.Evaluate(members, 2, bodies, ++tick);
    if (g.outcome != CaptureOutcome::kValid) {
      state.SkipWithError(g.reason.c_str());
      break;
    }
    benchmark::DoNotOptimize(g.covered_m2);
  }
  state.SetLabel(
      absl::StrFormat("k = 2 at %.0f m, %.0f x %.0f m partition", d, lp, hp));
}
BENCHMARK(BM_CaptureGroup)->Arg(10)->Arg(40)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace simcov::world

// The scripted drones touch each other and the buildings; the world's log
// line for each contact would drown the figures.
int main(int argc, char** argv) {
  spdlog::set_level(spdlog::level::warn);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
