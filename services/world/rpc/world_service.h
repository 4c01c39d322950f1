// gRPC faces of the world: WorldDrive (agents, perception) and WorldAdmin
// (CLI, tests, dashboard), both over one MissionHost.
#ifndef SIMCOV_SERVICES_WORLD_RPC_WORLD_SERVICE_H_
#define SIMCOV_SERVICES_WORLD_RPC_WORLD_SERVICE_H_

#include <grpcpp/grpcpp.h>

#include <memory>
#include <mutex>
#include <set>
#include <vector>

#include "simcov/v1/world.grpc.pb.h"
#include "world/config.h"
#include "world/mission_host.h"

namespace simcov::world::rpc {

// Drive uses gRPC's callback API: the callback whose command completes a
// tick steps the simulation and writes every drone's next observation, with
// no thread parked per stream.
// WatchFrames likewise: after every step the frames just rendered are
// queued on every watcher's stream.
class WorldDriveImpl final : public v1::WorldDrive::WithCallbackMethod_Drive<
                                 v1::WorldDrive::WithCallbackMethod_WatchFrames<
                                     v1::WorldDrive::Service>> {
 public:
  // Registers itself as `host`'s change listener.
  explicit WorldDriveImpl(MissionHost* host);

  grpc::ServerBidiReactor<v1::DriveCommand, v1::Observation>* Drive(
      grpc::CallbackServerContext* context) override;
  grpc::ServerWriteReactor<v1::DepthFrame>* WatchFrames(
      grpc::CallbackServerContext* context,
      const v1::WatchFramesRequest* request) override;
  grpc::Status GetDepthFrame(grpc::ServerContext* context,
                             const v1::DepthFrameRequest* request,
                             v1::DepthFrame* response) override;

  // Ends every WatchFrames stream (server shutdown; Drive streams end
  // through the host's Shutdown).
  void Shutdown();

 private:
  class Stream;
  class FrameWatcher;
  using FramePtr = std::shared_ptr<const v1::DepthFrame>;
  enum class Op { kRead, kWrite, kFinish };
  // A gRPC operation to start on a stream once the lock is released.
  struct Action {
    Stream* stream;
    Op op;
    grpc::Status status;  // kFinish
  };
  using Actions = std::vector<Action>;
  static void Run(const Actions& actions);

  // The host changed: frames rendered since the last change go to the
  // watchers, and streams waiting for an observation take it.
  void OnHostChange();
  void PushFrames();

  MissionHost* host_;
  std::mutex mu_;  // the streams and their states; taken before the host's
  std::set<Stream*> streams_;
  // The watchers, and how far the frames went out: the mission generation
  // and the last tick whose frames were pushed. Taken before the host's.
  std::mutex watch_mu_;
  std::set<FrameWatcher*> watchers_;
  bool watch_shutdown_ = false;
  int64_t watch_generation_ = -1;
  int64_t watch_tick_ = -1;
};

class WorldAdminImpl final : public v1::WorldAdmin::Service {
 public:
  // `defaults` is the config a LoadScenario's zero fields fall back to.
  WorldAdminImpl(MissionHost* host, const WorldConfig& defaults)
      : host_(host), defaults_(defaults) {}

  grpc::Status LoadScenario(grpc::ServerContext* context,
                            const v1::LoadScenarioRequest* request,
                            v1::ScenarioSummary* response) override;
  grpc::Status Start(grpc::ServerContext* context,
                     const v1::StartRequest* request,
                     v1::StartResponse* response) override;
  grpc::Status Stop(grpc::ServerContext* context,
                    const v1::StopRequest* request,
                    v1::Stats* response) override;
  grpc::Status GetGroundTruth(grpc::ServerContext* context,
                              const v1::GroundTruthRequest* request,
                              v1::GroundTruth* response) override;
  grpc::Status GetCoverage(grpc::ServerContext* context,
                           const v1::CoverageRequest* request,
                           v1::Coverage* response) override;
  grpc::Status GetStats(grpc::ServerContext* context,
                        const v1::StatsRequest* request,
                        v1::Stats* response) override;
  grpc::Status GetSnapshot(grpc::ServerContext* context,
                           const v1::SnapshotRequest* request,
                           v1::StateSnapshot* response) override;
  grpc::Status WatchState(
      grpc::ServerContext* context, const v1::WatchStateRequest* request,
      grpc::ServerWriter<v1::StateSnapshot>* writer) override;
  grpc::Status GetCaptureLog(grpc::ServerContext* context,
                             const v1::CaptureLogRequest* request,
                             v1::CaptureLog* response) override;

 private:
  MissionHost* host_;
  WorldConfig defaults_;
};

}  // namespace simcov::world::rpc

#endif  // SIMCOV_SERVICES_WORLD_RPC_WORLD_SERVICE_H_
