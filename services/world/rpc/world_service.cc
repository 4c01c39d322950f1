#include "services/world/rpc/world_service.h"

#include <chrono>

#include "absl/strings/str_cat.h"
#include "services/common/queued_writer.h"
#include "services/common/status.h"
#include "services/world/rpc/convert.h"
#include "spdlog/spdlog.h"
#include "world/scenario.h"

namespace simcov::world::rpc {
namespace {

void SnapshotToProto(const Simulation& sim, bool running, size_t log_from,
                     v1::StateSnapshot* out) {
  out->set_tick(static_cast<uint64_t>(sim.tick()));
  out->set_sim_time_s(sim.sim_time_s());
  for (int id = 1; id <= sim.drone_count(); ++id) {
    DroneStateToProto(sim.drone(id), out->add_drones());
  }
  out->set_running(running);
  out->set_mission_over(sim.mission_over());
  const std::vector<GroupResult>& log = sim.capture_log();
  for (size_t i = log_from; i < log.size(); ++i) {
    GroupResultToProto(log[i], out->add_groups());
  }
}

}  // namespace

// One drone's stream: reading its join, waiting for an observation,
// writing it, reading the command, or finished. States change under the
// service's lock; the gRPC operations they call for start after it is
// released, each by the party that made the change. Host calls are made
// without the service's lock (a submission that completes a tick calls the
// change listener, which takes it).
class WorldDriveImpl::Stream final
    : public grpc::ServerBidiReactor<v1::DriveCommand, v1::Observation> {
 public:
  enum class State { kJoining, kAwaiting, kWriting, kReading, kFinished };

  explicit Stream(WorldDriveImpl* service) : service_(service) {
    {
      std::lock_guard<std::mutex> lock(service_->mu_);
      service_->streams_.insert(this);
    }
    StartRead(&in_);
  }

  void OnReadDone(bool ok) override {
    if (state_ == State::kJoining) {
      Joined(ok);
    } else {
      Commanded(ok);
    }
  }

  void OnWriteDone(bool ok) override {
    Actions actions;
    bool leave = false;
    {
      std::lock_guard<std::mutex> lock(service_->mu_);
      if (!ok || cancelled_) {
        leave = true;
        FinishLocked(absl::CancelledError("stream closed by the client"),
                     actions);
      } else if (view_.mission_over) {
        FinishLocked(absl::OkStatus(), actions);
      } else {
        state_ = State::kReading;
        actions.push_back({this, Op::kRead, {}});
      }
    }
    if (leave) service_->host_->Leave(id_, generation_);
    Run(actions);
  }

  // An outstanding read or write fails on its own; a stream waiting for
  // its observation has none, so it is ended here.
  void OnCancel() override {
    Actions actions;
    bool leave = false;
    {
      std::lock_guard<std::mutex> lock(service_->mu_);
      cancelled_ = true;
      if (state_ == State::kAwaiting) {
        leave = true;
        FinishLocked(absl::CancelledError("stream closed by the client"),
                     actions);
      }
    }
    if (leave) service_->host_->Leave(id_, generation_);
    Run(actions);
  }

  void OnDone() override {
    {
      std::lock_guard<std::mutex> lock(service_->mu_);
      service_->streams_.erase(this);
    }
    delete this;
  }

  State state() const { return state_; }

  // Waiting: takes the observation if it is due (or ends the stream).
  void PollLocked(Actions& actions) {
    bool end = false;
    if (service_->host_->PollObservation(id_, generation_, &view_, &end)) {
      obs_.Clear();
      ObservationToProto(view_, &obs_);
      state_ = State::kWriting;
      actions.push_back({this, Op::kWrite, {}});
    } else if (end) {
      FinishLocked(absl::CancelledError("the mission was replaced or the "
                                        "server is shutting down"),
                   actions);
    }
  }

 private:
  friend class WorldDriveImpl;

  void Joined(bool ok) {
    absl::Status status;
    if (!ok) {
      status = absl::InvalidArgumentError(
          "the stream must start with a DriveCommand carrying drone_id");
    } else {
      id_ = static_cast<int>(std::min<uint32_t>(in_.drone_id(), 1u << 30));
      absl::StatusOr<int64_t> generation = service_->host_->Join(id_);
      if (generation.ok()) {
        generation_ = *generation;
        spdlog::debug("drone {} joined", id_);
      }
      status = generation.status();
    }
    Actions actions;
    bool leave = false;
    {
      std::lock_guard<std::mutex> lock(service_->mu_);
      if (!status.ok()) {
        FinishLocked(status, actions);
      } else if (cancelled_) {
        leave = true;
        FinishLocked(absl::CancelledError("stream closed by the client"),
                     actions);
      } else {
        state_ = State::kAwaiting;
        PollLocked(actions);
      }
    }
    if (leave) service_->host_->Leave(id_, generation_);
    Run(actions);
  }

  void Commanded(bool ok) {
    if (!ok) {  // the agent closed its side: the drone counts as failed
      Actions actions;
      {
        std::lock_guard<std::mutex> lock(service_->mu_);
        FinishLocked(absl::OkStatus(), actions);
      }
      service_->host_->Leave(id_, generation_);
      Run(actions);
      return;
    }
    DroneCommand command;
    absl::Status pre = CommandFromProto(in_, &command);
    if (pre.ok() && in_.drone_id() != 0 &&
        static_cast<int>(in_.drone_id()) != id_) {
      pre = absl::InvalidArgumentError(
          absl::StrCat("drone_id must be ", id_,
                       " (this stream's drone) or 0, got ", in_.drone_id()));
    }
    {
      std::lock_guard<std::mutex> lock(service_->mu_);
      state_ = State::kAwaiting;
    }
    // The last command of a tick steps the simulation; the host's change
    // listener then hands every waiting stream its observation.
    service_->host_->Submit(id_, generation_, command, pre);
    Actions actions;
    {
      std::lock_guard<std::mutex> lock(service_->mu_);
      if (state_ == State::kAwaiting) PollLocked(actions);
    }
    Run(actions);
  }

  void FinishLocked(const absl::Status& status, Actions& actions) {
    if (state_ == State::kFinished) return;
    state_ = State::kFinished;
    actions.push_back({this, Op::kFinish, simcov::rpc::ToGrpcStatus(status)});
  }

  WorldDriveImpl* service_;
  v1::DriveCommand in_;
  v1::Observation obs_;
  ObservationView view_;
  int id_ = 0;
  int64_t generation_ = 0;
  bool cancelled_ = false;
  State state_ = State::kJoining;
};

// One WatchFrames stream, fed by PushFrames. Registered under the
// service's watch_mu_, which is taken before the writer's own lock.
class WorldDriveImpl::FrameWatcher final
    : public simcov::rpc::QueuedWriter<v1::DepthFrame> {
 public:
  explicit FrameWatcher(WorldDriveImpl* service) : service_(service) {
    bool refused = false, start = false;
    {
      std::lock_guard<std::mutex> lock(service_->watch_mu_);
      refused = service_->watch_shutdown_;
      if (!refused) {
        service_->watchers_.insert(this);
        // The empty first message: every frame pushed from now on follows.
        start = Queue({std::make_shared<const v1::DepthFrame>()});
      }
    }
    if (refused) {
      Finish(grpc::Status(grpc::StatusCode::UNAVAILABLE,
                          "the world is shutting down"));
    } else if (start) {
      StartNext();
    }
  }

  void OnDone() override {
    {
      std::lock_guard<std::mutex> lock(service_->watch_mu_);
      service_->watchers_.erase(this);
    }
    delete this;
  }

 private:
  WorldDriveImpl* service_;
};

WorldDriveImpl::WorldDriveImpl(MissionHost* host) : host_(host) {
  host_->SetChangeListener([this] { OnHostChange(); });
}

grpc::ServerWriteReactor<v1::DepthFrame>* WorldDriveImpl::WatchFrames(
    grpc::CallbackServerContext*, const v1::WatchFramesRequest*) {
  return new FrameWatcher(this);
}

void WorldDriveImpl::Shutdown() {
  std::vector<FrameWatcher*> finish;
  {
    std::lock_guard<std::mutex> lock(watch_mu_);
    watch_shutdown_ = true;
    for (FrameWatcher* w : watchers_) {
      if (w->End(grpc::Status(grpc::StatusCode::UNAVAILABLE,
                              "the world is shutting down"))) {
        finish.push_back(w);
      }
    }
  }
  for (FrameWatcher* w : finish) w->FinishNow();
}

void WorldDriveImpl::PushFrames() {
  std::vector<FrameWatcher*> start;
  {
    std::lock_guard<std::mutex> lock(watch_mu_);
    // Frames go out with their tick's observations: the frames of tick 0,
    // rendered when the mission is loaded, once every drone has joined.
    const int64_t generation = host_->generation();
    const int64_t published = host_->published_tick();
    std::vector<std::shared_ptr<const DepthFrame>> rendered;
    absl::Status read = host_->Read([&](const Simulation& sim) {
      const int64_t now = std::min(published, sim.tick());
      if (generation != watch_generation_ || now < watch_tick_) {
        watch_generation_ = generation;  // a new mission starts at tick 0
        watch_tick_ = -1;
      }
      if (!watchers_.empty()) {
        for (int64_t t = watch_tick_ + 1; t <= now; ++t) {
          for (int id = 1; id <= sim.drone_count(); ++id) {
            std::shared_ptr<const DepthFrame> frame = sim.Frame(id, t);
            if (frame && frame->tick == t) rendered.push_back(std::move(frame));
          }
        }
      }
      watch_tick_ = now;
    });
    if (!read.ok() || rendered.empty()) return;
    std::vector<FramePtr> frames;
    frames.reserve(rendered.size());
    for (const auto& frame : rendered) {
      auto proto = std::make_shared<v1::DepthFrame>();
      FrameToProto(*frame, proto.get());
      frames.push_back(std::move(proto));
    }
    for (FrameWatcher* w : watchers_) {
      if (w->Queue(frames)) start.push_back(w);
    }
  }
  for (FrameWatcher* w : start) w->StartNext();
}

grpc::ServerBidiReactor<v1::DriveCommand, v1::Observation>*
WorldDriveImpl::Drive(grpc::CallbackServerContext*) {
  return new Stream(this);
}

void WorldDriveImpl::OnHostChange() {
  PushFrames();
  Actions actions;
  {
    std::lock_guard<std::mutex> lock(mu_);
    for (Stream* stream : streams_) {
      if (stream->state() == Stream::State::kAwaiting) {
        stream->PollLocked(actions);
      }
    }
  }
  Run(actions);
}

void WorldDriveImpl::Run(const Actions& actions) {
  for (const Action& a : actions) {
    switch (a.op) {
      case Op::kRead:
        a.stream->StartRead(&a.stream->in_);
        break;
      case Op::kWrite:
        a.stream->StartWrite(&a.stream->obs_);
        break;
      case Op::kFinish:
        a.stream->Finish(a.status);
        break;
    }
  }
}

grpc::Status WorldDriveImpl::GetDepthFrame(grpc::ServerContext*,
                                           const v1::DepthFrameRequest* request,
                                           v1::DepthFrame* response) {
  return simcov::rpc::Guard("WorldDrive.GetDepthFrame", [&]() -> absl::Status {
    std::shared_ptr<const DepthFrame> frame;
    absl::Status found;
    absl::Status read = host_->Read([&](const Simulation& sim) {
      const uint32_t id = request->drone_id();
      if (id < 1 || id > static_cast<uint32_t>(sim.drone_count())) {
        found = absl::NotFoundError(absl::StrCat(
            "drone_id must be in [1, ", sim.drone_count(), "], got ", id));
        return;
      }
      const int64_t asked = static_cast<int64_t>(
          std::min<uint64_t>(request->tick(), uint64_t{1} << 62));
      if (request->capture()) {
        // The tick is the shutter's, never "latest": 0 is tick 0.
        frame = sim.CaptureImage(static_cast<int>(id), asked);
        if (!frame) {
          found = absl::NotFoundError(absl::StrCat(
              "no capture image of drone ", id, " at tick ", request->tick(),
              " (one is taken per accepted capture; the last ",
              sim.config().frames_kept, " are kept)"));
        }
        return;
      }
      frame = sim.Frame(static_cast<int>(id), asked == 0 ? -1 : asked);
      if (!frame) {
        found = absl::NotFoundError(
            absl::StrCat("no frame of drone ", id, " at tick ", request->tick(),
                         " (frames are rendered at camera rate; the last ",
                         sim.config().frames_kept, " are kept)"));
      }
    });
    if (!read.ok()) return read;
    if (!found.ok()) return found;
    FrameToProto(*frame, response);
    return absl::OkStatus();
  });
}

grpc::Status WorldAdminImpl::LoadScenario(
    grpc::ServerContext*, const v1::LoadScenarioRequest* request,
    v1::ScenarioSummary* response) {
  return simcov::rpc::Guard("WorldAdmin.LoadScenario", [&]() -> absl::Status {
    absl::StatusOr<ScenarioSpec> scenario;
    switch (request->source_case()) {
      case v1::LoadScenarioRequest::kYaml:
        scenario = ParseScenario(request->yaml(), request->source_name().empty()
                                                      ? "scenario"
                                                      : request->source_name());
        break;
      case v1::LoadScenarioRequest::kPath:
        scenario = LoadScenarioFile(request->path());
        break;
      case v1::LoadScenarioRequest::SOURCE_NOT_SET:
        return absl::InvalidArgumentError("yaml or path is required");
    }
    if (!scenario.ok()) {
      if (absl::IsNotFound(scenario.status())) {
        return absl::InvalidArgumentError(
            absl::StrCat("path: ", scenario.status().message()));
      }
      return scenario.status();
    }
    if (request->drone_count() < 1 || request->drone_count() > 256) {
      return absl::InvalidArgumentError(absl::StrCat(
          "drone_count must be in [1, 256], got ", request->drone_count()));
    }
    WorldConfig config = defaults_;
    if (absl::Status s = ConfigFromProto(request->config(), &config); !s.ok()) {
      return s;
    }
    if (absl::Status s = config.Validate(); !s.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("config.", s.message()));
    }
    if (absl::Status s =
            host_->Load(*scenario, static_cast<int>(request->drone_count()),
                        request->seed(), config);
        !s.ok()) {
      return s;
    }
    return host_->Read(
        [&](const Simulation& sim) { SummaryToProto(sim, response); });
  });
}

grpc::Status WorldAdminImpl::Start(grpc::ServerContext*,
                                   const v1::StartRequest* request,
                                   v1::StartResponse*) {
  return simcov::rpc::Guard("WorldAdmin.Start", [&]() -> absl::Status {
    // The host checks 1 <= k <= m; the clamp only keeps the cast defined.
    return host_->Start(
        request->realtime_factor(),
        static_cast<int>(std::min<uint32_t>(request->k(), 1u << 20)));
  });
}

grpc::Status WorldAdminImpl::Stop(grpc::ServerContext*, const v1::StopRequest*,
                                  v1::Stats* response) {
  return simcov::rpc::Guard("WorldAdmin.Stop", [&]() -> absl::Status {
    if (absl::Status s = host_->Stop(); !s.ok()) return s;
    const double wall = host_->wall_time_s();
    return host_->Read([&](const Simulation& sim) {
      StatsToProto(sim, wall, false, response);
    });
  });
}

grpc::Status WorldAdminImpl::GetGroundTruth(grpc::ServerContext*,
                                            const v1::GroundTruthRequest*,
                                            v1::GroundTruth* response) {
  return simcov::rpc::Guard("WorldAdmin.GetGroundTruth", [&]() -> absl::Status {
    return host_->Read(
        [&](const Simulation& sim) { GroundTruthToProto(sim, response); });
  });
}

grpc::Status WorldAdminImpl::GetCoverage(grpc::ServerContext*,
                                         const v1::CoverageRequest*,
                                         v1::Coverage* response) {
  return simcov::rpc::Guard("WorldAdmin.GetCoverage", [&]() -> absl::Status {
    return host_->Read(
        [&](const Simulation& sim) { CoverageToProto(sim, response); });
  });
}

grpc::Status WorldAdminImpl::GetStats(grpc::ServerContext*,
                                      const v1::StatsRequest*,
                                      v1::Stats* response) {
  return simcov::rpc::Guard("WorldAdmin.GetStats", [&]() -> absl::Status {
    const double wall = host_->wall_time_s();
    const bool running = host_->running();
    return host_->Read([&](const Simulation& sim) {
      StatsToProto(sim, wall, running, response);
    });
  });
}

grpc::Status WorldAdminImpl::GetSnapshot(grpc::ServerContext*,
                                         const v1::SnapshotRequest*,
                                         v1::StateSnapshot* response) {
  return simcov::rpc::Guard("WorldAdmin.GetSnapshot", [&]() -> absl::Status {
    const bool running = host_->running();
    return host_->Read([&](const Simulation& sim) {
      size_t from = sim.capture_log().size();
      while (from > 0 && sim.capture_log()[from - 1].tick == sim.tick() - 1) {
        --from;
      }
      SnapshotToProto(sim, running, from, response);
    });
  });
}

grpc::Status WorldAdminImpl::WatchState(
    grpc::ServerContext* context, const v1::WatchStateRequest* request,
    grpc::ServerWriter<v1::StateSnapshot>* writer) {
  return simcov::rpc::Guard("WorldAdmin.WatchState", [&]() -> absl::Status {
    const int64_t every = std::max<uint32_t>(1, request->every_ticks());
    const int64_t generation = host_->generation();
    size_t log_from = 0;
    int64_t last_sent = -1;
    while (!context->IsCancelled()) {
      if (host_->generation() != generation) {
        return absl::CancelledError("a new scenario was loaded");
      }
      const int64_t want = last_sent < 0 ? -1 : last_sent + every - 1;
      host_->AwaitTick(want, std::chrono::milliseconds(200));
      v1::StateSnapshot snap;
      bool over = false, send = false;
      const bool running = host_->running();
      absl::Status read = host_->Read([&](const Simulation& sim) {
        over = sim.mission_over();
        if (last_sent < 0 || sim.tick() >= last_sent + every || over) {
          if (sim.tick() == last_sent) return;
          SnapshotToProto(sim, running, log_from, &snap);
          log_from = sim.capture_log().size();
          last_sent = sim.tick();
          send = true;
        }
      });
      if (!read.ok()) return read;
      if (send && !writer->Write(snap)) return absl::OkStatus();
      if (over) return absl::OkStatus();
    }
    return absl::OkStatus();
  });
}

grpc::Status WorldAdminImpl::GetCaptureLog(grpc::ServerContext*,
                                           const v1::CaptureLogRequest* request,
                                           v1::CaptureLog* response) {
  return simcov::rpc::Guard("WorldAdmin.GetCaptureLog", [&]() -> absl::Status {
    return host_->Read([&](const Simulation& sim) {
      for (const GroupResult& r : sim.capture_log()) {
        if (static_cast<uint64_t>(r.tick) >= request->since_tick()) {
          GroupResultToProto(r, response->add_groups());
        }
      }
    });
  });
}

}  // namespace simcov::world::rpc
