#include "services/world/rpc/convert.h"

#include <cmath>

#include "absl/strings/str_cat.h"

namespace simcov::world::rpc {
namespace {

absl::Status Take(const char* name, double in, double* out) {
  if (!std::isfinite(in)) {
    return absl::InvalidArgumentError(
        absl::StrCat("config.", name, " must be finite, got ", in));
  }
  if (in != 0) *out = in;
  return absl::OkStatus();
}

absl::Status TakeVec(const char* name, const v1::Vec3& in, geo::Vec3* out) {
  *out = geo::Vec3(in.x(), in.y(), in.z());
  if (!out->allFinite()) {
    return absl::InvalidArgumentError(
        absl::StrCat(name, " must be finite, got [", in.x(), ", ", in.y(), ", ",
                     in.z(), "]"));
  }
  return absl::OkStatus();
}

v1::DroneStatus StatusToProto(DroneStatus s) {
  switch (s) {
    case DroneStatus::kAlive:
      return v1::DRONE_STATUS_ALIVE;
    case DroneStatus::kFailed:
      return v1::DRONE_STATUS_FAILED;
    case DroneStatus::kCollided:
      return v1::DRONE_STATUS_COLLIDED;
  }
  return v1::DRONE_STATUS_UNSPECIFIED;
}

void Vec3ToProto(const geo::Vec3& v, v1::Vec3* out) {
  out->set_x(v.x());
  out->set_y(v.y());
  out->set_z(v.z());
}

void ShapeToProto(const Shape& s, v1::GroundTruthShape* out) {
  out->set_id(s.id);
  for (const geo::Vec2& v : s.footprint) {
    v1::Vec2* p = out->add_footprint();
    p->set_x(v.x());
    p->set_y(v.y());
  }
  out->set_height_m(s.height_m);
  for (const geo::Wall& w : s.walls) {
    v1::Wall* pw = out->add_walls();
    pw->mutable_start()->set_x(w.start.x());
    pw->mutable_start()->set_y(w.start.y());
    pw->mutable_end()->set_x(w.end.x());
    pw->mutable_end()->set_y(w.end.y());
    pw->set_base_z(w.base_z_m);
    pw->set_height(w.height_m);
    const geo::Vec2 n = w.OutwardNormal();
    pw->mutable_normal()->set_x(n.x());
    pw->mutable_normal()->set_y(n.y());
  }
  out->set_sway_amplitude_m(s.sway.amplitude_m);
  out->set_sway_period_s(s.sway.period_s);
  out->set_appears_at_s(s.appears_at_s);
  out->set_present(s.present);
  out->set_roof_area_m2(std::abs(geo::SignedArea(s.footprint)));
}

}  // namespace

absl::Status ConfigFromProto(const v1::WorldConfig& in, WorldConfig* out) {
  for (const absl::Status& s :
       {Take("tick_s", in.tick_s(), &out->tick_s),
        Take("camera_rate_hz", in.camera_rate_hz(), &out->camera_rate_hz),
        Take("depth_noise_stddev_m", in.depth_noise_stddev_m(),
             &out->depth_noise_stddev_m),
        Take("max_range_m", in.max_range_m(), &out->max_range_m),
        Take("safe_distance_m", in.safe_distance_m(), &out->safe_distance_m),
        Take("cell_size_m", in.cell_size_m(), &out->cell_size_m),
        Take("explored_cell_size_m", in.explored_cell_size_m(),
             &out->explored_cell_size_m),
        Take("min_overlap_fraction", in.min_overlap_fraction(),
             &out->min_overlap_fraction),
        Take("delta_tolerance", in.delta_tolerance(), &out->delta_tolerance),
        Take("covered_fraction_done", in.covered_fraction_done(),
             &out->covered_fraction_done),
        Take("max_sim_time_s", in.max_sim_time_s(), &out->max_sim_time_s),
        Take("explored_fraction_done", in.explored_fraction_done(),
             &out->explored_fraction_done),
        Take("spawn_altitude_m", in.spawn_altitude_m(), &out->spawn_altitude_m),
        Take("spawn_spacing_m", in.spawn_spacing_m(), &out->spawn_spacing_m),
        Take("camera_pitch", in.camera_pitch(), &out->camera_pitch),
        Take("surface_tolerance_m", in.surface_tolerance_m(),
             &out->surface_tolerance_m),
        Take("limits.max_speed_mps", in.limits().max_speed_mps(),
             &out->limits.max_speed_mps),
        Take("limits.max_vertical_speed_mps",
             in.limits().max_vertical_speed_mps(),
             &out->limits.max_vertical_speed_mps),
        Take("limits.max_accel_mps2", in.limits().max_accel_mps2(),
             &out->limits.max_accel_mps2),
        Take("limits.max_yaw_rate", in.limits().max_yaw_rate(),
             &out->limits.max_yaw_rate),
        Take("limits.cruise_speed_mps", in.limits().cruise_speed_mps(),
             &out->limits.cruise_speed_mps),
        Take("limits.min_altitude_m", in.limits().min_altitude_m(),
             &out->limits.min_altitude_m),
        Take("limits.max_altitude_m", in.limits().max_altitude_m(),
             &out->limits.max_altitude_m),
        Take("limits.radius_m", in.limits().radius_m(),
             &out->limits.radius_m)}) {
    if (!s.ok()) return s;
  }
  if (in.frame_width() != 0)
    out->frame_width =
        static_cast<int>(std::min<uint32_t>(in.frame_width(), 1 << 20));
  if (in.frame_height() != 0)
    out->frame_height =
        static_cast<int>(std::min<uint32_t>(in.frame_height(), 1 << 20));
  if (in.frames_kept() != 0)
    out->frames_kept =
        static_cast<int>(std::min<uint32_t>(in.frames_kept(), 1 << 20));
  switch (in.mission_end()) {
    case v1::MISSION_END_UNSPECIFIED:
    case v1::MISSION_END_ALL_OBJECTS_COVERED:
      out->mission_end = MissionEnd::kAllObjectsCovered;
      break;
    case v1::MISSION_END_COVERED_AND_EXPLORED:
      out->mission_end = MissionEnd::kCoveredAndExplored;
      break;
    case v1::MISSION_END_TIME_LIMIT_ONLY:
      out->mission_end = MissionEnd::kTimeLimitOnly;
      break;
    case v1::MISSION_END_AGENTS_DONE:
      out->mission_end = MissionEnd::kAgentsDone;
      break;
    default:
      return absl::InvalidArgumentError(absl::StrCat(
          "config.mission_end is not a known value, got ", in.mission_end()));
  }
  return absl::OkStatus();
}

void ConfigToProto(const WorldConfig& c, v1::WorldConfig* out) {
  out->set_tick_s(c.tick_s);
  out->set_camera_rate_hz(c.camera_rate_hz);
  out->set_frame_width(c.frame_width);
  out->set_frame_height(c.frame_height);
  out->set_depth_noise_stddev_m(c.depth_noise_stddev_m);
  out->set_max_range_m(c.max_range_m);
  v1::DroneLimits* l = out->mutable_limits();
  l->set_max_speed_mps(c.limits.max_speed_mps);
  l->set_max_vertical_speed_mps(c.limits.max_vertical_speed_mps);
  l->set_max_accel_mps2(c.limits.max_accel_mps2);
  l->set_max_yaw_rate(c.limits.max_yaw_rate);
  l->set_cruise_speed_mps(c.limits.cruise_speed_mps);
  l->set_min_altitude_m(c.limits.min_altitude_m);
  l->set_max_altitude_m(c.limits.max_altitude_m);
  l->set_radius_m(c.limits.radius_m);
  out->set_safe_distance_m(c.safe_distance_m);
  out->set_cell_size_m(c.cell_size_m);
  out->set_explored_cell_size_m(c.explored_cell_size_m);
  out->set_min_overlap_fraction(c.min_overlap_fraction);
  out->set_delta_tolerance(c.delta_tolerance);
  out->set_covered_fraction_done(c.covered_fraction_done);
  out->set_max_sim_time_s(c.max_sim_time_s);
  out->set_mission_end(
      static_cast<v1::MissionEnd>(static_cast<int>(c.mission_end)));
  out->set_explored_fraction_done(c.explored_fraction_done);
  out->set_frames_kept(c.frames_kept);
  out->set_spawn_altitude_m(c.spawn_altitude_m);
  out->set_spawn_spacing_m(c.spawn_spacing_m);
  out->set_camera_pitch(c.camera_pitch);
  out->set_surface_tolerance_m(c.surface_tolerance_m);
}

absl::Status CommandFromProto(const v1::DriveCommand& in, DroneCommand* out) {
  out->tick = static_cast<int64_t>(in.tick());
  switch (in.setpoint_case()) {
    case v1::DriveCommand::kVelocity:
      out->setpoint = Setpoint::Velocity(
          geo::Vec3(in.velocity().vx(), in.velocity().vy(), in.velocity().vz()),
          in.velocity().yaw_rate());
      break;
    case v1::DriveCommand::kGoTo: {
      if (!in.go_to().has_position()) {
        return absl::InvalidArgumentError("go_to.position is required");
      }
      geo::Vec3 target;
      if (absl::Status s =
              TakeVec("go_to.position", in.go_to().position(), &target);
          !s.ok()) {
        return s;
      }
      out->setpoint =
          Setpoint::GoTo(target, in.go_to().yaw(), in.go_to().max_speed());
      break;
    }
    case v1::DriveCommand::kHold:
    case v1::DriveCommand::SETPOINT_NOT_SET:
      out->setpoint = Setpoint::Hold();
      break;
  }
  out->camera_pitch.reset();
  if (in.has_camera_pitch()) {
    const double pitch = in.camera_pitch();
    if (!std::isfinite(pitch) || std::abs(pitch) > M_PI / 2 + 1e-9) {
      return absl::InvalidArgumentError(absl::StrCat(
          "camera_pitch must be finite and within [-pi/2, pi/2], got ", pitch));
    }
    out->camera_pitch = pitch;
  }
  out->done = in.done();
  out->capture.reset();
  if (in.has_capture()) {
    const v1::CaptureRequest& c = in.capture();
    if (c.partition_size() != 4) {
      return absl::InvalidArgumentError(absl::StrCat(
          "capture.partition must have 4 corners, got ", c.partition_size()));
    }
    CaptureRequest req;
    req.group_id = c.group_id();
    for (int i = 0; i < 4; ++i) {
      const std::string name = absl::StrCat("capture.partition[", i, "]");
      if (absl::Status s =
              TakeVec(name.c_str(), c.partition(i), &req.partition[i]);
          !s.ok()) {
        return s;
      }
    }
    if (c.has_corner_vertex()) {
      geo::Vec3 vertex;
      if (absl::Status s =
              TakeVec("capture.corner_vertex", c.corner_vertex(), &vertex);
          !s.ok()) {
        return s;
      }
      req.corner_vertex = vertex;
    }
    req.delta_px_per_m = c.delta_px_per_m();
    if (c.k() > 1000) {
      return absl::InvalidArgumentError(
          absl::StrCat("capture.k must be <= the drone count, got ", c.k()));
    }
    req.k = static_cast<int>(c.k());
    out->capture = std::move(req);
  }
  return absl::OkStatus();
}

void DroneStateToProto(const DroneState& s, v1::DroneState* out) {
  out->set_drone_id(s.id);
  Vec3ToProto(s.position_m, out->mutable_position());
  Vec3ToProto(s.velocity_mps, out->mutable_velocity());
  out->set_yaw(s.yaw);
  out->set_yaw_rate(s.yaw_rate);
  out->set_status(StatusToProto(s.status));
  out->set_distance_flown_m(s.distance_flown_m);
}

void GroupResultToProto(const GroupResult& r, v1::CaptureResult* out) {
  out->set_group_id(r.group_id);
  out->set_tick(static_cast<uint64_t>(r.tick));
  out->set_outcome(
      static_cast<v1::CaptureOutcome>(static_cast<int>(r.outcome)));
  out->set_reason(r.reason);
  out->set_achieved_delta_px_per_m(
      std::isfinite(r.achieved_delta_px_per_m) ? r.achieved_delta_px_per_m : 0);
  out->set_min_overlap_fraction(r.min_overlap_fraction);
  out->set_newly_covered_m2(r.newly_covered_m2);
  for (int id : r.drone_ids) out->add_drone_ids(id);
  for (const geo::Vec3& c : r.partition) Vec3ToProto(c, out->add_partition());
  out->set_object_id(r.object_id);
  out->set_planned_delta_px_per_m(r.planned_delta_px_per_m);
}

void ObservationToProto(const ObservationView& in, v1::Observation* out) {
  out->set_tick(static_cast<uint64_t>(in.tick));
  out->set_sim_time_s(in.sim_time_s);
  DroneStateToProto(in.state, out->mutable_state());
  out->set_frame_ready(in.frame_ready);
  for (const Shutter& s : in.shutters) {
    v1::Shutter* ps = out->add_shutters();
    ps->set_group_id(s.group_id);
    ps->set_tick(static_cast<uint64_t>(s.tick));
  }
  out->set_mission_over(in.mission_over);
  out->set_tick_s(in.tick_s);
  out->mutable_command_status()->set_code(
      static_cast<int>(in.command_status.code()));
  out->mutable_command_status()->set_message(
      std::string(in.command_status.message()));
  v1::DroneLimits* l = out->mutable_limits();
  l->set_max_speed_mps(in.limits.max_speed_mps);
  l->set_max_vertical_speed_mps(in.limits.max_vertical_speed_mps);
  l->set_max_accel_mps2(in.limits.max_accel_mps2);
  l->set_max_yaw_rate(in.limits.max_yaw_rate);
  l->set_cruise_speed_mps(in.limits.cruise_speed_mps);
  l->set_min_altitude_m(in.limits.min_altitude_m);
  l->set_max_altitude_m(in.limits.max_altitude_m);
  l->set_radius_m(in.limits.radius_m);
  out->set_drone_count(in.drone_count);
}

void FrameToProto(const DepthFrame& f, v1::DepthFrame* out) {
  out->set_drone_id(f.drone_id);
  out->set_tick(static_cast<uint64_t>(f.tick));
  out->set_sim_time_s(f.sim_time_s);
  Vec3ToProto(f.pose.position, out->mutable_camera_pose()->mutable_position());
  out->mutable_camera_pose()->set_yaw(f.pose.yaw);
  out->mutable_camera_pose()->set_pitch(f.pose.pitch);
  out->set_width(f.width);
  out->set_height(f.height);
  out->set_focal_px(f.focal_px);
  out->mutable_depth_m()->Assign(f.depth_m.begin(), f.depth_m.end());
  out->set_pixel_class(std::string(f.pixel_class.begin(), f.pixel_class.end()));
  out->set_max_range_m(f.max_range_m);
  out->set_depth_noise_stddev_m(f.noise_stddev_m);
}

void SummaryToProto(const Simulation& sim, v1::ScenarioSummary* out) {
  const ScenarioTotals t = Summarize(sim.scenario());
  out->set_name(sim.scenario().name);
  out->set_size_x_m(sim.scenario().size_x_m);
  out->set_size_y_m(sim.scenario().size_y_m);
  out->set_object_count(t.objects);
  out->set_obstacle_count(t.obstacles);
  out->set_wall_area_m2(t.wall_area_m2);
  out->set_roof_area_m2(t.roof_area_m2);
  out->set_drone_count(sim.drone_count());
  ConfigToProto(sim.config(), out->mutable_config());
}

void GroundTruthToProto(const Simulation& sim, v1::GroundTruth* out) {
  SummaryToProto(sim, out->mutable_scenario());
  const std::vector<Shape>& shapes = sim.scene().shapes();
  for (size_t i = 0; i < shapes.size(); ++i) {
    ShapeToProto(shapes[i], static_cast<int>(i) < sim.scene().object_count()
                                ? out->add_objects()
                                : out->add_obstacles());
  }
}

void CoverageToProto(const Simulation& sim, v1::Coverage* out) {
  const CoverageMap& cov = sim.coverage();
  const std::vector<Shape>& shapes = sim.scene().shapes();
  out->set_tick(static_cast<uint64_t>(sim.tick()));
  for (const SurfaceGrid& g : cov.surfaces()) {
    v1::SurfaceCoverage* s = out->add_surfaces();
    s->set_object_id(shapes[g.shape].id);
    s->set_kind(g.roof ? v1::SURFACE_KIND_ROOF : v1::SURFACE_KIND_WALL);
    s->set_index(g.roof ? 0 : g.wall);
    s->set_area_m2(g.area_m2);
    s->set_covered_fraction(g.CoveredFraction());
  }
  for (int i = 0; i < sim.scene().object_count(); ++i) {
    v1::ObjectCoverage* o = out->add_objects();
    o->set_object_id(shapes[i].id);
    o->set_covered_fraction(cov.ObjectFraction(i));
    o->set_complete(sim.object_progress()[i].completed_at_s >= 0);
    o->set_first_seen_s(sim.object_progress()[i].first_seen_s);
    o->set_completed_at_s(sim.object_progress()[i].completed_at_s);
  }
  out->set_walls_fraction(cov.WallsFraction());
  out->set_roofs_fraction(cov.RoofsFraction());
  out->set_overall_fraction(cov.OverallFraction());
  out->set_explored_fraction(sim.ExploredFraction());
  out->set_mean_delta_px_per_m(cov.MeanDeltaPxPerM());
  out->set_covered_area_m2(cov.CoveredAreaM2());
}

void StatsToProto(const Simulation& sim, double wall_time_s, bool running,
                  v1::Stats* out) {
  const MissionStats s = sim.Stats();
  out->set_tick(static_cast<uint64_t>(s.tick));
  out->set_sim_time_s(s.sim_time_s);
  out->set_running(running);
  out->set_mission_over(s.mission_over);
  out->set_end_reason(s.end_reason);
  out->set_collisions(s.collisions);
  out->set_drone_collisions(s.drone_collisions);
  out->set_separation_violations(s.separation_violations);
  out->set_object_distance_violations(s.object_distance_violations);
  out->set_separation_violation_ticks(s.separation_violation_ticks);
  for (const DroneStats& d : s.drones) {
    v1::DroneStats* pd = out->add_drones();
    pd->set_drone_id(d.id);
    pd->set_distance_flown_m(d.distance_flown_m);
    pd->set_collisions(d.collisions);
    pd->set_captures(d.captures);
    pd->set_status(StatusToProto(d.status));
    pd->set_failed_at_s(d.failed_at_s);
  }
  out->set_groups_valid(s.groups_valid);
  out->set_groups_invalid(s.groups_invalid);
  out->set_frames_rendered(s.frames_rendered);
  out->set_rays_cast(s.rays_cast);
  out->set_wall_time_s(wall_time_s);
  out->set_collision_time_s(s.collision_time_s);
  out->set_agents_done_at_s(s.agents_done_at_s);
  out->set_k(static_cast<uint32_t>(s.k));
}

}  // namespace simcov::world::rpc
