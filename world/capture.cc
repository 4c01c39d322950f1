#include "world/capture.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace simcov::world {
namespace {

// The object of interest whose footprint is nearest the partition's centre
// (horizontally), -1 when there is none: whom a group that fails before
// its samples are cast was meant for.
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

double PolygonArea(const std::vector<geo::Vec2>& p) {
  return p.size() < 3 ? 0 : std::abs(geo::SignedArea(p));
}

// Sutherland-Hodgman: `subject` clipped by the convex counter-clockwise
// polygon `clip`.
std::vector<geo::Vec2> ClipConvex(std::vector<geo::Vec2> subject,
                                  const std::vector<geo::Vec2>& clip) {
  for (size_t i = 0; i < clip.size() && !subject.empty(); ++i) {
    const geo::Vec2 a = clip[i], b = clip[(i + 1) % clip.size()];
    auto side = [&](const geo::Vec2& p) {
      return (b.x() - a.x()) * (p.y() - a.y()) -
             (b.y() - a.y()) * (p.x() - a.x());
    };
    std::vector<geo::Vec2> out;
    for (size_t j = 0; j < subject.size(); ++j) {
      const geo::Vec2 p = subject[j], q = subject[(j + 1) % subject.size()];
      const double sp = side(p), sq = side(q);
      if (sp >= 0) out.push_back(p);
      if ((sp >= 0) != (sq >= 0)) {
        out.push_back(p + (q - p) * (sp / (sp - sq)));
      }
    }
    subject = std::move(out);
  }
  return subject;
}

bool Near(const geo::Vec3& a, const geo::Vec3& b) {
  return (a - b).norm() <= 1e-6 * std::max(1.0, a.norm());
}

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

CaptureValidator::CaptureValidator(const RayCaster* caster,
                                   CoverageMap* coverage,
                                   const WorldConfig& config)
    : caster_(caster), coverage_(coverage), config_(config) {}

double CaptureValidator::Overlap(
    const CameraPose& a, const CameraPose& b,
    const std::array<geo::Vec3, 4>& partition) const {
  const geo::Vec3 o = partition[0];
  const geo::Vec3 e1 = (partition[1] - o).normalized();
  const geo::Vec3 n = (partition[1] - o).cross(partition[3] - o).normalized();
  const geo::Vec3 e2 = n.cross(e1);
  auto footprint = [&](const CameraPose& pose) {
    const double hx = config_.camera_width_px / 2 / config_.camera_focal_px;
    const double hy = config_.camera_height_px / 2 / config_.camera_focal_px;
    std::vector<geo::Vec2> poly;
    for (auto [sx, sy] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
      const geo::Vec3 dir =
          pose.Forward() + sx * hx * pose.Right() + sy * hy * pose.Down();
      const double den = n.dot(dir);
      double t = std::abs(den) > 1e-12 ? n.dot(o - pose.position) / den : -1;
      geo::Vec3 p;
      if (t <= 0 || t * dir.norm() > config_.max_range_m) {
        // The corner ray misses the plane within range: use the point at
        // range, projected onto the plane.
        p = pose.position + dir * (config_.max_range_m / dir.norm());
        p -= n * n.dot(p - o);
      } else {
        p = pose.position + t * dir;
      }
      poly.emplace_back((p - o).dot(e1), (p - o).dot(e2));
    }
    return geo::MakeCounterClockwise(poly);
  };
  const std::vector<geo::Vec2> fa = footprint(a), fb = footprint(b);
  const double area = std::max(PolygonArea(fa), PolygonArea(fb));
  if (area <= 0) return 0;
  return PolygonArea(ClipConvex(fa, fb)) / area;
}

GroupResult CaptureValidator::Evaluate(
    const std::vector<CaptureMember>& members, int64_t tick) {
  GroupResult r;
  r.tick = tick;
  if (members.empty()) return r;
  const CaptureRequest& req = members[0].request;
  r.group_id = req.group_id;
  for (const CaptureMember& m : members) r.drone_ids.push_back(m.drone_id);
  r.partition = req.partition;
  r.object_index = NearestObject(caster_->scene(), req.partition);
  auto fail = [&](CaptureOutcome o, std::string reason) {
    r.outcome = o;
    r.reason = std::move(reason);
    return r;
  };
  for (const CaptureMember& m : members) {
    const CaptureRequest& q = m.request;
    bool same =
        q.k == req.k && std::abs(q.delta_px_per_m - req.delta_px_per_m) <=
                            1e-6 * req.delta_px_per_m;
    for (int i = 0; i < 4 && same; ++i)
      same = Near(q.partition[i], req.partition[i]);
    if (!same) {
      return fail(
          CaptureOutcome::kInconsistent,
          absl::StrCat("drone ", m.drone_id, " disagrees with drone ",
                       members[0].drone_id, " on k, partition or delta"));
    }
  }
  const int n_members = static_cast<int>(members.size());
  if (n_members < req.k) {
    return fail(CaptureOutcome::kIncompleteGroup,
                absl::StrCat("got ", n_members, " of k = ", req.k,
                             " captures at tick ", tick));
  }
  if (n_members > req.k) {
    return fail(CaptureOutcome::kInconsistent,
                absl::StrCat("got ", n_members, " captures for k = ", req.k));
  }
  const std::array<geo::Vec3, 4>& P = req.partition;
  const geo::Vec3 U = P[1] - P[0], V = P[3] - P[0];
  const double min_delta = req.delta_px_per_m * (1 - config_.delta_tolerance);
  // Safe distance: closest point of the partition to each camera.
  const double uu = U.dot(U), uv = U.dot(V), vv = V.dot(V);
  const double det = uu * vv - uv * uv;
  for (const CaptureMember& m : members) {
    const geo::Vec3 rel = m.pose.position - P[0];
    const double ru = rel.dot(U), rv = rel.dot(V);
    const double a = std::clamp((vv * ru - uv * rv) / det, 0.0, 1.0);
    const double b = std::clamp((uu * rv - uv * ru) / det, 0.0, 1.0);
    const double d = (P[0] + a * U + b * V - m.pose.position).norm();
    if (d < config_.safe_distance_m - config_.distance_tolerance_m) {
      return fail(CaptureOutcome::kTooClose,
                  absl::StrFormat("drone %d is %.2f m from the partition, "
                                  "safe distance %.2f m",
                                  m.drone_id, d, config_.safe_distance_m));
    }
  }
  // Sample points at half the cell size, so every cell gets a sample.
  const double step = config_.cell_size_m / 2;
  const int nu =
      std::clamp(static_cast<int>(std::ceil(U.norm() / step)), 1, 400);
  const int nv =
      std::clamp(static_cast<int>(std::ceil(V.norm() / step)), 1, 400);
  std::vector<geo::Vec3> samples;
  samples.reserve(static_cast<size_t>(nu) * nv);
  for (int j = 0; j < nv; ++j) {
    for (int i = 0; i < nu; ++i) {
      samples.push_back(P[0] + U * ((i + 0.5) / nu) + V * ((j + 0.5) / nv));
    }
  }
  const std::vector<Shape>& shapes = caster_->scene().shapes();
  auto visible = [&](const geo::Vec3& from, const geo::Vec3& to) {
    const geo::Vec3 dir = to - from;
    const double len = dir.norm();
    const RayHit h = caster_->Cast(from, dir, 1.0);
    if (!h.hit()) return true;
    double tol = config_.occlusion_tolerance_m;
    if (h.shape >= 0) tol += shapes[h.shape].sway.amplitude_m;
    return h.t * len >= len - tol;
  };
  double achieved = std::numeric_limits<double>::infinity();
  for (const CaptureMember& m : members) {
    int outside = 0, occluded = 0;
    for (const geo::Vec3& s : samples) {
      const Projection pr = Project(m.pose, s, config_);
      if (!InImage(pr, config_)) {
        ++outside;
        continue;
      }
      achieved = std::min(achieved, config_.camera_focal_px / pr.depth_m);
      if (!visible(m.pose.position, s)) ++occluded;
    }
    if (outside > 0) {
      return fail(CaptureOutcome::kOffTarget,
                  absl::StrFormat("%d of %d partition samples lie outside "
                                  "drone %d's image",
                                  outside, static_cast<int>(samples.size()),
                                  m.drone_id));
    }
    if (occluded > 0) {
      return fail(CaptureOutcome::kOccluded,
                  absl::StrFormat("%d of %d partition samples are hidden "
                                  "from drone %d",
                                  occluded, static_cast<int>(samples.size()),
                                  m.drone_id));
    }
  }
  r.achieved_delta_px_per_m = achieved;
  if (achieved < min_delta) {
    return fail(CaptureOutcome::kLowResolution,
                absl::StrFormat("resolution %.1f px/m is below the planned "
                                "%.1f px/m (tolerance %.0f %%)",
                                achieved, req.delta_px_per_m,
                                100 * config_.delta_tolerance));
  }
  // Eq. 3 asks neighbouring images to overlap: the cameras in their order
  // along the partition's width (P0 -> P1), each with the next. For k = 2
  // that is the one pair; for k = 3 the outer two need not overlap by half.
  std::vector<size_t> order(members.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  const geo::Vec3 along = U.normalized();
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return along.dot(members[a].pose.position) <
           along.dot(members[b].pose.position);
  });
  r.min_overlap_fraction = 1;
  for (size_t n = 0; n + 1 < order.size(); ++n) {
    const CaptureMember& a = members[order[n]];
    const CaptureMember& b = members[order[n + 1]];
    const double ov = Overlap(a.pose, b.pose, P);
    r.min_overlap_fraction = std::min(r.min_overlap_fraction, ov);
    if (ov < config_.min_overlap_fraction) {
      return fail(CaptureOutcome::kLowOverlap,
                  absl::StrFormat("images of neighbouring drones %d and %d "
                                  "overlap %.0f %%, need %.0f %%",
                                  std::min(a.drone_id, b.drone_id),
                                  std::max(a.drone_id, b.drone_id), 100 * ov,
                                  100 * config_.min_overlap_fraction));
    }
  }
  // The surfaces behind the partition, seen by every camera at the planned
  // resolution, are covered.
  const CameraPose& lead = members[0].pose;
  int on_object = 0;
  std::map<int, int> hits_per_object;
  std::vector<std::pair<RayHit, geo::Vec3>> to_mark;
  for (const geo::Vec3& s : samples) {
    const geo::Vec3 dir = s - lead.position;
    const RayHit h =
        caster_->Cast(lead.position, dir, config_.max_range_m / dir.norm());
    if (!h.hit() || h.shape < 0 || h.shape >= caster_->scene().object_count()) {
      continue;
    }
    ++on_object;
    ++hits_per_object[h.shape];
    const geo::Vec3 q = lead.position + h.t * dir;
    bool ok = true;
    for (const CaptureMember& m : members) {
      const Projection pr = Project(m.pose, q, config_);
      if (!InImage(pr, config_) ||
          config_.camera_focal_px / pr.depth_m < min_delta ||
          (&m != &members[0] && !visible(m.pose.position, q))) {
        ok = false;
        break;
      }
    }
    if (ok) to_mark.emplace_back(h, q);
  }
  int most_hit = -1;
  for (const auto& [shape, hits] : hits_per_object) {
    if (most_hit < 0 || hits > hits_per_object[most_hit]) most_hit = shape;
  }
  if (most_hit >= 0) r.object_index = most_hit;
  if (on_object == 0) {
    return fail(CaptureOutcome::kNoSurface,
                "no object of interest lies behind the partition");
  }
  for (const auto& [h, q] : to_mark)
    r.newly_covered_m2 += coverage_->Mark(h, q);
  r.outcome = CaptureOutcome::kValid;
  return r;
}

}  // namespace simcov::world
