// Latency of the perception service over gRPC with a real world service:
// Perceive (perception fetches the frame from the world, detects, replies)
// at the world's default frame size, and Abstract for one observation loop.
// Prints p50 / p90 / p99 per call as counters (microseconds).
#include <benchmark/benchmark.h>
#include <grpcpp/grpcpp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>

#include "services/common/client.h"
#include "services/common/supervisor.h"
#include "services/perception/core/testing/synthetic_scene.h"
#include "services/perception/rpc/convert.h"
#include "simcov/v1/perception.grpc.pb.h"
#include "simcov/v1/world.grpc.pb.h"

namespace simcov::perception {
namespace {

struct Services {
  rpc::Supervisor supervisor;
  std::unique_ptr<v1::Perception::Stub> perception;
  std::unique_ptr<v1::WorldAdmin::Stub> admin;
  std::unique_ptr<v1::WorldDrive::Stub> drive;
  grpc::ClientContext drive_context;
  std::unique_ptr<grpc::ClientReaderWriter<v1::DriveCommand, v1::Observation>>
      stream;
  uint64_t frame_tick = 0;
  std::string error;
};

// Starts world + perception, loads scenario A with one drone facing block-1
// and holds the mission at the first tick with a depth frame.
Services* Setup() {
  auto* s = new Services;
  rpc::ChildSpec world;
  world.name = "world";
  world.binary = "simcov-world";
  world.args = {"--log-level", "warn"};
  absl::StatusOr<std::string> world_address = s->supervisor.Start(world);
  if (!world_address.ok()) {
    s->error = std::string(world_address.status().message());
    return s;
  }
  rpc::ChildSpec perception;
  perception.name = "perception";
  perception.binary = "simcov-perception";
  perception.args = {"--log-level", "warn", "--world", *world_address};
  absl::StatusOr<std::string> address = s->supervisor.Start(perception);
  if (!address.ok()) {
    s->error = std::string(address.status().message());
    return s;
  }
  auto channel = rpc::MakeChannel(*world_address);
  s->admin = v1::WorldAdmin::NewStub(channel);
  s->drive = v1::WorldDrive::NewStub(channel);
  s->perception = v1::Perception::NewStub(rpc::MakeChannel(*address));

  v1::LoadScenarioRequest load;
  load.set_path(std::string(SIMCOV_SOURCE_DIR) + "/scenarios/a.yaml");
  load.set_drone_count(1);
  load.set_seed(1);
  {
    grpc::ClientContext context;
    v1::ScenarioSummary summary;
    grpc::Status st = s->admin->LoadScenario(&context, load, &summary);
    if (!st.ok()) {
      s->error = st.error_message();
      return s;
    }
  }
  s->stream = s->drive->Drive(&s->drive_context);
  v1::DriveCommand join;
  join.set_drone_id(1);
  s->stream->Write(join);
  {
    grpc::ClientContext context;
    v1::StartResponse started;
    v1::StartRequest start;
    start.set_k(1);  // the one scripted drone
    s->admin->Start(&context, start, &started);
  }
  // Turn towards block-1 at (60, -40) and wait for a frame.
  v1::Observation obs;
  while (s->stream->Read(&obs)) {
    v1::DriveCommand command;
    command.set_drone_id(1);
    command.set_tick(obs.tick());
    v1::GoToSetpoint* go = command.mutable_go_to();
    *go->mutable_position() = obs.state().position();
    go->set_yaw(std::atan2(-40.0, 60.0));
    if (obs.frame_ready() &&
        std::abs(obs.state().yaw() - std::atan2(-40.0, 60.0)) < 0.01) {
      s->frame_tick = obs.tick();
      return s;  // the world waits for this tick's command
    }
    s->stream->Write(command);
  }
  s->error = "the drive stream ended before a frame was rendered";
  return s;
}

Services& Get() {
  static Services* services = Setup();
  return *services;
}

void Percentiles(benchmark::State& state, std::vector<double>& us) {
  if (us.empty()) return;
  std::sort(us.begin(), us.end());
  auto at = [&](double q) {
    return us[static_cast<size_t>(q * (us.size() - 1))];
  };
  state.counters["p50_us"] = at(0.5);
  state.counters["p90_us"] = at(0.9);
  state.counters["p99_us"] = at(0.99);
}

void BM_PerceiveWithWorldRoundTrip(benchmark::State& state) {
  Services& s = Get();
  if (!s.error.empty()) {
    state.SkipWithError(s.error.c_str());
    return;
  }
  v1::PerceiveRequest request;
  request.set_drone_id(1);
  request.set_tick(s.frame_tick);
  request.set_max_points_per_detection(static_cast<uint32_t>(state.range(0)));
  std::vector<double> us;
  size_t detections = 0;
  uint32_t pixels = 0;
  for (auto _ : state) {
    v1::PerceiveReply reply;
    grpc::ClientContext context;
    const auto t0 = std::chrono::steady_clock::now();
    const grpc::Status st = s.perception->Perceive(&context, request, &reply);
    const auto t1 = std::chrono::steady_clock::now();
    if (!st.ok()) {
      state.SkipWithError(st.error_message().c_str());
      return;
    }
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    detections = reply.detections_size();
    pixels = reply.width() * reply.height();
  }
  Percentiles(state, us);
  state.counters["detections"] = static_cast<double>(detections);
  state.counters["pixels"] = pixels;
}
BENCHMARK(BM_PerceiveWithWorldRoundTrip)
    ->Arg(0)
    ->Arg(2000)
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();

// One loop around an L-shaped building as an agent gathers it through
// Perceive: frames every 2 m at 6 m standoff and an ascent of 11 frames, at
// most kPointsPerFrame points of each (evenly spread), sent over gRPC.
constexpr size_t kPointsPerFrame = 2000;

void AddPoints(const std::vector<Vec3>& points,
               google::protobuf::RepeatedPtrField<v1::Vec3>* out) {
  const size_t count = std::min(points.size(), kPointsPerFrame);
  for (size_t k = 0; k < count; ++k) {
    ToProto(points[k * points.size() / count], out->Add());
  }
}

void BM_AbstractOneLoop(benchmark::State& state) {
  Services& s = Get();
  if (!s.error.empty()) {
    state.SkipWithError(s.error.c_str());
    return;
  }
  const testing::Prism l{{{0, 0}, {20, 0}, {20, 8}, {8, 8}, {8, 18}, {0, 18}},
                         15};
  const testing::Scene scene{{l}};
  testing::RenderOptions options;
  options.noise_sigma_m = 0.05;
  std::vector<double> yaws;
  const std::vector<Vec3> loop = testing::LoopViewpoints(l, 6, 8, 2.0, &yaws);
  v1::AbstractRequest request;
  for (size_t i = 0; i < loop.size(); ++i) {
    options.seed = i + 1;
    AddPoints(BackProject(testing::Render(
                              scene, CameraPose{loop[i], yaws[i], 0}, options),
                          PixelClass::kObject, 30),
              request.mutable_wall_points());
    ToProto(loop[i], request.add_viewpoints());
  }
  for (double z = 8; z <= 18; z += 1) {
    Vec3 p = loop[0];
    p.z() = z;
    AddPoints(
        BackProject(testing::Render(scene, CameraPose{p, yaws[0], 0}, options),
                    PixelClass::kObject, 30),
        request.mutable_ascent_points());
  }
  std::vector<double> us;
  for (auto _ : state) {
    v1::AbstractReply reply;
    grpc::ClientContext context;
    const auto t0 = std::chrono::steady_clock::now();
    const grpc::Status st = s.perception->Abstract(&context, request, &reply);
    const auto t1 = std::chrono::steady_clock::now();
    if (!st.ok()) {
      state.SkipWithError(st.error_message().c_str());
      return;
    }
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  Percentiles(state, us);
  state.counters["points"] =
      request.wall_points_size() + request.ascent_points_size();
  state.counters["request_MB"] = request.ByteSizeLong() / 1e6;
}
BENCHMARK(BM_AbstractOneLoop)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace simcov::perception

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  simcov::perception::Services& s = simcov::perception::Get();
  if (s.stream) s.drive_context.TryCancel();
  s.supervisor.StopAll();
  benchmark::Shutdown();
  return 0;
}
