#include "world/capture.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"

namespace simcov::world {
namespace {

// Rays per image for the overlap on the true surface: 1 % resolution along
// the width, the sensor's aspect ratio.
constexpr int kOverlapCols = 96;
constexpr int kOverlapRows = 54;

// The object of interest whose footprint is nearest the partition's centre
// (horizontally), -1 when there is none: whom a group that found no true
// point was meant for.
int NearestObject(const SceneModel& scene,
                  const std::array<geo::Vec3, 4>& partition) {
  geo::Vec2 centre = geo::Vec2::Zero();
  for (const geo::Vec3& c : partition) centre += c.head<2>() / 4;
  int best = -1;
  double best_d = 0;
  for (int i = 0; i < scene.object_count(); ++i) {
    const Shape& s = scene.shapes()[i];
    if (!s.present || s.footprint.size() < 3) continue;
    const double d = geo::PointInPolygon(s.footprint, centre)
                         ? 0
                         : geo::DistanceToBoundary(s.footprint, centre);
    if (best < 0 || d < best_d) {
      best = i;
      best_d = d;
    }
  }
  return best;
}

struct Projection {
  double x_px;     // from the image centre, right
  double y_px;     // from the image centre, down
  double depth_m;  // along the optical axis
};

Projection Project(const CameraPose& pose, const geo::Vec3& p,
                   const WorldConfig& c) {
  const geo::Vec3 rel = p - pose.position;
  const double z = rel.dot(pose.Forward());
  if (z <= 1e-9) return {0, 0, -1};
  return {c.camera_focal_px * rel.dot(pose.Right()) / z,
          c.camera_focal_px * rel.dot(pose.Down()) / z, z};
}

bool InImage(const Projection& pr, const WorldConfig& c) {
  // One pixel of slack for corners planned exactly on the image border.
  return pr.depth_m > 0 && std::abs(pr.x_px) <= c.camera_width_px / 2 + 1 &&
         std::abs(pr.y_px) <= c.camera_height_px / 2 + 1;
}

// Outward unit normal of the surface `hit` names, at the shape's current
// sway (a shear keeps walls planar but tilts them).
geo::Vec3 SurfaceNormal(const Shape& shape, const RayHit& hit) {
  if (hit.roof || hit.wall < 0) return geo::Vec3::UnitZ();
  const geo::Vec2 n = shape.walls[hit.wall].OutwardNormal();
  const geo::Vec2 shear = shape.top_offset_m / shape.height_m;
  return geo::Vec3(n.x(), n.y(), -n.dot(shear)).normalized();
}

double SegmentDistance(const geo::Vec3& a, const geo::Vec3& b,
                       const geo::Vec3& p) {
  const geo::Vec3 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t =
      len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

bool Near(const geo::Vec3& a, const geo::Vec3& b) {
  return (a - b).norm() <= 1e-6 * std::max(1.0, a.norm());
}

// Every body of `drones` but drone `self`'s.
std::vector<Sphere> Without(const std::vector<Sphere>& drones, int self) {
  std::vector<Sphere> out;
  out.reserve(drones.size());
  for (const Sphere& s : drones) {
    if (s.drone_id != self) out.push_back(s);
  }
  return out;
}

// Why true points did not count, with the drone that first removed one.
struct Removal {
  int points = 0;
  int drone_id = 0;

  void Add(int drone) {
    if (points++ == 0) drone_id = drone;
  }
};

}  // namespace

const char* CaptureOutcomeName(CaptureOutcome o) {
  switch (o) {
    case CaptureOutcome::kValid:
      return "valid";
    case CaptureOutcome::kIncompleteGroup:
      return "incomplete group";
    case CaptureOutcome::kInconsistent:
      return "inconsistent group";
    case CaptureOutcome::kTooClose:
      return "too close";
    case CaptureOutcome::kOffTarget:
      return "off target";
    case CaptureOutcome::kOccluded:
      return "occluded";
    case CaptureOutcome::kLowResolution:
      return "low resolution";
    case CaptureOutcome::kLowOverlap:
      return "low overlap";
    case CaptureOutcome::kNoSurface:
      return "no surface";
  }
  return "unknown";
}

absl::Status ValidateCaptureRequest(const CaptureRequest& r, int drone_count) {
  if (r.group_id.empty()) {
    return absl::InvalidArgumentError("capture.group_id must not be empty");
  }
  if (r.group_id.size() > 256) {
    return absl::InvalidArgumentError(absl::StrCat(
        "capture.group_id must be <= 256 bytes, got ", r.group_id.size()));
  }
  if (r.k < 1 || r.k > drone_count) {
    return absl::InvalidArgumentError(
        absl::StrCat("capture.k must be in [1, ", drone_count, "], got ", r.k));
  }
  if (!std::isfinite(r.delta_px_per_m) || r.delta_px_per_m <= 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("capture.delta_px_per_m must be finite and > 0, got ",
                     r.delta_px_per_m));
  }
  for (int i = 0; i < 4; ++i) {
    if (!r.partition[i].allFinite()) {
      return absl::InvalidArgumentError(
          absl::StrCat("capture.partition[", i, "] must be finite"));
    }
  }
  if (r.corner_vertex && !r.corner_vertex->allFinite()) {
    return absl::InvalidArgumentError("capture.corner_vertex must be finite");
  }
  const geo::Vec3 u = r.partition[1] - r.partition[0];
  const geo::Vec3 v = r.partition[3] - r.partition[0];
  if (u.norm() < 0.1 || v.norm() < 0.1) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "capture.partition sides must be >= 0.1 m, got %.3f and %.3f m",
        u.norm(), v.norm()));
  }
  const geo::Vec3 gap = r.partition[0] + u + v - r.partition[2];
  if (gap.norm() > 0.05 + 0.01 * std::max(u.norm(), v.norm())) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "capture.partition must be a planar parallelogram in order around "
        "it: corner 2 is %.3f m from corner 0 + (1 - 0) + (3 - 0)",
        gap.norm()));
  }
  if (u.cross(v).norm() < 0.5 * u.norm() * v.norm()) {
    return absl::InvalidArgumentError(
        "capture.partition sides must not be nearly parallel");
  }
  return absl::OkStatus();
}

PartitionSurface::PartitionSurface(const CaptureRequest& r) {
  const std::array<geo::Vec3, 4>& P = r.partition;
  if (r.corner_vertex) {
    // The vertex line runs through the vertex along the side edges; each
    // face spans from one side edge to it.
    const geo::Vec3 side = (P[3] - P[0]).normalized();
    const geo::Vec3& c = *r.corner_vertex;
    for (const auto& [bottom, top] : {std::pair{P[0], P[3]}, {P[1], P[2]}}) {
      const geo::Vec3 on_line = c + (bottom - c).dot(side) * side;
      if ((on_line - bottom).norm() > 1e-6) {
        faces_.push_back({bottom, on_line - bottom, top - bottom});
      }
    }
  }
  if (faces_.empty()) faces_.push_back({P[0], P[1] - P[0], P[3] - P[0]});
}

double PartitionSurface::Distance(const geo::Vec3& p) const {
  double best = std::numeric_limits<double>::infinity();
  for (const Face& f : faces_) {
    const geo::Vec3 rel = p - f.origin;
    const double uu = f.u.dot(f.u), uv = f.u.dot(f.v), vv = f.v.dot(f.v);
    const double det = uu * vv - uv * uv;
    const double ru = rel.dot(f.u), rv = rel.dot(f.v);
    const double a = (vv * ru - uv * rv) / det;
    const double b = (uu * rv - uv * ru) / det;
    if (a >= 0 && a <= 1 && b >= 0 && b <= 1) {
      best = std::min(best, (rel - a * f.u - b * f.v).norm());
      continue;
    }
    const geo::Vec3 c0 = f.origin, c1 = f.origin + f.u,
                    c2 = f.origin + f.u + f.v, c3 = f.origin + f.v;
    best =
        std::min({best, SegmentDistance(c0, c1, p), SegmentDistance(c1, c2, p),
                  SegmentDistance(c2, c3, p), SegmentDistance(c3, c0, p)});
  }
  return best;
}

std::vector<geo::Vec3> PartitionSurface::Samples(double step_m) const {
  std::vector<geo::Vec3> out;
  for (const Face& f : faces_) {
    const int nu =
        std::clamp(static_cast<int>(std::ceil(f.u.norm() / step_m)), 1, 400);
    const int nv =
        std::clamp(static_cast<int>(std::ceil(f.v.norm() / step_m)), 1, 400);
    out.reserve(out.size() + static_cast<size_t>(nu) * nv);
    for (int j = 0; j < nv; ++j) {
      for (int i = 0; i < nu; ++i) {
        out.push_back(f.origin + f.u * ((i + 0.5) / nu) +
                      f.v * ((j + 0.5) / nv));
      }
    }
  }
  return out;
}

double TrueDensityPxPerM(const CameraPose& pose, double focal_px,
                         const geo::Vec3& point, const geo::Vec3& normal) {
  const geo::Vec3 rel = point - pose.position;
  const double range = rel.norm();
  const double z = rel.dot(pose.Forward());
  if (z <= 1e-9 || range <= 1e-9) return 0;
  const double cos_phi = z / range;
  const double cos_theta = std::abs(rel.dot(normal)) / range;
  return focal_px / z * std::sqrt(cos_theta / cos_phi);
}

CaptureValidator::CaptureValidator(const RayCaster* caster,
                                   CoverageMap* coverage,
                                   const WorldConfig& config)
    : caster_(caster), coverage_(coverage), config_(config) {}

bool CaptureValidator::Visible(const geo::Vec3& from, const geo::Vec3& point,
                               const std::vector<Sphere>& drones) const {
  const geo::Vec3 dir = point - from;
  const double len = dir.norm();
  const RayHit h = caster_->Cast(from, dir, 1.0, drones);
  if (!h.hit()) return true;
  if (h.cls == PixelClass::kDrone) return false;
  double tol = config_.occlusion_tolerance_m;
  if (h.shape >= 0) tol += caster_->scene().shapes()[h.shape].sway.amplitude_m;
  return h.t * len >= len - tol;
}

double CaptureValidator::TrueOverlap(const CaptureMember& a,
                                     const CaptureMember& b, int object,
                                     const std::vector<Sphere>& others,
                                     const std::set<Face>* faces) const {
  const std::vector<Sphere> not_a = Without(others, a.drone_id);
  const std::vector<Sphere> not_b = Without(others, b.drone_id);
  // True points of `object` on a grid of rays over `m`'s image.
  auto points = [&](const CaptureMember& m, const std::vector<Sphere>& bodies) {
    std::vector<geo::Vec3> out;
    const geo::Vec3 f = m.pose.Forward(), r = m.pose.Right(), d = m.pose.Down();
    const double fx = config_.camera_focal_px;
    for (int j = 0; j < kOverlapRows; ++j) {
      const double y =
          ((j + 0.5) / kOverlapRows - 0.5) * config_.camera_height_px / fx;
      for (int i = 0; i < kOverlapCols; ++i) {
        const double x =
            ((i + 0.5) / kOverlapCols - 0.5) * config_.camera_width_px / fx;
        const geo::Vec3 dir = f + x * r + y * d;
        const RayHit h = caster_->Cast(
            m.pose.position, dir, config_.max_range_m / dir.norm(), bodies);
        if (h.hit() && h.cls != PixelClass::kDrone && h.shape == object &&
            (faces == nullptr || faces->contains(Face{h.wall, h.roof}))) {
          out.push_back(m.pose.position + h.t * dir);
        }
      }
    }
    return out;
  };
  auto seen_share = [&](const std::vector<geo::Vec3>& pts,
                        const CaptureMember& by,
                        const std::vector<Sphere>& bodies) {
    int seen = 0;
    for (const geo::Vec3& q : pts) {
      seen += InImage(Project(by.pose, q, config_), config_) &&
              Visible(by.pose.position, q, bodies);
    }
    return static_cast<double>(seen) / static_cast<double>(pts.size());
  };
  const std::vector<geo::Vec3> pa = points(a, not_a), pb = points(b, not_b);
  if (pa.empty() || pb.empty()) return 0;
  return std::min(seen_share(pa, b, not_b), seen_share(pb, a, not_a));
}

GroupResult CaptureValidator::Evaluate(
    const std::vector<CaptureMember>& members, int k,
    const std::vector<Sphere>& drones, int64_t tick) {
  GroupResult r;
  r.tick = tick;
  if (members.empty()) return r;
  const CaptureRequest& req = members[0].request;
  r.group_id = req.group_id;
  r.planned_delta_px_per_m = req.delta_px_per_m;
  for (const CaptureMember& m : members) r.drone_ids.push_back(m.drone_id);
  r.partition = req.partition;
  r.object_index = NearestObject(caster_->scene(), req.partition);
  auto fail = [&](CaptureOutcome o, std::string reason) {
    r.outcome = o;
    r.reason = std::move(reason);
    return r;
  };

  // 1. The group: k members agreeing on what they capture.
  for (const CaptureMember& m : members) {
    const CaptureRequest& q = m.request;
    bool same =
        q.k == req.k &&
        std::abs(q.delta_px_per_m - req.delta_px_per_m) <=
            1e-6 * req.delta_px_per_m &&
        q.corner_vertex.has_value() == req.corner_vertex.has_value() &&
        (!q.corner_vertex || Near(*q.corner_vertex, *req.corner_vertex));
    for (int i = 0; i < 4 && same; ++i)
      same = Near(q.partition[i], req.partition[i]);
    if (!same) {
      return fail(CaptureOutcome::kInconsistent,
                  absl::StrCat("drone ", m.drone_id, " disagrees with drone ",
                               members[0].drone_id,
                               " on k, partition, corner vertex or delta"));
    }
  }
  if (req.k != k) {
    return fail(
        CaptureOutcome::kInconsistent,
        absl::StrCat("capture.k = ", req.k, " but the mission's k is ", k));
  }
  const int n_members = static_cast<int>(members.size());
  if (n_members < k) {
    return fail(CaptureOutcome::kIncompleteGroup,
                absl::StrCat("got ", n_members, " of k = ", k,
                             " captures at tick ", tick));
  }
  if (n_members > k) {
    return fail(CaptureOutcome::kInconsistent,
                absl::StrCat("got ", n_members, " captures for k = ", k));
  }

  // 2. The true points: where the lead camera's rays through the surface
  // the partition stands for first meet an object of interest, within the
  // tolerance of that surface.
  const PartitionSurface surface(req);
  const std::vector<geo::Vec3> samples =
      surface.Samples(config_.cell_size_m / 2);
  const int n_samples = static_cast<int>(samples.size());
  const CameraPose& lead = members[0].pose;
  std::vector<std::vector<Sphere>> bodies;  // per member, the other drones
  for (const CaptureMember& m : members) {
    bodies.push_back(Without(drones, m.drone_id));
  }
  const std::vector<Shape>& shapes = caster_->scene().shapes();
  const int objects = caster_->scene().object_count();
  const double tol = config_.surface_tolerance_m;
  struct TruePoint {
    geo::Vec3 q;
    RayHit hit;
  };
  std::vector<TruePoint> points;
  Removal off_surface, hidden, outside, low;
  std::map<int, int> hits_per_object;
  for (const geo::Vec3& s : samples) {
    const geo::Vec3 dir = s - lead.position;
    const double len = dir.norm();
    const RayHit h =
        caster_->Cast(lead.position, dir, config_.max_range_m / len, bodies[0]);
    if (!h.hit()) {
      off_surface.Add(members[0].drone_id);
      continue;
    }
    if (h.cls == PixelClass::kDrone) {
      hidden.Add(members[0].drone_id);
      continue;
    }
    const geo::Vec3 q = lead.position + h.t * dir;
    if (h.shape >= 0 && h.shape < objects && surface.Distance(q) <= tol) {
      points.push_back({q, h});
      ++hits_per_object[h.shape];
    } else if (h.t * len < len - tol) {
      hidden.Add(members[0].drone_id);  // something stands in front of it
    } else {
      off_surface.Add(members[0].drone_id);
    }
  }
  int most_hit = -1;
  for (const auto& [shape, hits] : hits_per_object) {
    if (most_hit < 0 || hits > hits_per_object[most_hit]) most_hit = shape;
  }
  if (most_hit >= 0) r.object_index = most_hit;
  auto removals = [&] {
    std::vector<std::string> parts;
    if (off_surface.points > 0) {
      parts.push_back(absl::StrFormat(
          "%d hit no true surface within %.2f m of the partition",
          off_surface.points, tol));
    }
    if (hidden.points > 0) {
      parts.push_back(absl::StrFormat("%d were hidden (first from drone %d)",
                                      hidden.points, hidden.drone_id));
    }
    if (outside.points > 0) {
      parts.push_back(
          absl::StrFormat("%d lay outside an image (first drone %d's)",
                          outside.points, outside.drone_id));
    }
    if (low.points > 0) {
      parts.push_back(absl::StrFormat(
          "%d were seen below the planned %.1f px/m (tolerance %.0f %%, "
          "first by drone %d)",
          low.points, req.delta_px_per_m, 100 * config_.delta_tolerance,
          low.drone_id));
    }
    return absl::StrCat("of ", n_samples, " partition samples ",
                        absl::StrJoin(parts, ", "));
  };
  if (points.empty()) {
    return fail(hidden.points > off_surface.points ? CaptureOutcome::kOccluded
                                                   : CaptureOutcome::kNoSurface,
                removals());
  }

  // 3. Safe distance from the true points, every camera; each of them
  // has some in its image.
  for (const CaptureMember& m : members) {
    double nearest = std::numeric_limits<double>::infinity();
    for (const TruePoint& p : points) {
      nearest = std::min(nearest, (p.q - m.pose.position).norm());
    }
    if (nearest < config_.safe_distance_m - config_.distance_tolerance_m) {
      return fail(
          CaptureOutcome::kTooClose,
          absl::StrFormat("drone %d is %.2f m from the true surface it "
                          "captures, safe distance %.2f m",
                          m.drone_id, nearest, config_.safe_distance_m));
    }
  }

  // A camera that has none of them in its image took a picture of
  // something else.
  for (const CaptureMember& m : members) {
    bool any = false;
    for (size_t i = 0; i < points.size() && !any; ++i) {
      any = InImage(Project(m.pose, points[i].q, config_), config_);
    }
    if (!any) {
      return fail(CaptureOutcome::kOffTarget,
                  absl::StrFormat("none of the %d true points of the "
                                  "partition lies in drone %d's image",
                                  static_cast<int>(points.size()), m.drone_id));
    }
  }

  // 4. Eq. 3 asks neighbouring images to overlap: the cameras in their
  // order along the partition's width (P0 -> P1), each with the next, on
  // the true surface of the object. For k = 3 the outer two need not
  // overlap by half.
  std::vector<size_t> order(members.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  const geo::Vec3 along = (req.partition[1] - req.partition[0]).normalized();
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return along.dot(members[a].pose.position) <
           along.dot(members[b].pose.position);
  });
  std::set<Face> faces;
  for (const TruePoint& p : points) {
    if (p.hit.shape == r.object_index)
      faces.insert(Face{p.hit.wall, p.hit.roof});
  }
  r.min_overlap_fraction = 1;
  for (size_t n = 0; n + 1 < order.size(); ++n) {
    const CaptureMember& a = members[order[n]];
    const CaptureMember& b = members[order[n + 1]];
    const double ov = TrueOverlap(a, b, r.object_index, drones, &faces);
    r.min_overlap_fraction = std::min(r.min_overlap_fraction, ov);
    if (ov < config_.min_overlap_fraction) {
      return fail(CaptureOutcome::kLowOverlap,
                  absl::StrFormat("images of neighbouring drones %d and %d "
                                  "overlap %.0f %% on the true surface, need "
                                  "%.0f %%",
                                  std::min(a.drone_id, b.drone_id),
                                  std::max(a.drone_id, b.drone_id), 100 * ov,
                                  100 * config_.min_overlap_fraction));
    }
  }

  // 5. Each true point: in every image, hidden from no camera, and seen by
  // every camera at the planned resolution. Its cell keeps the lowest true
  // density over the cameras.
  const double min_delta = req.delta_px_per_m * (1 - config_.delta_tolerance);
  const double f = config_.camera_focal_px;
  std::map<CellRef, double> cells;
  for (const TruePoint& p : points) {
    const geo::Vec3 normal = SurfaceNormal(shapes[p.hit.shape], p.hit);
    double lowest = std::numeric_limits<double>::infinity();
    bool ok = true;
    for (size_t i = 0; i < members.size() && ok; ++i) {
      const CaptureMember& m = members[i];
      const Projection pr = Project(m.pose, p.q, config_);
      if (!InImage(pr, config_)) {
        outside.Add(m.drone_id);
        ok = false;
        break;
      }
      if (i > 0 && !Visible(m.pose.position, p.q, bodies[i])) {
        hidden.Add(m.drone_id);
        ok = false;
        break;
      }
      const double density = TrueDensityPxPerM(m.pose, f, p.q, normal);
      const double checked = config_.delta_check == DeltaCheck::kPlanarDepth
                                 ? f / pr.depth_m
                                 : density;
      if (checked < min_delta) {
        low.Add(m.drone_id);
        ok = false;
        break;
      }
      lowest = std::min(lowest, density);
    }
    if (!ok) continue;
    CellRef cell;
    if (!coverage_->Locate(p.hit, p.q, &cell)) continue;
    auto [it, inserted] = cells.emplace(cell, lowest);
    if (!inserted) it->second = std::min(it->second, lowest);
  }
  if (cells.empty()) {
    CaptureOutcome o = CaptureOutcome::kOffTarget;
    int most = outside.points;
    if (hidden.points > most)
      o = CaptureOutcome::kOccluded, most = hidden.points;
    if (low.points > most) o = CaptureOutcome::kLowResolution;
    return fail(o, removals());
  }
  double weighted = 0;
  for (const auto& [cell, delta] : cells) {
    const double area = coverage_->CellAreaM2(cell);
    r.newly_covered_m2 += coverage_->Mark(cell, delta);
    r.covered_m2 += area;
    weighted += area * delta;
  }
  r.achieved_delta_px_per_m = weighted / r.covered_m2;
  r.outcome = CaptureOutcome::kValid;
  return r;
}

}  // namespace simcov::world
