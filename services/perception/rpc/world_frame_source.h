// FrameSource backed by the world service (WorldDrive.GetDepthFrame).
#ifndef SIMCOV_SERVICES_PERCEPTION_RPC_WORLD_FRAME_SOURCE_H_
#define SIMCOV_SERVICES_PERCEPTION_RPC_WORLD_FRAME_SOURCE_H_

#include <grpcpp/grpcpp.h>

#include <chrono>
#include <memory>

#include "services/perception/core/frame_source.h"
#include "simcov/v1/world.grpc.pb.h"

namespace simcov::perception {

class WorldFrameSource final : public FrameSource {
 public:
  // Calls on `channel` have deadline `timeout` each and are retried with
  // backoff while the world is UNAVAILABLE.
  WorldFrameSource(std::shared_ptr<grpc::Channel> channel,
                   std::chrono::milliseconds timeout);

  absl::StatusOr<DepthFrame> GetFrame(uint32_t drone_id,
                                      uint64_t tick) override;

 private:
  std::unique_ptr<v1::WorldDrive::Stub> stub_;
  std::chrono::milliseconds timeout_;
};

}  // namespace simcov::perception

#endif  // SIMCOV_SERVICES_PERCEPTION_RPC_WORLD_FRAME_SOURCE_H_
