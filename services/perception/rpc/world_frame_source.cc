#include "services/perception/rpc/world_frame_source.h"

#include <spdlog/spdlog.h>

#include "absl/strings/str_cat.h"
#include "services/common/client.h"
#include "services/common/status.h"
#include "services/perception/rpc/convert.h"

namespace simcov::perception {

WorldFrameSource::WorldFrameSource(std::shared_ptr<grpc::Channel> channel,
                                   std::chrono::milliseconds timeout)
    : stub_(v1::WorldDrive::NewStub(std::move(channel))), timeout_(timeout) {}

absl::StatusOr<DepthFrame> WorldFrameSource::GetFrame(uint32_t drone_id,
                                                      uint64_t tick) {
  return Fetch(drone_id, tick, false);
}

absl::StatusOr<DepthFrame> WorldFrameSource::GetCapture(uint32_t drone_id,
                                                        uint64_t tick) {
  return Fetch(drone_id, tick, true);
}

absl::StatusOr<DepthFrame> WorldFrameSource::Fetch(uint32_t drone_id,
                                                   uint64_t tick,
                                                   bool capture) {
  v1::DepthFrameRequest request;
  request.set_drone_id(drone_id);
  request.set_tick(tick);
  request.set_capture(capture);
  v1::DepthFrame reply;
  const grpc::Status status = rpc::WithRetry([&] {
    grpc::ClientContext context;
    rpc::SetDeadline(context, timeout_);
    return stub_->GetDepthFrame(&context, request, &reply);
  });
  if (!status.ok()) {
    const absl::Status s = rpc::FromGrpcStatus(status);
    return absl::Status(
        s.code(),
        absl::StrCat("world GetDepthFrame(drone ", drone_id, ", tick ", tick,
                     capture ? ", capture" : "", "): ", s.message()));
  }
  return FrameFromProto(reply);
}

WorldFrameFeed::WorldFrameFeed(std::shared_ptr<grpc::Channel> channel,
                               std::function<void(bool)> on_state,
                               std::function<void(v1::DepthFrame)> on_frame)
    : stub_(v1::WorldDrive::NewStub(std::move(channel))),
      on_state_(std::move(on_state)),
      on_frame_(std::move(on_frame)),
      thread_([this] { Loop(); }) {}

WorldFrameFeed::~WorldFrameFeed() { Stop(); }

void WorldFrameFeed::Stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopping_ = true;
    if (context_ != nullptr) context_->TryCancel();
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void WorldFrameFeed::SetWanted(bool wanted) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    wanted_ = wanted;
    if (!wanted && context_ != nullptr) context_->TryCancel();
  }
  wake_.notify_all();
}

void WorldFrameFeed::Loop() {
  while (true) {
    grpc::ClientContext context;
    {
      std::unique_lock<std::mutex> lock(mu_);
      wake_.wait(lock, [this] { return stopping_ || wanted_; });
      if (stopping_) return;
      context_ = &context;
    }
    std::unique_ptr<grpc::ClientReader<v1::DepthFrame>> reader =
        stub_->WatchFrames(&context, v1::WatchFramesRequest());
    v1::DepthFrame frame;
    bool open = false;
    while (reader->Read(&frame)) {
      if (!open) {  // the empty first message
        open = true;
        spdlog::debug("following the world's frames");
        on_state_(true);
        continue;
      }
      on_frame_(std::move(frame));  // read into again: cleared by Read
    }
    const grpc::Status status = reader->Finish();
    {
      std::lock_guard<std::mutex> lock(mu_);
      context_ = nullptr;
    }
    std::unique_lock<std::mutex> lock(mu_);
    const bool wanted = wanted_;
    lock.unlock();
    if (open) {
      if (wanted) {
        spdlog::warn("the world's frame stream ended: {}",
                     status.error_message());
      }
      on_state_(false);
    }
    if (!wanted) continue;
    lock.lock();  // the world cannot be reached: again in a moment
    wake_.wait_for(lock, std::chrono::milliseconds(100),
                   [this] { return stopping_; });
  }
}

}  // namespace simcov::perception
