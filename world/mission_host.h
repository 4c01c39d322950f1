// Thread-safe host of one mission at a time: scenario loading, start/stop,
// and the lockstep barrier (ARCHITECTURE.md, "Time"). Every drone's
// transport thread joins, waits for its observation, submits one command
// per tick; the thread that completes the barrier steps the simulation.
// No transport code here: the gRPC services are thin adapters on top.
#ifndef SIMCOV_WORLD_MISSION_HOST_H_
#define SIMCOV_WORLD_MISSION_HOST_H_

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "world/simulation.h"

namespace simcov::world {

// What a drone gets at a tick: its own state and sensor news only, never a
// judgement derived from the truth (no capture verdict, no reason the
// mission ended).
struct ObservationView {
  int64_t tick = 0;
  double sim_time_s = 0;
  double tick_s = 0;
  int drone_count = 0;
  DroneState state;
  bool frame_ready = false;
  std::vector<Shutter> shutters;  // fired by the previous command
  absl::Status command_status;    // of the previous command
  bool mission_over = false;
  DroneLimits limits;
};

class MissionHost {
 public:
  MissionHost() = default;

  // Replaces the mission. FAILED_PRECONDITION while one is running.
  absl::Status Load(const ScenarioSpec& scenario, int drone_count,
                    uint64_t seed, const WorldConfig& config);
  // Starts the clock with the mission's k (views per capture group,
  // 1 <= k <= m); ticks run once every drone has joined.
  // realtime_factor: 0 = as fast as possible, 1 = real time.
  absl::Status Start(double realtime_factor, int k);
  // Ends the running mission (agents get mission_over).
  absl::Status Stop();
  // Wakes every waiting thread and refuses new work (server shutdown).
  void Shutdown();

  // Registers the stream of drone `id`; returns the mission generation the
  // stream belongs to. NOT_FOUND unknown id, ALREADY_EXISTS joined twice,
  // FAILED_PRECONDITION without a mission.
  absl::StatusOr<int64_t> Join(int id);
  // Blocks until drone `id` has a new observation (or the mission is over
  // for it). Returns false when the stream should end without one (a new
  // mission was loaded, or shutdown).
  bool AwaitObservation(int id, int64_t generation, ObservationView* out);
  // AwaitObservation without the wait: true with `out` filled when drone
  // `id` has a new observation; otherwise false, with `*end` true when the
  // stream should end without one and false when it is not due yet.
  bool PollObservation(int id, int64_t generation, ObservationView* out,
                       bool* end);
  // `listener` is called, without the host's lock, after every change that
  // can make an observation due or end a stream (a step, join, leave, load,
  // start, stop, shutdown); it may call back into the host. Set it before
  // any other call.
  void SetChangeListener(std::function<void()> listener) {
    listener_ = std::move(listener);
  }
  // One command for the tick last observed; `pre_status` not OK means the
  // message could not be converted (the drone holds and is told why).
  void Submit(int id, int64_t generation, const DroneCommand& command,
              const absl::Status& pre_status);
  // The stream of drone `id` ended: the drone counts as failed.
  void Leave(int id, int64_t generation);

  // Waits until the published tick passes `after_tick` (or the mission
  // ends, or `timeout` expires). Returns the published tick.
  int64_t AwaitTick(int64_t after_tick, std::chrono::milliseconds timeout);

  // Runs `fn` with the simulation under the lock. FAILED_PRECONDITION when
  // no mission is loaded.
  absl::Status Read(const std::function<void(const Simulation&)>& fn) const;

  bool running() const;
  double wall_time_s() const;
  int64_t generation() const;
  // The last tick whose observations went out (-1 before the first).
  int64_t published_tick() const;

 private:
  bool ReadyLocked() const;
  // Steps once every drone has submitted; true when it published a tick.
  bool MaybeStepLocked(std::unique_lock<std::mutex>& lock);
  // Whether drone slot `i` has something to take: an observation, or the
  // end of its stream.
  bool DueLocked(int i, int64_t generation) const;
  // Takes drone `id`'s observation; false when its stream ends instead.
  // REQUIRES: DueLocked(id - 1, generation).
  bool TakeLocked(int id, int64_t generation, ObservationView* out);
  // Unlocks `lock` and calls the listener.
  void Notify(std::unique_lock<std::mutex>& lock);

  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::unique_ptr<Simulation> sim_;
  int64_t generation_ = 0;
  bool started_ = false;
  bool shutdown_ = false;
  bool stepping_ = false;
  double realtime_factor_ = 0;
  std::vector<uint8_t> joined_;
  std::vector<int64_t> next_tick_;  // per drone: next tick to observe
  std::vector<uint8_t> final_sent_;
  std::map<int, DroneCommand> pending_;
  std::map<int, absl::Status> pre_status_;
  std::map<int, absl::Status> reported_status_;
  int64_t published_tick_ = -1;
  std::chrono::steady_clock::time_point start_wall_;
  std::function<void()> listener_;
  double wall_time_s_ = 0;
};

}  // namespace simcov::world

#endif  // SIMCOV_WORLD_MISSION_HOST_H_
