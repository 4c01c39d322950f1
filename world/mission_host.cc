#include "world/mission_host.h"

#include <thread>

#include "absl/strings/str_cat.h"

namespace simcov::world {

absl::Status MissionHost::Load(const ScenarioSpec& scenario, int drone_count,
                               uint64_t seed, const WorldConfig& config) {
  std::unique_lock<std::mutex> lock(mu_);
  if (shutdown_) return absl::UnavailableError("server is shutting down");
  if (sim_ && started_ && !sim_->mission_over()) {
    return absl::FailedPreconditionError(
        "a mission is running; Stop it before loading another scenario");
  }
  absl::StatusOr<std::unique_ptr<Simulation>> sim =
      Simulation::Create(scenario, drone_count, seed, config);
  if (!sim.ok()) return sim.status();
  sim_ = *std::move(sim);
  ++generation_;
  started_ = false;
  realtime_factor_ = 0;
  joined_.assign(drone_count, 0);
  next_tick_.assign(drone_count, 0);
  final_sent_.assign(drone_count, 0);
  pending_.clear();
  pre_status_.clear();
  reported_status_.clear();
  published_tick_ = -1;
  wall_time_s_ = 0;
  cv_.notify_all();
  Notify(lock);
  return absl::OkStatus();
}

absl::Status MissionHost::Start(double realtime_factor, int k) {
  std::unique_lock<std::mutex> lock(mu_);
  if (!sim_) return absl::FailedPreconditionError("no scenario loaded");
  if (!std::isfinite(realtime_factor) || realtime_factor < 0) {
    return absl::InvalidArgumentError(absl::StrCat(
        "realtime_factor must be finite and >= 0, got ", realtime_factor));
  }
  if (started_) {
    return absl::FailedPreconditionError("the mission was already started");
  }
  if (absl::Status s = sim_->SetMissionK(k); !s.ok()) return s;
  started_ = true;
  realtime_factor_ = realtime_factor;
  start_wall_ = std::chrono::steady_clock::now();
  if (ReadyLocked()) published_tick_ = sim_->tick();
  cv_.notify_all();
  Notify(lock);
  return absl::OkStatus();
}

absl::Status MissionHost::Stop() {
  std::unique_lock<std::mutex> lock(mu_);
  if (!sim_) return absl::FailedPreconditionError("no scenario loaded");
  sim_->Stop("stopped");
  cv_.notify_all();
  Notify(lock);
  return absl::OkStatus();
}

void MissionHost::Shutdown() {
  std::unique_lock<std::mutex> lock(mu_);
  shutdown_ = true;
  if (sim_) sim_->Stop("server shut down");
  cv_.notify_all();
  Notify(lock);
}

bool MissionHost::ReadyLocked() const {
  if (!sim_ || !started_) return false;
  for (int i = 0; i < sim_->drone_count(); ++i) {
    if (!joined_[i] && sim_->alive(i + 1)) return false;
  }
  return true;
}

absl::StatusOr<int64_t> MissionHost::Join(int id) {
  std::unique_lock<std::mutex> lock(mu_);
  if (!sim_) return absl::FailedPreconditionError("no scenario loaded");
  if (id < 1 || id > sim_->drone_count()) {
    return absl::NotFoundError(absl::StrCat(
        "drone_id must be in [1, ", sim_->drone_count(), "], got ", id));
  }
  if (joined_[id - 1]) {
    return absl::AlreadyExistsError(
        absl::StrCat("drone_id ", id, " has already joined"));
  }
  if (!sim_->alive(id)) {
    return absl::FailedPreconditionError(
        absl::StrCat("drone_id ", id, " has failed"));
  }
  joined_[id - 1] = 1;
  if (published_tick_ < 0 && ReadyLocked()) published_tick_ = sim_->tick();
  cv_.notify_all();
  const int64_t generation = generation_;
  Notify(lock);
  return generation;
}

bool MissionHost::DueLocked(int i, int64_t generation) const {
  if (shutdown_ || generation != generation_) return true;
  if (final_sent_[i]) return true;
  if (!sim_->alive(i + 1) || sim_->mission_over()) return true;
  return published_tick_ >= next_tick_[i];
}

bool MissionHost::TakeLocked(int id, int64_t generation, ObservationView* out) {
  const int i = id - 1;
  if (generation != generation_ || final_sent_[i]) return false;
  if (shutdown_ && !sim_->mission_over()) return false;
  const Simulation& sim = *sim_;
  out->tick = sim.tick();
  out->sim_time_s = sim.sim_time_s();
  out->tick_s = sim.config().tick_s;
  out->drone_count = sim.drone_count();
  out->state = sim.drone(id);
  out->frame_ready = sim.frame_ready(id);
  out->shutters = sim.shutters(id);
  auto rs = reported_status_.find(id);
  out->command_status =
      rs != reported_status_.end() ? rs->second : sim.last_command_status(id);
  out->limits = sim.config().limits;
  out->mission_over = sim.mission_over() || !sim.alive(id);
  if (out->mission_over) final_sent_[i] = 1;
  next_tick_[i] = sim.tick() + 1;
  return true;
}

bool MissionHost::AwaitObservation(int id, int64_t generation,
                                   ObservationView* out) {
  std::unique_lock<std::mutex> lock(mu_);
  cv_.wait(lock, [&] { return DueLocked(id - 1, generation); });
  return TakeLocked(id, generation, out);
}

bool MissionHost::PollObservation(int id, int64_t generation,
                                  ObservationView* out, bool* end) {
  std::unique_lock<std::mutex> lock(mu_);
  *end = false;
  if (!DueLocked(id - 1, generation)) return false;
  if (TakeLocked(id, generation, out)) return true;
  *end = true;
  return false;
}

void MissionHost::Notify(std::unique_lock<std::mutex>& lock) {
  lock.unlock();
  if (listener_) listener_();
}

void MissionHost::Submit(int id, int64_t generation,
                         const DroneCommand& command,
                         const absl::Status& pre_status) {
  std::unique_lock<std::mutex> lock(mu_);
  if (generation != generation_ || !sim_ || !sim_->alive(id)) return;
  if (pre_status.ok()) {
    pending_[id] = command;
  } else {
    pending_[id] = DroneCommand{sim_->tick(), Setpoint::Hold(), std::nullopt};
    pre_status_[id] = pre_status;
  }
  if (MaybeStepLocked(lock)) Notify(lock);
}

void MissionHost::Leave(int id, int64_t generation) {
  std::unique_lock<std::mutex> lock(mu_);
  if (generation != generation_ || !sim_) return;
  if (sim_->alive(id) && !sim_->mission_over()) {
    sim_->FailDrone(id, "agent stream ended");
  }
  final_sent_[id - 1] = 1;
  pending_.erase(id);
  if (published_tick_ < 0 && ReadyLocked()) published_tick_ = sim_->tick();
  MaybeStepLocked(lock);
  cv_.notify_all();
  Notify(lock);
}

bool MissionHost::MaybeStepLocked(std::unique_lock<std::mutex>& lock) {
  if (stepping_ || !sim_ || sim_->mission_over() || published_tick_ < 0 ||
      published_tick_ != sim_->tick()) {
    return false;
  }
  for (int id = 1; id <= sim_->drone_count(); ++id) {
    if (sim_->alive(id) && !pending_.count(id)) return false;
  }
  const auto t0 = std::chrono::steady_clock::now();
  std::map<int, DroneCommand> commands;
  commands.swap(pending_);
  std::map<int, absl::Status> pre;
  pre.swap(pre_status_);
  sim_->Step(commands);
  reported_status_ = std::move(pre);
  wall_time_s_ +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
          .count();
  if (realtime_factor_ > 0) {
    const auto due =
        start_wall_ +
        std::chrono::duration_cast<std::chrono::steady_clock::duration>(
            std::chrono::duration<double>(sim_->sim_time_s() /
                                          realtime_factor_));
    const int64_t gen = generation_;
    stepping_ = true;
    lock.unlock();
    std::this_thread::sleep_until(due);
    lock.lock();
    stepping_ = false;
    if (gen != generation_) return false;
  }
  published_tick_ = sim_->tick();
  cv_.notify_all();
  return true;
}

int64_t MissionHost::AwaitTick(int64_t after_tick,
                               std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mu_);
  cv_.wait_for(lock, timeout, [&] {
    return shutdown_ || published_tick_ > after_tick ||
           (sim_ && sim_->mission_over());
  });
  return published_tick_;
}

absl::Status MissionHost::Read(
    const std::function<void(const Simulation&)>& fn) const {
  std::unique_lock<std::mutex> lock(mu_);
  if (!sim_) return absl::FailedPreconditionError("no scenario loaded");
  fn(*sim_);
  return absl::OkStatus();
}

bool MissionHost::running() const {
  std::unique_lock<std::mutex> lock(mu_);
  return sim_ && started_ && !sim_->mission_over();
}

double MissionHost::wall_time_s() const {
  std::unique_lock<std::mutex> lock(mu_);
  return wall_time_s_;
}

int64_t MissionHost::generation() const {
  std::unique_lock<std::mutex> lock(mu_);
  return generation_;
}

int64_t MissionHost::published_tick() const {
  std::unique_lock<std::mutex> lock(mu_);
  return published_tick_;
}

}  // namespace simcov::world
