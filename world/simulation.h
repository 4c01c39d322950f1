// The lockstep engine of one mission: drones, clock, depth frames, capture
// groups, collisions and ground-truth coverage. Deterministic: the same
// scenario, drone count, seed, config and commands give the same states,
// bit for bit. Not thread-safe; the service serialises calls.
#ifndef SIMCOV_WORLD_SIMULATION_H_
#define SIMCOV_WORLD_SIMULATION_H_

#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "world/capture.h"
#include "world/collision_scene.h"
#include "world/config.h"
#include "world/coverage.h"
#include "world/depth_camera.h"
#include "world/motion.h"
#include "world/ray_caster.h"
#include "world/scenario.h"
#include "world/scene_model.h"

namespace simcov::world {

enum class DroneStatus { kAlive = 1, kFailed = 2, kCollided = 3 };

struct DroneState {
  int id = 0;
  geo::Vec3 position_m = geo::Vec3::Zero();
  geo::Vec3 velocity_mps = geo::Vec3::Zero();
  double yaw = 0;       // radians
  double yaw_rate = 0;  // radians per second
  DroneStatus status = DroneStatus::kAlive;
  double distance_flown_m = 0;
};

struct DroneCommand {
  int64_t tick = 0;  // must equal the current tick
  Setpoint setpoint;
  std::optional<CaptureRequest> capture;
  // Gimbal pitch from this tick on, radians in [-pi/2, pi/2]; unset keeps
  // the current one.
  std::optional<double> camera_pitch = std::nullopt;
  // The drone's own judgement that its part of the mission is done; the
  // latest value counts (MissionEnd::kAgentsDone).
  bool done = false;
};

// The drone's shutter fired: its camera took an image for a capture
// request. What the drone may learn of its capture, nothing more.
struct Shutter {
  std::string group_id;
  int64_t tick = 0;  // tick the image was taken at
};

struct DroneStats {
  int id = 0;
  double distance_flown_m = 0;
  int collisions = 0;
  int captures = 0;
  DroneStatus status = DroneStatus::kAlive;
  double failed_at_s = -1;
};

struct MissionStats {
  int64_t tick = 0;
  double sim_time_s = 0;
  bool mission_over = false;
  std::string end_reason;
  int collisions = 0;                  // drone-geometry contact onsets
  int drone_collisions = 0;            // drone-drone contact onsets
  int separation_violations = 0;       // drone pairs entering < safe distance
  int object_distance_violations = 0;  // drones entering < safe of geometry
  int64_t separation_violation_ticks = 0;
  int groups_valid = 0;
  int groups_invalid = 0;
  int64_t frames_rendered = 0;
  int64_t rays_cast = 0;
  // Time drones spent in contact with geometry or another drone, summed
  // over drones, seconds (counted per physics sub-step).
  double collision_time_s = 0;
  // Sim time of the tick whose commands had every live drone done
  // (kAgentsDone); -1 while not, or when something else ended the mission.
  double agents_done_at_s = -1;
  int k = 0;  // the mission's k (0 until set)
  std::vector<DroneStats> drones;
};

struct ObjectProgress {
  double first_seen_s = -1;    // first depth-frame hit, seconds
  double completed_at_s = -1;  // covered fraction reached the threshold
};

class Simulation {
 public:
  // Builds the world for `drone_count` drones (ids 1..m) spawned on a grid
  // around the ground station. Fails when the config is invalid, an event
  // names an unknown drone, or a shape is within reach of the spawn grid.
  static absl::StatusOr<std::unique_ptr<Simulation>> Create(
      const ScenarioSpec& scenario, int drone_count, uint64_t seed,
      const WorldConfig& config);

  int64_t tick() const { return tick_; }
  double sim_time_s() const { return tick_ * config_.tick_s; }
  int drone_count() const { return static_cast<int>(drones_.size()); }
  const WorldConfig& config() const { return config_; }
  const ScenarioSpec& scenario() const { return scenario_; }
  const SceneModel& scene() const { return *scene_; }
  const CoverageMap& coverage() const { return coverage_; }
  double ExploredFraction() const { return explored_.Fraction(); }
  const std::vector<ObjectProgress>& object_progress() const {
    return progress_;
  }

  // REQUIRES: 1 <= id <= drone_count().
  const DroneState& drone(int id) const { return drones_[id - 1].state; }
  bool alive(int id) const {
    return drones_[id - 1].state.status != DroneStatus::kFailed;
  }
  // True when drone `id`'s camera rendered a frame at the current tick.
  bool frame_ready(int id) const { return drones_[id - 1].frame_ready; }
  // Frame of drone `id` rendered at `tick` (< 0: the latest), or null.
  std::shared_ptr<const DepthFrame> Frame(int id, int64_t tick) const;
  // The image drone `id`'s shutter took at `tick` for a capture, or null
  // (the last frames_kept are kept, apart from the camera-rate frames).
  std::shared_ptr<const DepthFrame> CaptureImage(int id, int64_t tick) const;
  // Shutters of drone `id` fired by the commands of the last Step (the
  // captures it submitted that passed validation).
  const std::vector<Shutter>& shutters(int id) const {
    return drones_[id - 1].shutters;
  }
  // Drone `id`'s latest done report.
  bool done(int id) const { return drones_[id - 1].done; }
  // Validation outcome of drone `id`'s last command.
  const absl::Status& last_command_status(int id) const {
    return drones_[id - 1].command_status;
  }
  // Every group evaluated so far, in order (the admin face's; never a
  // drone's).
  const std::vector<GroupResult>& capture_log() const { return log_; }

  // Sets the mission's k, views per capture group (WorldAdmin.Start).
  // INVALID_ARGUMENT unless 1 <= k <= drone_count().
  absl::Status SetMissionK(int k);
  int mission_k() const { return k_; }

  // Checks a command of drone `id` for the current tick. Errors name the
  // field: INVALID_ARGUMENT (NaN, limits, wrong tick, bad partition,
  // capture.k other than the mission's) or FAILED_PRECONDITION (a group id
  // used at an earlier tick, a capture before the mission's k is set).
  absl::Status ValidateCommand(int id, const DroneCommand& command) const;

  // Runs the current tick with `commands` (by drone id; missing or invalid
  // ones are executed as hold) and advances the clock by one tick. No-op
  // once the mission is over.
  void Step(const std::map<int, DroneCommand>& commands);

  // Removes drone `id` from the mission (failure event or lost agent).
  void FailDrone(int id, const std::string& reason);
  // Ends the mission now.
  void Stop(const std::string& reason);

  bool mission_over() const { return over_; }
  const std::string& end_reason() const { return end_reason_; }
  MissionStats Stats() const;

 private:
  // One motion-integration step of `dt` seconds for every live drone, with
  // contact against geometry and between drones; sets collided[i] for a
  // drone in contact during the step and adds dt to the contact time.
  void StepPhysics(const std::vector<Setpoint>& setpoints, double dt,
                   std::vector<uint8_t>& collided);
  struct Drone {
    DroneState state;
    MotionState motion;
    bool colliding = false;   // in contact during the last step
    bool in_contact = false;  // within a contact episode
    bool too_close = false;
    int collisions = 0;
    int captures = 0;
    double failed_at_s = -1;
    bool frame_ready = false;
    double camera_pitch = 0;  // gimbal pitch, radians
    std::deque<std::shared_ptr<const DepthFrame>> frames;
    std::deque<std::shared_ptr<const DepthFrame>> capture_images;
    std::vector<Shutter> shutters;
    bool done = false;
    absl::Status command_status;
  };

  Simulation(const ScenarioSpec& scenario, uint64_t seed,
             const WorldConfig& config);
  void ApplyEvents();
  // Bodies of every live drone at their current positions.
  std::vector<Sphere> Bodies() const;
  void RenderFrames();
  // The capture image of drone `d` at the current tick, from `pose`.
  void RenderCaptureImage(Drone& d, const CameraPose& pose,
                          const std::vector<Sphere>& bodies);
  void CheckEnd();

  ScenarioSpec scenario_;
  uint64_t seed_;
  WorldConfig config_;
  std::unique_ptr<SceneModel> scene_;
  std::unique_ptr<RayCaster> caster_;
  std::unique_ptr<CollisionScene> collision_;
  std::unique_ptr<DepthCamera> camera_;
  CoverageMap coverage_;
  ExploredGrid explored_;
  std::unique_ptr<CaptureValidator> validator_;
  std::vector<Drone> drones_;
  std::vector<ObjectProgress> progress_;
  std::vector<uint8_t> pair_contact_;  // m x m, drone-drone contact
  std::vector<uint8_t> pair_close_;    // m x m, closer than safe distance
  std::set<std::string> used_groups_;  // group ids of earlier ticks
  std::vector<GroupResult> log_;
  size_t next_event_ = 0;
  int64_t tick_ = 0;
  int k_ = 0;  // the mission's k, 0 until SetMissionK
  bool over_ = false;
  std::string end_reason_;
  MissionStats counters_;
};

}  // namespace simcov::world

#endif  // SIMCOV_WORLD_SIMULATION_H_
