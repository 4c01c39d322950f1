#include "agents/rpc/runner.h"

#include <grpcpp/grpcpp.h>
#include <spdlog/spdlog.h>

#include <Eigen/Geometry>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <fstream>
#include <functional>
#include <future>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <thread>
#include <type_traits>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "agents/core/agent.h"
#include "agents/core/plan_refinement.h"
#include "agents/rpc/call_worker.h"
#include "agents/rpc/convert.h"
#include "agents/rpc/perception_subscription.h"
#include "services/common/client.h"
#include "services/common/status.h"
#include "simcov/v1/broker.grpc.pb.h"
#include "simcov/v1/constellation.grpc.pb.h"
#include "simcov/v1/perception.grpc.pb.h"
#include "simcov/v1/world.grpc.pb.h"

namespace simcov::agent {
namespace {

using Clock = std::chrono::milliseconds;

// Object points per detection kept for the surface abstraction: enough for
// the outline between frames taken 1 m apart, few enough for the messages.
constexpr uint32_t kPointsPerDetection = 64;

// Viewpoints of one group are planned this much farther apart than the
// drones' minimum separation: the drones' avoidance keeps them the
// separation plus kClearanceMarginM apart, and holds them there.
constexpr double kViewpointSeparationMarginM = 2 * kClearanceMarginM;

// Neighbouring images are planned to overlap this much (Eq. 3 asks for
// half): the world measures the overlap of the real image footprints, which
// with unequal distances (k = 3), holding errors and the 4 m baselines the
// drones' clearance asks for comes out several percent under the planner's
// along-wall figure (scenario B, AD k = 3 m = 6: 40-49 % achieved at 0.55
// planned).
constexpr double kPlannedOverlap = 0.6;

double WrapAngle(double a) {
  a = std::fmod(a + M_PI, 2 * M_PI);
  if (a < 0) a += 2 * M_PI;
  return a - M_PI;
}

// A service result the agent receives at `due_tick` (it blocks then if the
// call has not finished yet).
template <class T>
struct Pending {
  int64_t due_tick = 0;
  std::future<T> result;
};

// What the run records for the report.
struct Timeline {
  struct Interval {
    Role role;
    double start_s, end_s;
  };
  std::vector<Interval> intervals;
  Role role = Role::kExplore;
  double role_since_s = 0;
  struct ObjectEvent {
    ObjectId object_id = 0;
    geo::Vec2 center_m = geo::Vec2::Zero();
    double detected_at_s = -1;
    double ready_at_s = -1;
    double delta_px_per_m = 0;
    int partitions = 0;
  };
  std::map<ObjectId, ObjectEvent> objects;
};

class Runner {
 public:
  explicit Runner(const RunnerOptions& options)
      : options_(options),
        world_(
            v1::WorldDrive::NewStub(rpc::MakeChannel(options.world_address))),
        broker_(v1::Broker::NewStub(rpc::MakeChannel(options.broker_address))),
        perception_(v1::Perception::NewStub(
            rpc::MakeChannel(options.perception_address))),
        constellation_(v1::Constellation::NewStub(
            rpc::MakeChannel(options.constellation_address))) {}

  absl::Status Run();

 private:
  absl::Status OpenStreams();
  void Dispatch(const TickOutput& out, int64_t tick);
  void Record(const TickOutput& out, const TickInput& in);
  // Debug log of the protocol steps that change who holds what.
  void LogProtocol(const Envelope& e) const;
  v1::DriveCommand Command(const TickOutput& out, uint64_t tick,
                           const v1::Observation& obs) const;
  absl::Status Leave(int64_t tick, const geo::Vec3& position);
  void WriteReport(double end_s, const std::string& end_reason);

  PerceptionResult CallPerceive(int64_t tick);
  // The subscription's result of the frame at `tick`; Perceive when the
  // subscription is lost (from then on for every frame).
  PerceptionResult TakePerceived(int64_t tick);
  PerceptionResult FromReply(const v1::PerceiveReply& reply,
                             int64_t tick) const;
  AbstractResult CallAbstract(const AbstractRequest& request);
  CaptureCheckResult CallCheckCapture(const CaptureCheckRequest& request);
  ComputeResult CallCompute(const ComputeRequest& request);

  RunnerOptions options_;
  std::unique_ptr<v1::WorldDrive::Stub> world_;
  std::unique_ptr<v1::Broker::Stub> broker_;
  std::unique_ptr<v1::Perception::Stub> perception_;
  std::unique_ptr<v1::Constellation::Stub> constellation_;
  grpc::ClientContext drive_context_, broker_context_;
  std::unique_ptr<grpc::ClientReaderWriter<v1::DriveCommand, v1::Observation>>
      drive_;
  std::unique_ptr<grpc::ClientReaderWriter<v1::Up, v1::Down>> peers_;

  std::unique_ptr<Agent> agent_;
  double tick_s_ = 0.05;
  uint64_t seq_ = 0;
  std::vector<Envelope> inbox_;
  std::vector<Pending<PerceptionResult>> perceptions_;
  std::vector<Pending<AbstractResult>> abstracts_;
  std::vector<Pending<ComputeResult>> computes_;
  std::vector<Pending<CaptureCheckResult>> capture_checks_;
  std::map<RequestId, ObjectId> compute_objects_;
  std::set<RequestId> partial_computes_;  // plans of some walls only
  Timeline timeline_;
  int64_t envelopes_rejected_ = 0;
  nav::NavStatus nav_status_ = nav::NavStatus::kIdle;  // logged on change
  // Declared after the stubs, so they are destroyed (their threads joined)
  // first.
  CallWorker perceive_worker_;
  std::unique_ptr<Subscription> subscription_;
};

absl::Status Runner::OpenStreams() {
  // Before joining the world: every frame from the first on is covered.
  subscription_ =
      Subscription::Open(perception_.get(), options_.config.id,
                         kPointsPerDetection, Clock(options_.rpc_timeout_ms));
  drive_ = world_->Drive(&drive_context_);
  v1::DriveCommand join;
  join.set_drone_id(options_.config.id);
  if (!drive_->Write(join)) {
    return rpc::FromGrpcStatus(drive_->Finish());
  }
  peers_ = broker_->Connect(&broker_context_);
  return absl::OkStatus();
}

PerceptionResult Runner::CallPerceive(int64_t tick) {
  PerceptionResult out;
  out.tick = tick;
  out.free_distance_ahead_m = std::numeric_limits<double>::infinity();
  v1::PerceiveRequest request;
  request.set_drone_id(options_.config.id);
  request.set_tick(tick);
  request.set_max_points_per_detection(kPointsPerDetection);
  v1::PerceiveReply reply;
  grpc::Status status = rpc::WithRetry([&] {
    grpc::ClientContext context;
    rpc::SetDeadline(context, Clock(options_.rpc_timeout_ms));
    return perception_->Perceive(&context, request, &reply);
  });
  if (!status.ok()) {
    spdlog::warn("drone {}: Perceive(tick {}) failed: {}", options_.config.id,
                 tick, status.error_message());
    return out;
  }
  return FromReply(reply, tick);
}

PerceptionResult Runner::TakePerceived(int64_t tick) {
  std::optional<v1::PerceiveReply> reply =
      subscription_ ? subscription_->Take(static_cast<uint64_t>(tick))
                    : std::nullopt;
  if (!reply) {
    if (subscription_ && subscription_->ended()) {
      spdlog::warn(
          "drone {}: the subscription to its frames ended at tick {}; asking "
          "Perceive for each frame",
          options_.config.id, tick);
      subscription_.reset();
    }
    return CallPerceive(tick);
  }
  if (reply->error_code() != 0) {
    spdlog::warn("drone {}: perceiving the frame of tick {} failed: {}",
                 options_.config.id, tick, reply->error_message());
    PerceptionResult out;
    out.tick = tick;
    out.free_distance_ahead_m = std::numeric_limits<double>::infinity();
    return out;
  }
  return FromReply(*reply, tick);
}

PerceptionResult Runner::FromReply(const v1::PerceiveReply& reply,
                                   int64_t tick) const {
  PerceptionResult out;
  out.tick = tick;
  out.free_distance_ahead_m = std::numeric_limits<double>::infinity();
  out.camera_position_m = FromProto(reply.camera_pose().position());
  out.camera_yaw_rad = reply.camera_pose().yaw();
  out.camera_pitch_rad = reply.camera_pose().pitch();
  out.free_distance_ahead_m = reply.free_distance_ahead_m();
  if (reply.has_map_points()) {
    absl::StatusOr<nav::MapFrame> frame = FromProto(reply.map_points(), tick);
    if (frame.ok()) {
      out.map_frame = *std::move(frame);
    } else {
      spdlog::warn("drone {}: frame of tick {} without map points: {}",
                   options_.config.id, tick, frame.status().ToString());
    }
  }
  for (const v1::Detection& d : reply.detections()) {
    if (d.detection_class() == v1::DETECTION_CLASS_DRONE) continue;
    Detection det;
    det.cls = d.detection_class() == v1::DETECTION_CLASS_OBJECT
                  ? DetectionClass::kObject
                  : DetectionClass::kObstacle;
    det.distance_m = d.min_distance_m();
    det.bearing_rad = d.bearing();
    det.face_position_m = FromProto(d.face_position());
    det.pixel_count = static_cast<int>(d.pixel_count());
    for (const v1::Vec3& q : d.points()) det.points_m.push_back(FromProto(q));
    out.detections.push_back(det);
  }
  return out;
}

AbstractResult Runner::CallAbstract(const AbstractRequest& request) {
  AbstractResult out;
  out.request_id = request.request_id;
  v1::AbstractRequest proto;
  proto.set_drone_id(options_.config.id);
  for (const DepthSample& s : request.samples) {
    *proto.add_wall_points() = ToProto(s.surface_point_m);
    // The loop, in flight order, without repeated positions.
    if (proto.viewpoints_size() == 0 ||
        (FromProto(proto.viewpoints(proto.viewpoints_size() - 1)) -
         s.camera_position_m)
                .norm() > 0.5) {
      *proto.add_viewpoints() = ToProto(s.camera_position_m);
    }
  }
  v1::AbstractReply reply;
  grpc::Status status = rpc::WithRetry([&] {
    grpc::ClientContext context;
    rpc::SetDeadline(context, Clock(options_.rpc_timeout_ms));
    return perception_->Abstract(&context, proto, &reply);
  });
  if (!status.ok()) {
    spdlog::warn("drone {}: Abstract failed: {}", options_.config.id,
                 status.error_message());
    out.rejected = status.error_code() == grpc::StatusCode::INVALID_ARGUMENT;
    return out;
  }
  out.ok = true;
  out.model = FromProto(reply.model());
  if (spdlog::should_log(spdlog::level::debug)) {
    std::string outline;
    for (const geo::Vec2& p : out.model.footprint) {
      absl::StrAppend(&outline, " (", p.x(), ", ", p.y(), ")");
    }
    spdlog::debug("drone {}: object {} abstracted: height {} m, footprint{}",
                  options_.config.id, request.object_id, out.model.height_m,
                  outline);
  }
  return out;
}

CaptureCheckResult Runner::CallCheckCapture(
    const CaptureCheckRequest& request) {
  CaptureCheckResult out;
  out.request_id = request.request_id;
  out.group_id = request.group_id;
  v1::CheckCaptureRequest proto;
  proto.set_drone_id(options_.config.id);
  proto.set_tick(static_cast<uint64_t>(request.tick));
  for (const geo::Vec3& c : request.corners_m) {
    *proto.add_partition() = ToProto(c);
  }
  if (request.corner_vertex_m) {
    *proto.mutable_corner_vertex() = ToProto(*request.corner_vertex_m);
  }
  v1::CheckCaptureReply reply;
  grpc::Status status = rpc::WithRetry([&] {
    grpc::ClientContext context;
    rpc::SetDeadline(context, Clock(options_.rpc_timeout_ms));
    return perception_->CheckCapture(&context, proto, &reply);
  });
  if (!status.ok()) {
    spdlog::warn("drone {}: CheckCapture(tick {}) failed: {}",
                 options_.config.id, request.tick, status.error_message());
    return out;  // not ok: the capture counts as failed
  }
  out.ok = reply.ok();
  out.matched_fraction = reply.matched_fraction();
  spdlog::debug(
      "drone {}: own check of capture group {} at tick {}: {} ({:.2f} in "
      "image, {:.2f} matched, depth error {:.2f} m)",
      options_.config.id, request.group_id, request.tick,
      reply.ok() ? "ok" : "failed", reply.in_image_fraction(),
      reply.matched_fraction(), reply.median_depth_error_m());
  return out;
}

ComputeResult Runner::CallCompute(const ComputeRequest& request) {
  ComputeResult out;
  out.request_id = request.request_id;
  v1::ComputeRequest proto;
  proto.set_object_id(absl::StrCat(request.object_id));
  *proto.mutable_object() = ToProto(request.model);
  proto.set_k(request.k);
  proto.set_parallel_teams(request.parallel_teams);
  proto.set_drone_separation_m(options_.config.min_separation_m +
                               kViewpointSeparationMarginM);
  // Viewpoints keep the navigator's clearance from every surface, and a
  // map column more: the map measures to a column's whole square.
  proto.set_safe_distance_m(options_.config.min_separation_m +
                            kClearanceMarginM +
                            NavigatorOptionsFor(options_.config).map.cell_m);
  proto.set_min_overlap_fraction(kPlannedOverlap);
  for (int w : request.wall_indices) {
    proto.add_wall_indices(static_cast<uint32_t>(w));
  }
  if (request.fixed_delta_px_per_m > 0) {
    proto.set_delta_mode(v1::DELTA_MODE_FIXED);
    proto.set_delta_px_per_m(request.fixed_delta_px_per_m);
  }
  proto.set_seed(options_.constellation_seed * 1000003u +
                 static_cast<uint64_t>(request.request_id));
  if (options_.constellation_budget_generations > 0) {
    proto.mutable_budget()->set_generations(
        options_.constellation_budget_generations);
  }
  v1::Surroundings* around = proto.mutable_surroundings();
  around->set_has_bounds(true);
  *around->mutable_bounds_min() = ToProto(options_.config.area_min_m);
  *around->mutable_bounds_max() = ToProto(options_.config.area_max_m);
  for (const geo::ObjectModel& other : request.others) {
    v1::KnownObstacle* o = around->add_others();
    for (const geo::Vec2& p : other.footprint) *o->add_footprint() = ToProto(p);
    o->set_height(other.height_m);
  }
  auto call = [&](const v1::ComputeRequest& q, v1::ComputeReply& r) {
    return rpc::WithRetry([&] {
      grpc::ClientContext context;
      rpc::SetDeadline(context, Clock(options_.rpc_timeout_ms));
      return constellation_->Compute(&context, q, &r);
    });
  };
  v1::ComputeReply reply;
  if (grpc::Status status = call(proto, reply); !status.ok()) {
    spdlog::warn("drone {}: Compute failed: {}", options_.config.id,
                 status.error_message());
    return out;
  }
  // Walls that do not fit are planned again closer (agents/core's
  // PlanRefinement decides which, and what is kept).
  auto planned = [](const v1::ComputeReply& r) {
    std::vector<PlannedPart> parts;
    for (const v1::Partition& p : r.partitions()) {
      parts.push_back({static_cast<int>(p.surface()),
                       p.status() == v1::PARTITION_STATUS_FEASIBLE});
    }
    return parts;
  };
  PlanRefinement refinement(planned(reply), reply.delta_px_per_m(),
                            reply.delta_max_px_per_m());
  std::vector<v1::ComputeReply> replies;
  replies.push_back(reply);
  while (std::optional<PlanRefinement::Raise> raise = refinement.Next()) {
    v1::ComputeRequest closer = proto;
    closer.set_delta_mode(v1::DELTA_MODE_FIXED);
    closer.set_delta_px_per_m(raise->delta_px_per_m);
    closer.clear_wall_indices();
    for (int w : raise->walls)
      closer.add_wall_indices(static_cast<uint32_t>(w));
    v1::ComputeReply again;
    if (!call(closer, again).ok()) {
      refinement.Fail();  // keep what we have
      break;
    }
    refinement.Take(planned(again));
    replies.push_back(std::move(again));
  }
  std::vector<v1::Partition> parts;
  for (const PlanRefinement::Source& k : refinement.Kept()) {
    parts.push_back(replies[k.reply].partitions(k.index));
  }
  reply.clear_partitions();
  for (v1::Partition& p : parts) *reply.add_partitions() = std::move(p);
  out.ok = true;
  out.plan.delta_px_per_m = reply.delta_px_per_m();
  out.plan.k = request.k;
  out.plan.parallel_teams = std::max(1, request.parallel_teams);
  int next_id = 0;
  for (const v1::Partition& p : reply.partitions()) {
    if (p.status() != v1::PARTITION_STATUS_FEASIBLE || p.corners_size() != 4 ||
        p.viewpoints_size() != static_cast<int>(request.k)) {
      continue;
    }
    Partition part;
    part.id = next_id++;
    part.surface_index = static_cast<int>(p.surface());
    part.kind = FromProto(p.kind());
    for (int i = 0; i < 4; ++i) part.corners_m[i] = FromProto(p.corners(i));
    // A corner partition stands for the two walls between the chord's
    // side edges and the corner (the world scores it so).
    if (part.kind == PartitionKind::kCorner && p.has_corner_vertex()) {
      part.corner_vertex_m = FromProto(p.corner_vertex());
    }
    for (const v1::Viewpoint& v : p.viewpoints()) {
      part.viewpoints.push_back(Viewpoint{FromProto(v.pose().position()),
                                          v.pose().yaw(), v.pose().pitch()});
    }
    out.plan.partitions.push_back(std::move(part));
  }
  if (spdlog::should_log(spdlog::level::debug)) {
    spdlog::debug(
        "drone {}: object {} planned: delta {} px/m, {} of {} "
        "partitions feasible",
        options_.config.id, request.object_id, out.plan.delta_px_per_m,
        out.plan.partitions.size(), reply.partitions_size());
    for (const v1::Partition& p : reply.partitions()) {
      std::string text = absl::StrCat(p.id(), " kind ", p.kind(), " status ",
                                      p.status(), " ", p.reason(), " corners");
      for (const v1::Vec3& c : p.corners()) {
        absl::StrAppend(&text, " (", c.x(), ", ", c.y(), ", ", c.z(), ")");
      }
      absl::StrAppend(&text, " views");
      for (const v1::Viewpoint& v : p.viewpoints()) {
        absl::StrAppend(&text, " (", v.pose().position().x(), ", ",
                        v.pose().position().y(), ", ", v.pose().position().z(),
                        " yaw ", v.pose().yaw(), " pitch ", v.pose().pitch(),
                        ")");
      }
      spdlog::debug("drone {}:   partition {}", options_.config.id, text);
    }
  }
  return out;
}

void Runner::LogProtocol(const Envelope& e) const {
  const DroneId id = options_.config.id;
  const double t = e.sent_tick * tick_s_;
  if (const auto* d = std::get_if<Decision>(&e.payload)) {
    for (const TeamAssignment& team : d->teams) {
      spdlog::debug(
          "drone {} t={:.1f}: decision of auction {} (object {}): team {} "
          "[{}] takes {} constellations",
          id, t, d->auction_id, d->object_id, team.team_id,
          absl::StrJoin(team.members, " "), team.partitions.size());
    }
  } else if (const auto* c = std::get_if<CaptureAt>(&e.payload)) {
    if (c->skip) {
      spdlog::debug("drone {} t={:.1f}: team {} gives constellation {} up", id,
                    t, c->team_id, c->item_index);
    }
  } else if (const auto* r = std::get_if<Ready>(&e.payload)) {
    if (r->blocked) {
      spdlog::debug(
          "drone {} t={:.1f}: viewpoint of constellation {} of team {} is "
          "blocked",
          id, t, r->item_index, r->team_id);
    }
  } else if (const auto* h = std::get_if<Heartbeat>(&e.payload)) {
    for (const Lease& l : h->leases) {
      if (l.keep_items > 0) {
        spdlog::debug("drone {} t={:.1f}: team {} asked to keep {} only", id, t,
                      l.team_id, l.keep_items);
      }
    }
  }
}

void Runner::Dispatch(const TickOutput& out, int64_t tick) {
  auto ticks = [&](double s) {
    return std::max<int64_t>(
        1, static_cast<int64_t>(std::ceil(s / tick_s_ - 1e-9)));
  };
  if (out.perceive && subscription_) {
    // Taken (waited for) on this thread when it is due.
    perceptions_.push_back(
        {tick + 1, std::async(std::launch::deferred,
                              [this, tick] { return TakePerceived(tick); })});
  } else if (out.perceive) {
    perceptions_.push_back({tick + 1, perceive_worker_.Submit([this, tick] {
                              return CallPerceive(tick);
                            })});
  }
  for (const AbstractRequest& request : out.abstract_requests) {
    abstracts_.push_back({tick + ticks(options_.abstract_delay_s),
                          std::async(std::launch::async, [this, request] {
                            return CallAbstract(request);
                          })});
  }
  for (const CaptureCheckRequest& request : out.capture_check_requests) {
    capture_checks_.push_back({tick + ticks(options_.capture_check_delay_s),
                               std::async(std::launch::async, [this, request] {
                                 return CallCheckCapture(request);
                               })});
  }
  for (const ComputeRequest& request : out.compute_requests) {
    compute_objects_[request.request_id] = request.object_id;
    if (!request.wall_indices.empty()) {
      partial_computes_.insert(request.request_id);
    }
    computes_.push_back({tick + ticks(options_.compute_delay_s),
                         std::async(std::launch::async, [this, request] {
                           return CallCompute(request);
                         })});
  }
}

// Moves the results due at `tick` (blocking for them) into `into`.
template <class T>
void Collect(std::vector<Pending<T>>& pending, int64_t tick,
             std::vector<T>& into) {
  for (auto it = pending.begin(); it != pending.end();) {
    if (it->due_tick <= tick) {
      into.push_back(it->result.get());
      it = pending.erase(it);
    } else {
      ++it;
    }
  }
}

void Runner::Record(const TickOutput& out, const TickInput& in) {
  for (const RoleChange& change : out.role_changes) {
    const double at = change.tick * tick_s_;
    if (at > timeline_.role_since_s || change.from != timeline_.role) {
      timeline_.intervals.push_back(
          {timeline_.role, timeline_.role_since_s, at});
    }
    timeline_.role = change.to;
    timeline_.role_since_s = at;
  }
  const bool debug = spdlog::should_log(spdlog::level::debug);
  if (debug && agent_ && agent_->nav_status() != nav_status_) {
    nav_status_ = agent_->nav_status();
    spdlog::debug(
        "drone {} t={:.1f}: navigation {} at ({:.1f}, {:.1f}, {:.1f})",
        options_.config.id, in.time_s, nav::NavStatusName(nav_status_),
        in.self.position_m.x(), in.self.position_m.y(), in.self.position_m.z());
  }
  for (const Envelope& e : out.outbox) {
    if (debug) LogProtocol(e);
    if (const auto* a = std::get_if<ObjectAnnouncement>(&e.payload)) {
      if (a->withdrawn) {
        timeline_.objects.erase(a->object_id);
        continue;
      }
      auto& event = timeline_.objects[a->object_id];
      event.object_id = a->object_id;
      event.center_m = a->center_m;
      if (event.detected_at_s < 0)
        event.detected_at_s = a->detected_tick * tick_s_;
    }
  }
  for (const ComputeResult& result : in.compute_results) {
    const bool partial = partial_computes_.erase(result.request_id) > 0;
    auto object = compute_objects_.find(result.request_id);
    if (!result.ok || object == compute_objects_.end()) continue;
    auto it = timeline_.objects.find(object->second);
    if (it == timeline_.objects.end()) continue;
    if (it->second.ready_at_s < 0) it->second.ready_at_s = in.time_s;
    if (partial) {
      // Walls planned again: their constellations come on top.
      it->second.partitions += static_cast<int>(result.plan.partitions.size());
      continue;
    }
    it->second.delta_px_per_m = result.plan.delta_px_per_m;
    it->second.partitions = static_cast<int>(result.plan.partitions.size());
  }
}

v1::DriveCommand Runner::Command(const TickOutput& out, uint64_t tick,
                                 const v1::Observation& obs) const {
  v1::DriveCommand cmd;
  cmd.set_drone_id(options_.config.id);
  cmd.set_tick(tick);
  const MotionSetpoint& sp = out.setpoint;
  if (sp.mode == MotionSetpoint::Mode::kPosition) {
    v1::GoToSetpoint* go = cmd.mutable_go_to();
    *go->mutable_position() = ToProto(sp.position_m);
    go->set_yaw(sp.yaw_rad);
  } else {
    v1::VelocitySetpoint* v = cmd.mutable_velocity();
    v->set_vx(sp.velocity_mps.x());
    v->set_vy(sp.velocity_mps.y());
    v->set_vz(sp.velocity_mps.z());
    // Turn towards the wanted heading, within the yaw-rate limit.
    const double max_rate =
        obs.limits().max_yaw_rate() > 0 ? obs.limits().max_yaw_rate() : 1.0;
    const double err = WrapAngle(sp.yaw_rad - obs.state().yaw());
    v->set_yaw_rate(
        std::clamp(err / std::max(tick_s_, 0.25), -max_rate, max_rate));
  }
  cmd.set_camera_pitch(sp.camera_pitch_rad);
  if (out.capture) {
    v1::CaptureRequest* c = cmd.mutable_capture();
    c->set_group_id(absl::StrCat(out.capture->group_id));
    for (const geo::Vec3& corner : out.capture->corners_m) {
      *c->add_partition() = ToProto(corner);
    }
    c->set_delta_px_per_m(out.capture->planned_delta_px_per_m);
    c->set_k(options_.config.k);
    if (out.capture->corner_vertex_m) {
      *c->mutable_corner_vertex() = ToProto(*out.capture->corner_vertex_m);
    }
  }
  cmd.set_done(out.done);
  return cmd;
}

absl::Status Runner::Leave(int64_t tick, const geo::Vec3& position) {
  v1::Up up;
  if (tick < 0) up.mutable_hello()->set_drone_id(options_.config.id);
  up.set_tick(std::max<int64_t>(tick, 0));
  *up.mutable_position() = ToProto(position);
  up.set_leaving(true);
  peers_->Write(up);
  peers_->WritesDone();
  peers_->Finish();
  drive_->WritesDone();
  grpc::Status status = drive_->Finish();
  return status.ok() ? absl::OkStatus() : rpc::FromGrpcStatus(status);
}

void Runner::WriteReport(double end_s, const std::string& end_reason) {
  if (options_.report_path.empty()) return;
  timeline_.intervals.push_back(
      {timeline_.role, timeline_.role_since_s, end_s});
  nlohmann::json report;
  report["drone"] = options_.config.id;
  report["end_s"] = end_s;
  report["end_reason"] = end_reason;
  nlohmann::json intervals = nlohmann::json::array();
  for (const auto& i : timeline_.intervals) {
    if (i.end_s <= i.start_s) continue;
    intervals.push_back({{"role", RoleName(i.role)},
                         {"start_s", i.start_s},
                         {"end_s", i.end_s}});
  }
  report["role_intervals"] = intervals;
  nlohmann::json objects = nlohmann::json::array();
  for (const auto& [id, e] : timeline_.objects) {
    nlohmann::json o = {{"object_id", id},
                        {"center_m", {e.center_m.x(), e.center_m.y()}},
                        {"detected_at_s", e.detected_at_s},
                        {"partitions", e.partitions},
                        {"delta_px_per_m", e.delta_px_per_m}};
    o["ready_at_s"] = e.ready_at_s;
    objects.push_back(o);
  }
  report["objects"] = objects;
  report["captures"] = agent_ ? agent_->captures() : 0;
  report["covered_objects"] = agent_ ? agent_->covered_objects() : 0;
  report["envelopes_rejected"] = envelopes_rejected_;
  const std::string tmp = options_.report_path + ".tmp";
  {
    std::ofstream out(tmp);
    out << report.dump(1) << "\n";
  }
  std::rename(tmp.c_str(), options_.report_path.c_str());
}

absl::Status Runner::Run() {
  if (absl::Status s = OpenStreams(); !s.ok()) return s;
  bool first = true;
  int64_t last_tick = -1;
  geo::Vec3 position = geo::Vec3::Zero();
  while (true) {
    v1::Observation obs;
    if (!drive_->Read(&obs)) {
      grpc::Status status = drive_->Finish();
      WriteReport(std::max<int64_t>(last_tick, 0) * tick_s_,
                  "world stream ended");
      if (status.ok()) return absl::OkStatus();
      return absl::UnavailableError(
          absl::StrCat("world Drive stream: ", status.error_message()));
    }
    const int64_t tick = static_cast<int64_t>(obs.tick());
    position = FromProto(obs.state().position());
    if (first) {
      tick_s_ = obs.tick_s() > 0 ? obs.tick_s() : tick_s_;
      Config config = options_.config;
      config.tick_s = tick_s_;
      if (obs.drone_count() > 0) config.num_drones = obs.drone_count();
      absl::StatusOr<std::unique_ptr<Agent>> agent = Agent::Create(config);
      if (!agent.ok()) return agent.status();
      agent_ = *std::move(agent);
      timeline_.role_since_s = tick * tick_s_;
      timeline_.role = agent_->role();
    }
    if (obs.command_status().code() != 0) {
      spdlog::warn("drone {}: world rejected command of tick {}: {}",
                   options_.config.id, tick - 1,
                   obs.command_status().message());
    }
    if (obs.state().status() == v1::DRONE_STATUS_COLLIDED) {
      spdlog::warn("drone {}: collided at tick {} at ({}, {}, {})",
                   options_.config.id, tick, obs.state().position().x(),
                   obs.state().position().y(), obs.state().position().z());
    }
    const bool failed = obs.state().status() == v1::DRONE_STATUS_FAILED;
    if (obs.mission_over() || failed) {
      WriteReport(tick * tick_s_, failed ? "drone failed" : "mission over");
      return Leave(first ? -1 : tick, position);
    }

    TickInput in;
    in.tick = tick;
    in.time_s = obs.sim_time_s();
    in.self.position_m = position;
    in.self.velocity_mps = FromProto(obs.state().velocity());
    in.self.yaw_rad = obs.state().yaw();
    in.self.alive = true;
    in.frame_ready = obs.frame_ready();
    in.inbox = std::move(inbox_);
    inbox_.clear();
    std::vector<PerceptionResult> perceived;
    Collect(perceptions_, tick, perceived);
    if (!perceived.empty()) in.perception = perceived.back();

    Collect(abstracts_, tick, in.abstract_results);
    Collect(computes_, tick, in.compute_results);
    Collect(capture_checks_, tick, in.capture_checks);
    for (const v1::Shutter& s : obs.shutters()) {
      int64_t group = 0;
      if (!absl::SimpleAtoi(s.group_id(), &group)) continue;
      in.shutters.push_back(Shutter{group, static_cast<int64_t>(s.tick())});
    }
    TickOutput out = agent_->Step(in);
    Record(out, in);
    if (tick % 20 == 0) {
      const MotionSetpoint& sp = out.setpoint;
      spdlog::debug(
          "drone {} t={:.1f} role {} pos ({:.1f},{:.1f},{:.1f}) v "
          "({:.1f},{:.1f},{:.1f}) yaw {:.2f} sp {} ({:.1f},{:.1f},{:.1f}) "
          "yaw {:.2f} target ({:.1f},{:.1f},{:.1f})",
          options_.config.id, in.time_s, RoleName(agent_->role()), position.x(),
          position.y(), position.z(), in.self.velocity_mps.x(),
          in.self.velocity_mps.y(), in.self.velocity_mps.z(), in.self.yaw_rad,
          sp.mode == MotionSetpoint::Mode::kPosition ? "goto" : "vel",
          sp.mode == MotionSetpoint::Mode::kPosition ? sp.position_m.x()
                                                     : sp.velocity_mps.x(),
          sp.mode == MotionSetpoint::Mode::kPosition ? sp.position_m.y()
                                                     : sp.velocity_mps.y(),
          sp.mode == MotionSetpoint::Mode::kPosition ? sp.position_m.z()
                                                     : sp.velocity_mps.z(),
          sp.yaw_rad, agent_->nav_target().x(), agent_->nav_target().y(),
          agent_->nav_target().z());
    }
    if (out.capture) {
      spdlog::debug("drone {} t={:.1f}: capture group {} partition {}",
                    options_.config.id, in.time_s, out.capture->group_id,
                    out.capture->partition_id);
    }
    Dispatch(out, tick);

    v1::Up up;
    if (first) up.mutable_hello()->set_drone_id(options_.config.id);
    up.set_tick(tick);
    *up.mutable_position() = ToProto(position);
    for (Envelope& e : out.outbox) {
      e.from = options_.config.id;
      e.sent_tick = tick;
      *up.add_outgoing() = ToProto(e, seq_++);
    }
    if (!peers_->Write(up)) {
      return absl::UnavailableError(
          absl::StrCat("broker stream: ", peers_->Finish().error_message()));
    }
    if (!drive_->Write(Command(out, tick, obs))) {
      return absl::UnavailableError(absl::StrCat(
          "world Drive stream: ", drive_->Finish().error_message()));
    }
    v1::Down down;
    if (!peers_->Read(&down)) {
      return absl::UnavailableError(
          absl::StrCat("broker stream: ", peers_->Finish().error_message()));
    }
    for (const v1::Envelope& e : down.incoming()) {
      absl::StatusOr<Envelope> converted = FromProto(e);
      if (!converted.ok()) {
        ++envelopes_rejected_;
        spdlog::warn("drone {}: {}", options_.config.id,
                     std::string(converted.status().message()));
        continue;
      }
      inbox_.push_back(*std::move(converted));
    }
    first = false;
    last_tick = tick;
  }
}

}  // namespace

absl::Status RunnerOptions::Validate() const {
  for (const auto& [name, value] :
       {std::pair<const char*, const std::string&>{"--world", world_address},
        {"--broker", broker_address},
        {"--perception", perception_address},
        {"--constellation", constellation_address}}) {
    if (value.empty()) {
      return absl::InvalidArgumentError(absl::StrCat(name, " is required"));
    }
  }
  if (!(abstract_delay_s >= 0) || !(compute_delay_s >= 0) ||
      !(capture_check_delay_s >= 0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("service delays must be >= 0, got abstract ",
                     abstract_delay_s, ", compute ", compute_delay_s,
                     ", capture check ", capture_check_delay_s));
  }
  return config.Validate();
}

absl::Status RunAgent(const RunnerOptions& options) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  Runner runner(options);
  return runner.Run();
}

}  // namespace simcov::agent
