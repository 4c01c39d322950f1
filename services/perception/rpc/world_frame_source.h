// FrameSource backed by the world service (WorldDrive.GetDepthFrame, for
// frames and capture images), and
// the feed of every frame the world renders (WorldDrive.WatchFrames).
#ifndef SIMCOV_SERVICES_PERCEPTION_RPC_WORLD_FRAME_SOURCE_H_
#define SIMCOV_SERVICES_PERCEPTION_RPC_WORLD_FRAME_SOURCE_H_

#include <grpcpp/grpcpp.h>

#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>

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
  absl::StatusOr<DepthFrame> GetCapture(uint32_t drone_id,
                                        uint64_t tick) override;

 private:
  // GetDepthFrame(drone_id, tick, capture).
  absl::StatusOr<DepthFrame> Fetch(uint32_t drone_id, uint64_t tick,
                                   bool capture);

  std::unique_ptr<v1::WorldDrive::Stub> stub_;
  std::chrono::milliseconds timeout_;
};

// Follows the world's frames (WorldDrive.WatchFrames) on a thread of its
// own while they are wanted (SetWanted), opening the stream again while the
// world cannot be reached.
// `on_state(true)` once the stream is open (its first, empty message came:
// every frame from then on follows), `on_state(false)` when it broke;
// `on_frame` for every frame. Both run on the feed's thread.
class WorldFrameFeed {
 public:
  WorldFrameFeed(std::shared_ptr<grpc::Channel> channel,
                 std::function<void(bool)> on_state,
                 std::function<void(v1::DepthFrame)> on_frame);
  ~WorldFrameFeed();  // Stop()
  WorldFrameFeed(const WorldFrameFeed&) = delete;
  WorldFrameFeed& operator=(const WorldFrameFeed&) = delete;

  // Whether to follow the frames (initially not): the stream is opened, or
  // closed (on_state(false) follows).
  void SetWanted(bool wanted);
  // Ends the stream and joins the thread. Idempotent.
  void Stop();

 private:
  void Loop();

  std::unique_ptr<v1::WorldDrive::Stub> stub_;
  std::function<void(bool)> on_state_;
  std::function<void(v1::DepthFrame)> on_frame_;
  std::mutex mu_;
  std::condition_variable wake_;
  bool stopping_ = false;
  bool wanted_ = false;
  grpc::ClientContext* context_ = nullptr;  // of the open stream
  std::thread thread_;  // last: starts once the rest is initialised
};

}  // namespace simcov::perception

#endif  // SIMCOV_SERVICES_PERCEPTION_RPC_WORLD_FRAME_SOURCE_H_
