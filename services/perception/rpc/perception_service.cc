#include "services/perception/rpc/perception_service.h"

#include "absl/strings/str_cat.h"
#include "services/common/status.h"
#include "services/perception/core/abstraction.h"
#include "services/perception/core/detection.h"
#include "services/perception/rpc/convert.h"

namespace simcov::perception {
namespace {

std::vector<Vec3> PointsFromProto(
    const google::protobuf::RepeatedPtrField<v1::Vec3>& in) {
  std::vector<Vec3> out;
  out.reserve(in.size());
  for (const v1::Vec3& v : in) out.push_back(FromProto(v));
  return out;
}

}  // namespace

PerceptionServiceImpl::PerceptionServiceImpl(
    Config config, std::shared_ptr<FrameSource> frames)
    : config_(std::move(config)), frames_(std::move(frames)) {}

grpc::Status PerceptionServiceImpl::Perceive(grpc::ServerContext*,
                                             const v1::PerceiveRequest* request,
                                             v1::PerceiveReply* reply) {
  return rpc::Guard("Perceive", [&] { return DoPerceive(*request, reply); });
}

grpc::Status PerceptionServiceImpl::Abstract(grpc::ServerContext*,
                                             const v1::AbstractRequest* request,
                                             v1::AbstractReply* reply) {
  return rpc::Guard("Abstract", [&] { return DoAbstract(*request, reply); });
}

absl::Status PerceptionServiceImpl::DoPerceive(
    const v1::PerceiveRequest& request, v1::PerceiveReply* reply) {
  if (request.drone_id() == 0) {
    return absl::InvalidArgumentError("drone_id must be >= 1, got 0");
  }
  if (request.max_points_per_detection() >
      static_cast<uint32_t>(config_.max_points_per_detection)) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_points_per_detection must be <= ",
                     config_.max_points_per_detection, ", got ",
                     request.max_points_per_detection()));
  }
  absl::StatusOr<DepthFrame> frame =
      frames_->GetFrame(request.drone_id(), request.tick());
  if (!frame.ok()) return frame.status();
  absl::StatusOr<DetectionResult> result =
      Detect(*frame, config_.detection,
             static_cast<int>(request.max_points_per_detection()));
  if (!result.ok()) return result.status();
  ToProto(*result, *frame, reply);
  return absl::OkStatus();
}

absl::Status PerceptionServiceImpl::DoAbstract(
    const v1::AbstractRequest& request, v1::AbstractReply* reply) {
  ObservationSamples samples;
  samples.wall_points_m = PointsFromProto(request.wall_points());
  samples.ascent_points_m = PointsFromProto(request.ascent_points());
  samples.ascent_heights_m.assign(request.ascent_heights_m().begin(),
                                  request.ascent_heights_m().end());
  samples.viewpoints_m = PointsFromProto(request.viewpoints());

  const int frame_count =
      request.loop_ticks_size() + request.ascent_ticks_size();
  if (frame_count > 0) {
    if (request.drone_id() == 0) {
      return absl::InvalidArgumentError(
          "drone_id must be >= 1 when loop_ticks or ascent_ticks are given, "
          "got 0");
    }
    if (frame_count > config_.max_frames_per_abstract) {
      return absl::InvalidArgumentError(
          absl::StrCat("loop_ticks and ascent_ticks name ", frame_count,
                       " frames, at most max_frames_per_abstract = ",
                       config_.max_frames_per_abstract));
    }
    if (!(request.max_range_m() >= 0)) {
      return absl::InvalidArgumentError(absl::StrCat(
          "max_range_m must be >= 0, got ", request.max_range_m()));
    }
    const double range_m = request.max_range_m() > 0
                               ? request.max_range_m()
                               : config_.frame_max_range_m;
    const bool take_viewpoints = samples.viewpoints_m.empty();
    auto fetch = [&](uint64_t tick, std::vector<Vec3>& into,
                     bool viewpoint) -> absl::Status {
      absl::StatusOr<DepthFrame> frame =
          frames_->GetFrame(request.drone_id(), tick);
      if (!frame.ok()) return frame.status();
      const std::vector<Vec3> points =
          BackProject(*frame, PixelClass::kObject, range_m);
      into.insert(into.end(), points.begin(), points.end());
      if (viewpoint) samples.viewpoints_m.push_back(frame->pose.position_m);
      return absl::OkStatus();
    };
    for (uint64_t tick : request.loop_ticks()) {
      if (absl::Status s = fetch(tick, samples.wall_points_m, take_viewpoints);
          !s.ok()) {
        return s;
      }
    }
    for (uint64_t tick : request.ascent_ticks()) {
      if (absl::Status s = fetch(tick, samples.ascent_points_m, false);
          !s.ok()) {
        return s;
      }
    }
  }

  absl::StatusOr<Abstraction> abstraction =
      perception::Abstract(samples, config_.abstraction);
  if (!abstraction.ok()) return abstraction.status();
  ToProto(*abstraction, config_.abstraction.simplify_tolerance_m, reply);
  return absl::OkStatus();
}

}  // namespace simcov::perception
