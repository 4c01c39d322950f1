#include "services/perception/rpc/world_frame_source.h"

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
  v1::DepthFrameRequest request;
  request.set_drone_id(drone_id);
  request.set_tick(tick);
  v1::DepthFrame reply;
  const grpc::Status status = rpc::WithRetry([&] {
    grpc::ClientContext context;
    rpc::SetDeadline(context, timeout_);
    return stub_->GetDepthFrame(&context, request, &reply);
  });
  if (!status.ok()) {
    const absl::Status s = rpc::FromGrpcStatus(status);
    return absl::Status(s.code(),
                        absl::StrCat("world GetDepthFrame(drone ", drone_id,
                                     ", tick ", tick, "): ", s.message()));
  }
  return FrameFromProto(reply);
}

}  // namespace simcov::perception
