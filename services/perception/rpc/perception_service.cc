#include "services/perception/rpc/perception_service.h"

#include <algorithm>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "services/common/queued_writer.h"
#include "services/common/status.h"
#include "services/perception/core/abstraction.h"
#include "services/perception/core/capture_check.h"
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

// One agent's Subscribe stream, fed by OnFrame. Registered under the
// service's lock.
class PerceptionServiceImpl::Subscriber final
    : public rpc::QueuedWriter<v1::PerceiveReply> {
 public:
  Subscriber(PerceptionServiceImpl* service,
             const v1::SubscribeRequest& request)
      : service_(service),
        drone_(request.drone_id()),
        max_points_(request.max_points_per_detection()) {
    grpc::Status refused;
    bool start = false;
    if (drone_ == 0) {
      refused = grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                             "drone_id must be >= 1, got 0");
    } else if (max_points_ > static_cast<uint32_t>(
                                 service_->config_.max_points_per_detection)) {
      refused =
          grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                       absl::StrCat("max_points_per_detection must be <= ",
                                    service_->config_.max_points_per_detection,
                                    ", got ", max_points_));
    } else {
      std::lock_guard<std::mutex> lock(service_->mu_);
      if (service_->shutting_down_) {
        refused = grpc::Status(grpc::StatusCode::UNAVAILABLE,
                               "perception is shutting down");
      } else {
        // Told under the lock, so that demands reach the feed in order.
        if (service_->subscribers_.empty() && service_->demand_) {
          service_->demand_(true);
        }
        service_->subscribers_.emplace(drone_, this);
        if (service_->feed_open_) start = Confirm();
      }
    }
    if (!refused.ok()) {
      Finish(refused);
    } else if (start) {
      StartNext();
    }
  }

  // Queues the first message; true when the caller must StartNext().
  // REQUIRES the service's lock.
  bool Confirm() {
    confirmed_ = true;
    auto first = std::make_shared<v1::PerceiveReply>();
    first->set_drone_id(drone_);
    first->set_subscribed(true);
    return Queue({std::move(first)});
  }
  bool confirmed() const { return confirmed_; }
  uint32_t max_points() const { return max_points_; }

  void OnDone() override {
    {
      std::lock_guard<std::mutex> lock(service_->mu_);
      auto [begin, end] = service_->subscribers_.equal_range(drone_);
      for (auto it = begin; it != end; ++it) {
        if (it->second == this) {
          service_->subscribers_.erase(it);
          // The last one closes the feed: whoever subscribes next waits for
          // it to open again, and is not ended when this stream's end is
          // reported.
          if (service_->subscribers_.empty() && service_->demand_) {
            service_->feed_open_ = false;
            service_->demand_(false);
          }
          break;
        }
      }
    }
    delete this;
  }

 private:
  PerceptionServiceImpl* service_;
  const uint32_t drone_;
  const uint32_t max_points_;
  bool confirmed_ = false;  // under the service's lock
};

PerceptionServiceImpl::PerceptionServiceImpl(
    Config config, std::shared_ptr<FrameSource> frames)
    : config_(std::move(config)),
      frames_(std::move(frames)),
      odd_thread_([this] { ServeOddDrones(); }) {}

PerceptionServiceImpl::~PerceptionServiceImpl() {
  {
    std::lock_guard<std::mutex> lock(odd_mu_);
    odd_stopping_ = true;
  }
  odd_wake_.notify_all();
  odd_thread_.join();
}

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

grpc::Status PerceptionServiceImpl::CheckCapture(
    grpc::ServerContext*, const v1::CheckCaptureRequest* request,
    v1::CheckCaptureReply* reply) {
  return rpc::Guard("CheckCapture",
                    [&] { return DoCheckCapture(*request, reply); });
}

grpc::ServerWriteReactor<v1::PerceiveReply>* PerceptionServiceImpl::Subscribe(
    grpc::CallbackServerContext*, const v1::SubscribeRequest* request) {
  return new Subscriber(this, *request);
}

void PerceptionServiceImpl::OnFeedState(bool open) {
  std::vector<Subscriber*> start, finish;
  {
    std::lock_guard<std::mutex> lock(mu_);
    feed_open_ = open;
    for (auto& [drone, s] : subscribers_) {
      if (open && !s->confirmed()) {
        if (s->Confirm()) start.push_back(s);
      } else if (!open && s->confirmed() &&
                 s->End(grpc::Status(grpc::StatusCode::UNAVAILABLE,
                                     "perception lost the world's frames"))) {
        finish.push_back(s);
      }
    }
  }
  for (Subscriber* s : start) s->StartNext();
  for (Subscriber* s : finish) s->FinishNow();
}

void PerceptionServiceImpl::OnFrame(v1::DepthFrame proto) {
  if (proto.drone_id() % 2 == 0) {
    Serve(proto);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(odd_mu_);
    odd_frames_.push_back(std::move(proto));
  }
  odd_wake_.notify_one();
}

void PerceptionServiceImpl::ServeOddDrones() {
  std::unique_lock<std::mutex> lock(odd_mu_);
  while (true) {
    odd_wake_.wait(lock,
                   [this] { return odd_stopping_ || !odd_frames_.empty(); });
    if (odd_stopping_) return;
    const v1::DepthFrame frame = std::move(odd_frames_.front());
    odd_frames_.pop_front();
    lock.unlock();
    Serve(frame);
    lock.lock();
  }
}

void PerceptionServiceImpl::Serve(const v1::DepthFrame& proto) {
  // Who wants it, taken under the lock; perceived without it (the two
  // threads in parallel); queued under it again, on those still there.
  std::vector<std::pair<Subscriber*, uint32_t>> wanted;
  {
    std::lock_guard<std::mutex> lock(mu_);
    auto [begin, end] = subscribers_.equal_range(proto.drone_id());
    for (auto it = begin; it != end; ++it) {
      if (it->second->confirmed()) {
        wanted.emplace_back(it->second, it->second->max_points());
      }
    }
  }
  if (wanted.empty()) return;
  const absl::StatusOr<DepthFrame> frame = FrameFromProto(proto);
  std::map<uint32_t, std::shared_ptr<const v1::PerceiveReply>> by_points;
  for (const auto& [subscriber, points] : wanted) {
    std::shared_ptr<const v1::PerceiveReply>& reply = by_points[points];
    if (reply) continue;
    auto out = std::make_shared<v1::PerceiveReply>();
    absl::StatusOr<DetectionResult> result =
        frame.ok() ? Detect(*frame, config_.detection, static_cast<int>(points))
                   : absl::StatusOr<DetectionResult>(frame.status());
    if (result.ok()) {
      ToProto(*result, *frame, out.get());
    } else {
      out->set_drone_id(proto.drone_id());
      out->set_tick(proto.tick());
      out->set_error_code(static_cast<int32_t>(result.status().code()));
      out->set_error_message(std::string(result.status().message()));
    }
    reply = std::move(out);
  }
  std::vector<Subscriber*> start;
  {
    std::lock_guard<std::mutex> lock(mu_);
    auto [begin, end] = subscribers_.equal_range(proto.drone_id());
    for (const auto& [subscriber, points] : wanted) {
      const bool still_there = std::any_of(
          begin, end,
          [s = subscriber](const auto& entry) { return entry.second == s; });
      if (still_there && subscriber->Queue({by_points[points]})) {
        start.push_back(subscriber);
      }
    }
  }
  for (Subscriber* s : start) s->StartNext();
}

void PerceptionServiceImpl::Shutdown() {
  std::vector<Subscriber*> finish;
  {
    std::lock_guard<std::mutex> lock(mu_);
    shutting_down_ = true;
    for (auto& [drone, s] : subscribers_) {
      if (s->End(grpc::Status(grpc::StatusCode::UNAVAILABLE,
                              "perception is shutting down"))) {
        finish.push_back(s);
      }
    }
  }
  for (Subscriber* s : finish) s->FinishNow();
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

absl::Status PerceptionServiceImpl::DoCheckCapture(
    const v1::CheckCaptureRequest& request, v1::CheckCaptureReply* reply) {
  if (request.drone_id() == 0) {
    return absl::InvalidArgumentError("drone_id must be >= 1, got 0");
  }
  const std::vector<Vec3> partition = PointsFromProto(request.partition());
  CaptureCheckOptions options = config_.capture_check;
  if (request.depth_tolerance_m() != 0) {
    options.depth_tolerance_m = request.depth_tolerance_m();
  }
  if (request.min_fraction() != 0) {
    options.min_fraction = request.min_fraction();
  }
  std::optional<Vec3> corner_vertex;
  if (request.has_corner_vertex()) {
    corner_vertex =
        Vec3(request.corner_vertex().x(), request.corner_vertex().y(),
             request.corner_vertex().z());
  }
  // Checked before the image is fetched: a bad request is named even when
  // the image is gone.
  if (absl::Status s = ValidateCaptureCheck(partition, options); !s.ok()) {
    return s;
  }
  if (corner_vertex && !corner_vertex->allFinite()) {
    return absl::InvalidArgumentError(
        absl::StrCat("corner_vertex must be finite, got (", corner_vertex->x(),
                     ", ", corner_vertex->y(), ", ", corner_vertex->z(), ")"));
  }
  absl::StatusOr<DepthFrame> image =
      frames_->GetCapture(request.drone_id(), request.tick());
  if (!image.ok()) return image.status();
  absl::StatusOr<CaptureCheck> check =
      CheckCaptureInFrame(*image, partition, options, corner_vertex);
  if (!check.ok()) return check.status();
  ToProto(*check, reply);
  return absl::OkStatus();
}

}  // namespace simcov::perception
