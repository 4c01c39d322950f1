#include "world/simulation.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "spdlog/spdlog.h"

namespace simcov::world {
namespace {

// Distance beyond the contact distance that ends a contact episode, metres.
constexpr double kClearM = 0.25;

}  // namespace

Simulation::Simulation(const ScenarioSpec& scenario, uint64_t seed,
                       const WorldConfig& config)
    : scenario_(scenario),
      seed_(seed),
      config_(config),
      scene_(std::make_unique<SceneModel>(scenario)),
      caster_(std::make_unique<RayCaster>(scene_.get())),
      collision_(CollisionScene::Create(scene_.get())),
      camera_(std::make_unique<DepthCamera>(caster_.get(), config)),
      coverage_(*scene_, config.cell_size_m),
      explored_(*scene_, config.explored_cell_size_m),
      validator_(std::make_unique<CaptureValidator>(caster_.get(), &coverage_,
                                                    config)),
      progress_(scenario.objects.size()) {}

absl::StatusOr<std::unique_ptr<Simulation>> Simulation::Create(
    const ScenarioSpec& scenario, int drone_count, uint64_t seed,
    const WorldConfig& config) {
  if (absl::Status s = config.Validate(); !s.ok()) return s;
  if (absl::Status s = ValidateScenario(scenario); !s.ok()) return s;
  if (drone_count < 1 || drone_count > 256) {
    return absl::InvalidArgumentError(
        absl::StrCat("drone_count must be in [1, 256], got ", drone_count));
  }
  for (size_t i = 0; i < scenario.events.size(); ++i) {
    if (scenario.events[i].drone_fails > drone_count) {
      return absl::InvalidArgumentError(absl::StrCat(
          scenario.source, ":", scenario.events[i].line, ": events[", i,
          "].drone_fails names drone ", scenario.events[i].drone_fails,
          " but the mission has ", drone_count, " drones"));
    }
  }
  auto sim =
      std::unique_ptr<Simulation>(new Simulation(scenario, seed, config));
  // Spawn grid: columns x rows around the station, spacing apart.
  const int cols = static_cast<int>(std::ceil(std::sqrt(drone_count)));
  const int rows = (drone_count + cols - 1) / cols;
  const double sp = config.spawn_spacing_m;
  const double clearance = config.safe_distance_m + config.limits.radius_m;
  for (int i = 0; i < drone_count; ++i) {
    Drone d;
    d.state.id = i + 1;
    d.camera_pitch = config.camera_pitch;
    const int c = i % cols, r = i / cols;
    d.state.position_m =
        geo::Vec3((c - (cols - 1) / 2.0) * sp, (r - (rows - 1) / 2.0) * sp,
                  config.spawn_altitude_m);
    d.motion.position_m = d.state.position_m;
    d.motion.holding = true;
    d.motion.hold_position_m = d.state.position_m;
    for (size_t s = 0; s < sim->scene_->shapes().size(); ++s) {
      const Shape& shape = sim->scene_->shapes()[s];
      const geo::Vec2 p = d.state.position_m.head<2>();
      if (geo::PointInPolygon(shape.footprint, p) ||
          geo::DistanceToBoundary(shape.footprint, p) <
              clearance + shape.sway.amplitude_m) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "%s: %s '%s' is within %.1f m of drone %d's start position "
            "[%.1f, %.1f]; keep the ground station area free",
            scenario.source,
            shape.kind == ShapeKind::kObject ? "object" : "obstacle", shape.id,
            clearance, i + 1, p.x(), p.y()));
      }
    }
    sim->drones_.push_back(std::move(d));
  }
  sim->pair_contact_.assign(static_cast<size_t>(drone_count) * drone_count, 0);
  sim->pair_close_.assign(sim->pair_contact_.size(), 0);
  sim->ApplyEvents();
  sim->RenderFrames();
  return sim;
}

std::shared_ptr<const DepthFrame> Simulation::Frame(int id,
                                                    int64_t tick) const {
  const auto& frames = drones_[id - 1].frames;
  if (frames.empty()) return nullptr;
  if (tick < 0) return frames.back();
  for (const auto& f : frames) {
    if (f->tick == tick) return f;
  }
  return nullptr;
}

std::shared_ptr<const DepthFrame> Simulation::CaptureImage(int id,
                                                           int64_t tick) const {
  for (const auto& f : drones_[id - 1].capture_images) {
    if (f->tick == tick) return f;
  }
  return nullptr;
}

absl::Status Simulation::SetMissionK(int k) {
  if (k < 1 || k > drone_count()) {
    return absl::InvalidArgumentError(
        absl::StrCat("k must be in [1, ", drone_count(), "], got ", k));
  }
  k_ = k;
  return absl::OkStatus();
}

absl::Status Simulation::ValidateCommand(int id,
                                         const DroneCommand& command) const {
  if (command.tick != tick_) {
    return absl::InvalidArgumentError(
        absl::StrCat("tick must be ", tick_, ", got ", command.tick));
  }
  if (absl::Status s = ValidateSetpoint(command.setpoint, config_.limits);
      !s.ok()) {
    return s;
  }
  (void)id;
  if (command.capture) {
    if (absl::Status s =
            ValidateCaptureRequest(*command.capture, drone_count());
        !s.ok()) {
      return s;
    }
    // A contract check, not a verdict: the mission's k is public.
    if (k_ < 1) {
      return absl::FailedPreconditionError(
          "capture: the mission's k is not set (WorldAdmin.Start sets it)");
    }
    if (command.capture->k != k_) {
      return absl::InvalidArgumentError(
          absl::StrCat("capture.k must be the mission's k = ", k_, ", got ",
                       command.capture->k));
    }
    // Refused whatever the world made of the earlier group: that its id was
    // taken says nothing of how it was scored.
    if (used_groups_.count(command.capture->group_id)) {
      return absl::FailedPreconditionError(
          absl::StrCat("capture.group_id '", command.capture->group_id,
                       "' was used at an earlier tick; use a new id"));
    }
  }
  return absl::OkStatus();
}

void Simulation::FailDrone(int id, const std::string& reason) {
  Drone& d = drones_[id - 1];
  if (d.state.status == DroneStatus::kFailed) return;
  d.state.status = DroneStatus::kFailed;
  d.state.velocity_mps.setZero();
  d.state.yaw_rate = 0;
  d.failed_at_s = sim_time_s();
  d.frame_ready = false;
  (void)reason;
  bool any_alive = false;
  for (const Drone& o : drones_) {
    any_alive |= o.state.status != DroneStatus::kFailed;
  }
  if (!any_alive && !over_) Stop("all drones failed");
  // A failed drone does not hold up the others' end.
  if (!over_ && config_.mission_end == MissionEnd::kAgentsDone) CheckEnd();
}

void Simulation::Stop(const std::string& reason) {
  if (over_) return;
  over_ = true;
  end_reason_ = reason;
}

void Simulation::ApplyEvents() {
  const double now = sim_time_s() + 1e-9;
  while (next_event_ < scenario_.events.size() &&
         scenario_.events[next_event_].at_s <= now) {
    const EventSpec& e = scenario_.events[next_event_++];
    FailDrone(e.drone_fails, absl::StrCat("failure event at ", e.at_s, " s"));
  }
  if (scene_->Update(sim_time_s())) collision_->Sync();
}

std::vector<Sphere> Simulation::Bodies() const {
  std::vector<Sphere> all;
  for (const Drone& d : drones_) {
    if (d.state.status == DroneStatus::kFailed) continue;
    all.push_back({d.state.position_m, config_.limits.radius_m, d.state.id});
  }
  return all;
}

void Simulation::RenderCaptureImage(Drone& d, const CameraPose& pose,
                                    const std::vector<Sphere>& bodies) {
  std::vector<Sphere> others;
  for (const Sphere& s : bodies) {
    if (s.drone_id != d.state.id) others.push_back(s);
  }
  auto image = std::make_shared<DepthFrame>();
  image->drone_id = d.state.id;
  image->tick = tick_;
  image->sim_time_s = sim_time_s();
  // A noise stream of its own: the capture is another exposure than the
  // camera-rate frame of the same tick.
  camera_->Render(pose, others,
                  MixSeed(MixSeed(seed_, 0x5348555454455253ull),
                          static_cast<uint64_t>(tick_) * 1024 +
                              static_cast<uint64_t>(d.state.id)),
                  image.get());
  counters_.rays_cast += static_cast<int64_t>(image->width) * image->height;
  d.capture_images.push_back(std::move(image));
  while (static_cast<int>(d.capture_images.size()) > config_.frames_kept) {
    d.capture_images.pop_front();
  }
}

void Simulation::RenderFrames() {
  for (Drone& d : drones_) d.frame_ready = false;
  if (tick_ % config_.FrameIntervalTicks() != 0) return;
  const std::vector<Sphere> all = Bodies();
  const double now = sim_time_s();
  const int objects = scene_->object_count();
  std::vector<Sphere> others;
  for (Drone& d : drones_) {
    if (d.state.status == DroneStatus::kFailed) continue;
    others.clear();
    for (const Sphere& s : all) {
      if (s.drone_id != d.state.id) others.push_back(s);
    }
    auto frame = std::make_shared<DepthFrame>();
    frame->drone_id = d.state.id;
    frame->tick = tick_;
    frame->sim_time_s = now;
    CameraPose pose{d.state.position_m, d.state.yaw, d.camera_pitch};
    camera_->Render(pose, others,
                    MixSeed(seed_, static_cast<uint64_t>(tick_) * 1024 +
                                       static_cast<uint64_t>(d.state.id)),
                    frame.get(), [&](const RayHit& hit, const geo::Vec3& p) {
                      if (hit.cls == PixelClass::kGround) {
                        explored_.Mark(p.head<2>());
                      } else if (hit.shape >= 0 && hit.shape < objects &&
                                 progress_[hit.shape].first_seen_s < 0) {
                        progress_[hit.shape].first_seen_s = now;
                      }
                    });
    counters_.rays_cast += static_cast<int64_t>(frame->width) * frame->height;
    ++counters_.frames_rendered;
    d.frames.push_back(std::move(frame));
    while (static_cast<int>(d.frames.size()) > config_.frames_kept) {
      d.frames.pop_front();
    }
    d.frame_ready = true;
  }
}

void Simulation::StepPhysics(const std::vector<Setpoint>& setpoints, double dt,
                             std::vector<uint8_t>& collided) {
  const int m = drone_count();
  const double r = config_.limits.radius_m;
  std::vector<geo::Vec3> before(m);
  for (Drone& d : drones_) {
    before[d.state.id - 1] = d.motion.position_m;
    if (d.state.status == DroneStatus::kFailed) continue;
    StepMotion(config_.limits, setpoints[d.state.id - 1], dt, &d.motion);
    const geo::Vec3 p = d.motion.position_m;
    const double dist = collision_->NearestWithin(
        p, config_.safe_distance_m + kClearM, nullptr);
    const bool hit = dist < r || p.z() < r;
    const bool close = dist < config_.safe_distance_m;
    if (close && !d.too_close) ++counters_.object_distance_violations;
    d.too_close =
        close || (d.too_close && dist < config_.safe_distance_m + kClearM);
    if (hit) {
      // One contact episode lasts until the drone has moved clear (hysteresis:
      // a drone pushing against a wall collides once, not every tick).
      if (!d.in_contact) {
        ++counters_.collisions;
        ++d.collisions;
        spdlog::info("drone {} hit {} at ({:.1f}, {:.1f}, {:.1f}), {:.1f} s",
                     d.state.id, p.z() < r ? "the ground" : "a surface", p.x(),
                     p.y(), p.z(), sim_time_s());
      }
      d.motion.position_m = before[d.state.id - 1];
      d.motion.velocity_mps.setZero();
    }
    d.colliding = hit;
    if (hit) counters_.collision_time_s += dt;
    d.in_contact =
        hit || (d.in_contact && (dist < r + kClearM || p.z() < r + kClearM));
  }
  // Drone-drone contact and separation.
  std::vector<uint8_t> blocked(m, 0);
  for (int i = 0; i < m; ++i) {
    if (drones_[i].state.status == DroneStatus::kFailed) continue;
    for (int j = i + 1; j < m; ++j) {
      if (drones_[j].state.status == DroneStatus::kFailed) continue;
      const double d =
          (drones_[i].motion.position_m - drones_[j].motion.position_m).norm();
      uint8_t& contact = pair_contact_[static_cast<size_t>(i) * m + j];
      uint8_t& close = pair_close_[static_cast<size_t>(i) * m + j];
      const bool now_contact = d < 2 * r;
      const bool now_close = d < config_.safe_distance_m;
      if (now_contact && !contact) {
        ++counters_.drone_collisions;
        ++drones_[i].collisions;
        ++drones_[j].collisions;
        const geo::Vec3& p = drones_[i].motion.position_m;
        spdlog::info(
            "drones {} and {} touched at ({:.1f}, {:.1f}, {:.1f}), {:.1f} s",
            i + 1, j + 1, p.x(), p.y(), p.z(), sim_time_s());
      }
      if (now_close && !close) {
        ++counters_.separation_violations;
        const geo::Vec3& p = drones_[i].motion.position_m;
        spdlog::info(
            "drones {} and {} came within {:.2f} m at ({:.1f}, {:.1f}, "
            "{:.1f}), {:.1f} s",
            i + 1, j + 1, d, p.x(), p.y(), p.z(), sim_time_s());
      }
      if (now_close) ++counters_.separation_violation_ticks;
      if (now_contact) blocked[i] = blocked[j] = 1;
      // Episodes end only once the pair is clearly apart again.
      contact = now_contact || (contact && d < 2 * r + kClearM);
      close = now_close || (close && d < config_.safe_distance_m + kClearM);
    }
  }
  for (int i = 0; i < m; ++i) {
    Drone& d = drones_[i];
    if (d.state.status == DroneStatus::kFailed) continue;
    if (blocked[i]) {
      d.motion.position_m = before[i];
      d.motion.velocity_mps.setZero();
      // In contact with the ground or geometry too: counted once.
      if (!d.colliding) counters_.collision_time_s += dt;
    }
    d.state.distance_flown_m += (d.motion.position_m - before[i]).norm();
    if (d.colliding || blocked[i]) collided[i] = 1;
  }
}

void Simulation::Step(const std::map<int, DroneCommand>& commands) {
  if (over_) return;
  const int m = drone_count();
  std::vector<Setpoint> setpoints(m);
  std::map<std::string, std::vector<CaptureMember>> groups;
  for (Drone& d : drones_) {
    d.shutters.clear();
    d.command_status = absl::OkStatus();
    if (d.state.status == DroneStatus::kFailed) continue;
    auto it = commands.find(d.state.id);
    if (it == commands.end()) continue;
    // A report, not an action: kept whether or not the command is valid.
    d.done = it->second.done;
    d.command_status = ValidateCommand(d.state.id, it->second);
    if (!d.command_status.ok()) continue;
    setpoints[d.state.id - 1] = it->second.setpoint;
    if (it->second.camera_pitch) d.camera_pitch = *it->second.camera_pitch;
    if (it->second.capture) {
      ++d.captures;
      groups[it->second.capture->group_id].push_back(
          {d.state.id,
           CameraPose{d.state.position_m, d.state.yaw, d.camera_pitch},
           *it->second.capture});
    }
  }
  // Captures of tick t are taken and scored with the poses of tick t: the
  // shutter fires for every accepted capture, whatever its group's score.
  const std::vector<Sphere> bodies =
      groups.empty() ? std::vector<Sphere>{} : Bodies();
  for (auto& [id, members] : groups) {
    for (const CaptureMember& mem : members) {
      Drone& d = drones_[mem.drone_id - 1];
      RenderCaptureImage(d, mem.pose, bodies);
      d.shutters.push_back({id, tick_});
    }
    used_groups_.insert(id);
    GroupResult r = validator_->Evaluate(members, k_, bodies, tick_);
    if (r.object_index >= 0 && r.object_index < scene_->object_count()) {
      r.object_id = scene_->shapes()[r.object_index].id;
    }
    if (r.outcome == CaptureOutcome::kValid) {
      ++counters_.groups_valid;
    } else {
      ++counters_.groups_invalid;
      spdlog::debug("capture group '{}' at tick {}: {}: {}", id, tick_,
                    CaptureOutcomeName(r.outcome), r.reason);
    }
    log_.push_back(std::move(r));
  }
  for (int s = 0; s < scene_->object_count(); ++s) {
    if (progress_[s].completed_at_s < 0 &&
        coverage_.ObjectFraction(s) >= config_.covered_fraction_done) {
      progress_[s].completed_at_s = sim_time_s();
    }
  }
  // Motion and contact, in sub-steps of at most max_physics_step_s.
  const int substeps = config_.PhysicsSubsteps();
  const double dt = config_.tick_s / substeps;
  std::vector<uint8_t> collided(m, 0);
  for (int step = 0; step < substeps; ++step) {
    StepPhysics(setpoints, dt, collided);
  }
  for (int i = 0; i < m; ++i) {
    Drone& d = drones_[i];
    if (d.state.status == DroneStatus::kFailed) continue;
    d.state.position_m = d.motion.position_m;
    d.state.velocity_mps = d.motion.velocity_mps;
    d.state.yaw = d.motion.yaw;
    d.state.yaw_rate = d.motion.yaw_rate;
    d.state.status = collided[i] ? DroneStatus::kCollided : DroneStatus::kAlive;
  }
  ++tick_;
  ApplyEvents();
  RenderFrames();
  CheckEnd();
}

void Simulation::CheckEnd() {
  if (over_) return;
  bool all_covered = true;
  for (int s = 0; s < scene_->object_count(); ++s) {
    all_covered &= progress_[s].completed_at_s >= 0;
  }
  switch (config_.mission_end) {
    case MissionEnd::kAllObjectsCovered:
      if (all_covered) Stop("all objects covered");
      break;
    case MissionEnd::kCoveredAndExplored:
      if (all_covered &&
          explored_.Fraction() >= config_.explored_fraction_done) {
        Stop("all objects covered and the area explored");
      }
      break;
    case MissionEnd::kTimeLimitOnly:
      break;
    case MissionEnd::kAgentsDone: {
      // The reports are those of the commands of the last step.
      bool all_done = tick_ > 0, any_alive = false;
      for (const Drone& d : drones_) {
        if (d.state.status == DroneStatus::kFailed) continue;
        any_alive = true;
        all_done &= d.done;
      }
      if (all_done && any_alive) {
        counters_.agents_done_at_s = (tick_ - 1) * config_.tick_s;
        Stop("every drone reported done");
      }
      break;
    }
  }
  if (!over_ && sim_time_s() >= config_.max_sim_time_s - 1e-9) {
    Stop("time limit reached");
  }
}

MissionStats Simulation::Stats() const {
  MissionStats s = counters_;
  s.tick = tick_;
  s.sim_time_s = sim_time_s();
  s.mission_over = over_;
  s.end_reason = end_reason_;
  s.k = k_;
  for (const Drone& d : drones_) {
    s.drones.push_back({d.state.id, d.state.distance_flown_m, d.collisions,
                        d.captures, d.state.status, d.failed_at_s});
  }
  return s;
}

}  // namespace simcov::world
