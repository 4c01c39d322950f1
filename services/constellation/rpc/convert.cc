#include "services/constellation/rpc/convert.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>

#include "absl/strings/str_format.h"

namespace simcov::constellation {
namespace {

geo::Vec2 FromProto(const v1::Vec2& v) { return {v.x(), v.y()}; }

void ToProto(const geo::Vec3& p, v1::Vec3* out) {
  out->set_x(p.x());
  out->set_y(p.y());
  out->set_z(p.z());
}

geo::Polygon FromProto(
    const google::protobuf::RepeatedPtrField<v1::Vec2>& points) {
  geo::Polygon polygon;
  polygon.reserve(points.size());
  for (const v1::Vec2& p : points) polygon.push_back(FromProto(p));
  return polygon;
}

// Unsigned wire integers into int without wrapping; validation reports the
// clamped value, which is out of range anyway.
int ToInt(uint64_t v) {
  return static_cast<int>(
      std::min<uint64_t>(v, std::numeric_limits<int>::max()));
}

v1::SurfaceKind KindToProto(PartitionKind kind) {
  switch (kind) {
    case PartitionKind::kWall:
      return v1::SURFACE_KIND_WALL;
    case PartitionKind::kRoof:
      return v1::SURFACE_KIND_ROOF;
    case PartitionKind::kCorner:
      return v1::SURFACE_KIND_CORNER;
  }
  return v1::SURFACE_KIND_UNSPECIFIED;
}

}  // namespace

Request FromProto(const v1::ComputeRequest& in) {
  Request r;
  r.object.footprint = FromProto(in.object().footprint());
  r.object.height_m = in.object().height();
  for (const v1::Wall& w : in.object().walls()) {
    geo::Wall wall;
    wall.start = FromProto(w.start());
    wall.end = FromProto(w.end());
    wall.base_z_m = w.base_z();
    wall.height_m = w.height();
    // A given normal decides the side: the domain's outward normal points
    // right of start -> end, so swap the ends when it points left.
    const geo::Vec2 n = FromProto(w.normal());
    if (n.squaredNorm() > 0 && wall.LengthM() > 0 &&
        n.dot(wall.OutwardNormal()) < 0) {
      std::swap(wall.start, wall.end);
    }
    r.object.walls.push_back(wall);
  }

  Options& o = r.options;
  const v1::Camera& cam = in.camera();
  if (cam.focal_px() != 0) o.camera.focal_px = cam.focal_px();
  if (cam.width_px() != 0) o.camera.width_px = cam.width_px();
  if (cam.height_px() != 0) o.camera.height_px = cam.height_px();
  if (cam.hfov_deg() != 0) {
    o.camera.hfov_rad = cam.hfov_deg() * std::numbers::pi / 180.0;
  }
  o.k = ToInt(in.k());
  if (in.has_lambda()) o.lambda = in.lambda();
  if (in.has_lambda_as()) o.lambda_as = in.lambda_as();
  if (in.has_lambda_de()) o.lambda_de = in.lambda_de();
  if (in.has_lambda_me()) o.lambda_me = in.lambda_me();
  if (in.has_epsilon_d_px()) o.epsilon_d_px = in.epsilon_d_px();
  if (in.has_match_a()) o.match_a = in.match_a();
  if (in.has_match_b_per_rad()) o.match_b_per_rad = in.match_b_per_rad();
  if (in.has_safe_distance_m()) o.safe_distance_m = in.safe_distance_m();
  if (in.has_drone_separation_m()) {
    o.drone_separation_m = in.drone_separation_m();
  }
  if (in.has_delta_min_px_per_m()) {
    o.delta_min_px_per_m = in.delta_min_px_per_m();
  }
  if (in.has_min_overlap_fraction()) {
    o.min_overlap_fraction = in.min_overlap_fraction();
  }
  o.delta_mode = in.delta_mode() == v1::DELTA_MODE_FIXED
                     ? DeltaMode::kFixed
                     : DeltaMode::kOptimised;
  o.fixed_delta_px_per_m = in.delta_px_per_m();
  switch (in.relaxation()) {
    case v1::RELAXATION_ON:
      o.relaxation = RelaxationMode::kOn;
      break;
    case v1::RELAXATION_OFF:
      o.relaxation = RelaxationMode::kOff;
      break;
    default:
      o.relaxation = RelaxationMode::kDefault;
  }
  if (in.budget().population() != 0) {
    o.population = ToInt(in.budget().population());
  }
  if (in.budget().generations() != 0) {
    o.generations = ToInt(in.budget().generations());
  }
  o.seed = in.seed();
  if (in.parallel_teams() != 0) o.parallel_teams = ToInt(in.parallel_teams());
  for (uint32_t i : in.wall_indices()) o.wall_indices.push_back(ToInt(i));

  const v1::Surroundings& s = in.surroundings();
  r.surroundings.has_bounds = s.has_bounds();
  r.surroundings.bounds_min = FromProto(s.bounds_min());
  r.surroundings.bounds_max = FromProto(s.bounds_max());
  for (const v1::KnownObstacle& k : s.others()) {
    r.surroundings.others.push_back({FromProto(k.footprint()), k.height()});
  }
  return r;
}

void ToProto(const Plan& plan, const std::string& object_id,
             const std::string& plan_id, v1::ComputeReply* reply) {
  reply->set_object_id(object_id);
  reply->set_plan_id(plan_id);
  reply->set_delta_px_per_m(plan.delta.delta_px_per_m);
  reply->set_delta_max_px_per_m(plan.delta.delta_max_px_per_m);
  reply->set_j_mo(plan.delta.j_mo);
  reply->set_j_nc(plan.delta.j_nc);
  reply->set_j_cq(plan.delta.j_cq);
  reply->set_distance_m(plan.distance_m);
  reply->set_partition_width_m(plan.width_m);
  reply->set_partition_height_m(plan.height_m);
  for (const PartitionPlan& p : plan.partitions) {
    v1::Partition* out = reply->add_partitions();
    out->set_id(p.geom.Id());
    out->set_surface(p.geom.surface);
    out->set_kind(KindToProto(p.geom.kind));
    for (const geo::Vec3& c : p.geom.corners) ToProto(c, out->add_corners());
    if (p.geom.kind == PartitionKind::kCorner) {
      ToProto(p.geom.corner_vertex, out->mutable_corner_vertex());
    }
    out->set_status(p.status == PartitionStatus::kFeasible
                        ? v1::PARTITION_STATUS_FEASIBLE
                        : v1::PARTITION_STATUS_INFEASIBLE);
    out->set_reason(p.reason);
    for (const Viewpoint& v : p.viewpoints) {
      v1::Viewpoint* vp = out->add_viewpoints();
      ToProto(v.pose.position, vp->mutable_pose()->mutable_position());
      vp->mutable_pose()->set_yaw(v.pose.YawRad());
      vp->mutable_pose()->set_pitch(v.pose.PitchRad());
      vp->set_distance_m(v.pose.distance_m);
      vp->set_resolution_px_per_m(v.resolution_px_per_m);
    }
    out->set_depth_error_m(p.evaluation.depth_error_m);
    out->set_matching_error(p.evaluation.matching_error);
    out->set_additional_area_m2(p.evaluation.additional_area_m2);
    out->set_j_co(p.evaluation.j_co);
    out->set_pareto_front_size(p.pareto_front_size);
    for (double b : p.evaluation.baselines_m) out->add_baselines_m(b);
    out->set_width_index(p.geom.column);
    out->set_row_index(p.geom.row);
  }
  reply->set_feasible_count(plan.feasible);
  reply->set_infeasible_count(plan.infeasible);
  reply->set_optimisations(plan.optimisations);
  reply->set_compute_ms(plan.compute_ms);
}

std::string PlanId(const v1::ComputeRequest& request) {
  std::string bytes;
  request.SerializeToString(&bytes);
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return absl::StrFormat("%016x", h);
}

}  // namespace simcov::constellation
