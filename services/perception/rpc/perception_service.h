// simcov.v1.Perception over the perception core: validate, convert, call the
// core, convert back, map the status. Thread-safe. Perceive, Abstract and
// CheckCapture are stateless; Subscribe keeps the subscribers, which OnFrame
// serves from the frames a WorldFrameFeed follows (gRPC callback API: the
// feed's thread queues each result on its subscriber's stream).
#ifndef SIMCOV_SERVICES_PERCEPTION_RPC_PERCEPTION_SERVICE_H_
#define SIMCOV_SERVICES_PERCEPTION_RPC_PERCEPTION_SERVICE_H_

#include <grpcpp/grpcpp.h>

#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <thread>

#include "services/perception/core/config.h"
#include "services/perception/core/frame_source.h"
#include "simcov/v1/perception.grpc.pb.h"
#include "simcov/v1/world.pb.h"

namespace simcov::perception {

class PerceptionServiceImpl final
    : public v1::Perception::WithCallbackMethod_Subscribe<
          v1::Perception::Service> {
 public:
  // REQUIRES: config.Validate().ok(); `frames` outlives no call (shared).
  PerceptionServiceImpl(Config config, std::shared_ptr<FrameSource> frames);
  ~PerceptionServiceImpl() override;

  grpc::Status Perceive(grpc::ServerContext* context,
                        const v1::PerceiveRequest* request,
                        v1::PerceiveReply* reply) override;
  grpc::ServerWriteReactor<v1::PerceiveReply>* Subscribe(
      grpc::CallbackServerContext* context,
      const v1::SubscribeRequest* request) override;

  // The frame feed (WorldFrameFeed's callbacks). Subscribers get their first
  // message once the feed is open; when it breaks they are ended
  // (UNAVAILABLE), since frames may have been missed. OnFrame perceives a
  // frame for each subscriber of its drone: the frames of even drones on
  // the caller's thread, those of odd drones on a second one (the world
  // renders every drone's frame at the same tick, and the drones wait for
  // them), each drone's in tick order.
  void OnFeedState(bool open);
  // Called with true when the first subscriber arrives and false when the
  // last one leaves (the feed follows the world's frames only while
  // someone wants them), under the service's lock. Set before serving.
  void SetFrameDemand(std::function<void(bool)> demand) {
    demand_ = std::move(demand);
  }
  void OnFrame(v1::DepthFrame frame);
  // Ends every Subscribe stream and refuses new ones (server shutdown).
  void Shutdown();
  grpc::Status Abstract(grpc::ServerContext* context,
                        const v1::AbstractRequest* request,
                        v1::AbstractReply* reply) override;
  grpc::Status CheckCapture(grpc::ServerContext* context,
                            const v1::CheckCaptureRequest* request,
                            v1::CheckCaptureReply* reply) override;

 private:
  absl::Status DoPerceive(const v1::PerceiveRequest& request,
                          v1::PerceiveReply* reply);
  absl::Status DoAbstract(const v1::AbstractRequest& request,
                          v1::AbstractReply* reply);
  absl::Status DoCheckCapture(const v1::CheckCaptureRequest& request,
                              v1::CheckCaptureReply* reply);

  class Subscriber;
  // Perceives `frame` for its drone's subscribers and queues the results.
  void Serve(const v1::DepthFrame& frame);
  void ServeOddDrones();

  const Config config_;
  const std::shared_ptr<FrameSource> frames_;
  std::mutex mu_;  // the subscribers; taken before a subscriber's own lock
  std::multimap<uint32_t, Subscriber*> subscribers_;  // by drone id
  bool feed_open_ = false;
  bool shutting_down_ = false;
  std::function<void(bool)> demand_;
  // The frames of odd drones, for odd_thread_.
  std::mutex odd_mu_;
  std::condition_variable odd_wake_;
  std::deque<v1::DepthFrame> odd_frames_;
  bool odd_stopping_ = false;
  std::thread odd_thread_;  // last: starts once the rest is initialised
};

}  // namespace simcov::perception

#endif  // SIMCOV_SERVICES_PERCEPTION_RPC_PERCEPTION_SERVICE_H_
