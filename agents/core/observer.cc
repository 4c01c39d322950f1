#include "agents/core/observer.h"

#include <cmath>
#include <utility>

namespace simcov::agent {
namespace {

// The ascent ends when the object's visible face lies this far below the
// camera for three frames: the camera looks over the roof, m.
constexpr double kRoofClearanceM = 1.0;
// An observer whose motion the map holds below this fraction of what it
// asks is held back; approaching, for this long it starts following the
// wall from where it is; following, its loop widens at this rate (after a
// second) up to this much, and narrows back at this fraction of the rate.
constexpr double kHeldFraction = 0.3;
constexpr double kHeldApproachS = 2;
constexpr double kWidenMps = 1;
constexpr double kMaxWidenM = 14;
constexpr double kUnwidenRate = 0.2;
// A loop is closed this short of a full turn near its start, or this much
// past a full turn anywhere, rad.
constexpr double kLoopSlackRad = 0.35;
// An observer more than this above the cruise altitude (back from a
// capture, say) comes down before it approaches: flying towards the object
// on the way down would cross its roof, m. If the map refuses the descent
// for this long, the observation is given up, s.
constexpr double kHighAboveCruiseM = 1.5;
constexpr double kHighHeldS = 2;

}  // namespace

Observer::Observer(AgentContext& ctx, RoleMachine& roles, Motion& motion,
                   Host& host)
    : ctx_(ctx),
      config_(ctx.config),
      roles_(roles),
      motion_(motion),
      host_(host) {}

std::optional<ObjectId> Observer::object_id() const {
  if (!observation_) return std::nullopt;
  return observation_->object_id;
}

void Observer::SetRole(Role role) {
  roles_.Set(role, ctx_.tick, ctx_.out ? &ctx_.out->role_changes : nullptr);
}

void Observer::OnObjects(const std::vector<const Detection*>& objects,
                         const PerceptionResult& p) {
  if (observation_) {
    Observation& o = *observation_;
    const KnownObject& k = ctx_.known[o.object_id];
    const Detection* best = nullptr;
    for (const Detection* d : objects) {
      const geo::Vec2 f = Xy(d->face_position_m);
      if ((f - o.face_m).norm() <=
              config_.association_margin_m + 2 * config_.wall_distance_m ||
          (f - k.center_m).norm() <=
              k.radius_m + config_.association_margin_m) {
        best = d;
        break;
      }
    }
    if (best) {
      o.face_m = Xy(best->face_position_m);
      o.distance_m = best->distance_m;
      o.bearing_world_rad = Wrap(p.camera_yaw_rad + best->bearing_rad);
      o.seen_tick = ctx_.tick;
      o.misses = 0;
      // The camera has cleared the roof when what it sees of the object
      // (the roof and the wall below it) lies below it.
      if (best->face_position_m.z() <
          p.camera_position_m.z() - kRoofClearanceM) {
        ++o.above;
      } else {
        o.above = 0;
      }
      if (o.phase == Phase::kCircle || o.phase == Phase::kAscend) {
        o.samples.push_back({p.camera_position_m, best->face_position_m});
        for (const geo::Vec3& q : best->points_m) {
          o.samples.push_back({p.camera_position_m, q});
        }
      }
    } else {
      ++o.misses;
    }
    return;
  }
  if (wait_for_cruise_ &&
      ctx_.self.position_m.z() - config_.cruise_altitude_m <=
          kHighAboveCruiseM) {
    wait_for_cruise_ = false;
  }
  if (!roles_.CanStartObserving() || wait_for_cruise_) return;
  for (const Detection* d : objects) {
    if (ctx_.Associate(Xy(d->face_position_m))) continue;
    Start(*d, p);
    return;
  }
}

void Observer::OnAbstractResult(const AbstractResult& r) {
  if (!observation_ || observation_->phase != Phase::kAbstract ||
      observation_->request_id != r.request_id) {
    return;
  }
  if (r.rejected) {
    // What the loop gathered cannot make a model (the drone flew above the
    // roof, say): the object is left to be found again.
    Abandon();
    return;
  }
  if (!r.ok || r.model.footprint.size() < 3) {
    observation_->retry_tick =
        ctx_.tick + config_.Ticks(config_.service_retry_s);
    observation_->request_id = 0;
    return;
  }
  observation_->model = r.model;
  KnownObject& k = ctx_.known[observation_->object_id];
  k.has_model = true;
  k.model = r.model;
  Extent(r.model.footprint, k.center_m, k.radius_m);
  motion_.SetFootprint(observation_->object_id, r.model.footprint,
                       r.model.height_m);
  AnnounceOwn(/*withdrawn=*/false);
  observation_->phase = Phase::kCompute;
  observation_->request_id = 0;
  observation_->retry_tick = ctx_.tick;
}

bool Observer::OnComputeResult(const ComputeResult& r) {
  if (!observation_ || observation_->phase != Phase::kCompute ||
      observation_->request_id != r.request_id) {
    return false;
  }
  if (!r.ok) {
    observation_->retry_tick =
        ctx_.tick + config_.Ticks(config_.service_retry_s);
    observation_->request_id = 0;
    return true;
  }
  observation_->plan = r.plan;
  return true;
}

void Observer::Announce() {
  if (observation_) AnnounceOwn(/*withdrawn=*/false);
}

void Observer::AnnounceOwn(bool withdrawn) {
  const ObjectId id = observation_->object_id;
  ObjectAnnouncement a;
  a.object_id = id;
  a.withdrawn = withdrawn;
  if (auto it = ctx_.known.find(id); it != ctx_.known.end()) {
    a.detected_tick = it->second.detected_tick;
    a.center_m = it->second.center_m;
    a.radius_m = it->second.radius_m;
  }
  if (observation_->model.footprint.size() >= 3) a.model = observation_->model;
  ctx_.Broadcast(a, /*loopback=*/false);
}

void Observer::Start(const Detection& d, const PerceptionResult& p) {
  Observation o;
  o.object_id =
      static_cast<ObjectId>(config_.id) * kObjectIdStride + next_object_seq_++;
  o.detected_tick = ctx_.tick;
  o.start_tick = ctx_.tick;
  o.face_m = Xy(d.face_position_m);
  o.distance_m = d.distance_m;
  o.bearing_world_rad = Wrap(p.camera_yaw_rad + d.bearing_rad);
  o.seen_tick = ctx_.tick;
  KnownObject k;
  k.id = o.object_id;
  k.detected_tick = ctx_.tick;
  k.center_m = o.face_m;
  ctx_.known[o.object_id] = k;
  observation_ = std::move(o);
  SetRole(Role::kObserve);
  AnnounceOwn(/*withdrawn=*/false);
}

void Observer::Finish() {
  const ObjectId id = observation_->object_id;
  const geo::ObjectModel model = std::move(observation_->model);
  const ConstellationPlan plan = std::move(*observation_->plan);
  observation_.reset();
  SetRole(Role::kExplore);  // Alg. 1 line 8: explore between rounds
  host_.ObjectPlanned(id, model, plan);
}

void Observer::Abandon() {
  const ObjectId id = observation_->object_id;
  AnnounceOwn(/*withdrawn=*/true);
  ctx_.known.erase(id);
  observation_.reset();
  SetRole(Role::kExplore);
}

void Observer::OnAnnouncement(DroneId from, const ObjectAnnouncement& m) {
  if (from == config_.id) return;
  if (m.withdrawn) {
    ctx_.known.erase(m.object_id);
    ctx_.covered.erase(m.object_id);
    return;
  }
  if (m.covered) ctx_.covered.insert(m.object_id);
  KnownObject& k = ctx_.known[m.object_id];
  k.id = m.object_id;
  k.detected_tick = m.detected_tick;
  k.center_m = m.center_m;
  k.radius_m = m.radius_m;
  k.announced_tick = ctx_.tick;
  k.announced_by = from;
  k.released = m.released;
  if (m.model) {
    k.has_model = true;
    k.model = m.model;
    motion_.SetFootprint(m.object_id, m.model->footprint, m.model->height_m);
  }
  // One object is observed once: the earlier detection keeps it.
  if (observation_ && observation_->object_id != m.object_id) {
    const KnownObject& mine = ctx_.known[observation_->object_id];
    const double gap = (mine.center_m - m.center_m).norm();
    const bool same =
        gap <= mine.radius_m + m.radius_m + config_.association_margin_m;
    const bool earlier = std::pair(m.detected_tick, AnnouncerOf(m.object_id)) <
                         std::pair(observation_->detected_tick, config_.id);
    if (same && earlier) Abandon();
  }
}

void Observer::Step() {
  Observation& o = *observation_;
  const geo::Vec2 pos = Xy(ctx_.self.position_m);
  const double b = o.bearing_world_rad;
  const geo::Vec2 u(std::cos(b), std::sin(b));
  const double seen_ago_s =
      static_cast<double>(ctx_.tick - o.seen_tick) * config_.tick_s;
  MotionSetpoint& sp = ctx_.out->setpoint;
  sp.mode = MotionSetpoint::Mode::kVelocity;
  sp.yaw_rad = b;
  geo::Vec3 v = geo::Vec3::Zero();
  const double z_err = config_.cruise_altitude_m - ctx_.self.position_m.z();
  const double timeout_ticks = config_.Ticks(config_.observe_timeout_s);

  switch (o.phase) {
    case Phase::kApproach: {
      if (seen_ago_s > 3) {  // lost it before reaching it
        Abandon();
        sp = motion_.Hover();
        return;
      }
      const double gap = o.distance_m - config_.wall_distance_m;
      v.z() = Clamp(z_err, -config_.climb_speed_mps, config_.climb_speed_mps);
      if (z_err < -kHighAboveCruiseM) break;  // down first, where it is
      // Something between the drone and the wall (a pole) holds it back:
      // follow the wall from here.
      if (std::abs(gap) < 1.0 || gap < 0 || o.held_s > kHeldApproachS) {
        o.held_s = 0;
        o.phase = Phase::kCircle;
        o.loop_start_m = pos;
        o.swept_rad = 0;
        o.last_bearing_rad = b;
      }
      v.head<2>() = u * Clamp(0.8 * gap, -config_.follow_speed_mps,
                              config_.cruise_speed_mps);
      break;
    }
    case Phase::kCircle: {
      // Wall following at a fixed distance, object on the left, camera on
      // the wall: counter-clockwise around the object.
      o.swept_rad += Wrap(b - o.last_bearing_rad);
      o.last_bearing_rad = b;
      // Round in observe_timeout_s or not at all: an observer that lost the
      // wall for good (above the roof, say) climbs and abstracts what it has.
      const bool timed_out = ctx_.tick - o.start_tick > timeout_ticks;
      if (seen_ago_s > 1.0 && !timed_out) {
        // The wall turned away (a corner): turn towards it to find it.
        sp.yaw_rad = Wrap(ctx_.self.yaw_rad + 0.6 * config_.tick_s * 20);
        v.z() = Clamp(z_err, -config_.climb_speed_mps, config_.climb_speed_mps);
        break;
      }
      const geo::Vec2 tangent(u.y(), -u.x());
      // Held back by something near the wall: the loop widens (up to
      // kMaxWidenM) until the way round is clear, and narrows again.
      const double gap =
          o.distance_m - config_.wall_distance_m -
          std::min(kMaxWidenM, kWidenMps * std::max(0.0, o.held_s - 1));
      v.head<2>() = tangent * config_.follow_speed_mps +
                    u * Clamp(0.8 * gap, -config_.follow_speed_mps,
                              config_.follow_speed_mps);
      v.z() = Clamp(z_err, -config_.climb_speed_mps, config_.climb_speed_mps);
      // Round once, back where the loop started; or, when it started off
      // the loop (the approach held back by peers, say), round once and a
      // little more.
      const double swept = std::abs(o.swept_rad);
      const bool closed =
          (swept >= 2 * kPi - kLoopSlackRad &&
           (pos - o.loop_start_m).norm() <= config_.loop_close_m) ||
          swept >= 2 * kPi + kLoopSlackRad;
      if (closed || timed_out) {
        o.phase = Phase::kAscend;
        o.misses = 0;
        o.above = 0;
        o.ascent_start_m = pos;
      }
      break;
    }
    case Phase::kAscend: {
      // Climb beside the wall until the camera no longer sees the object at
      // its own height: the object is gone from view, or only its roof and
      // the wall below are seen. The horizontal position stays where the
      // loop closed (the range to the roof is no wall distance).
      v.head<2>() = motion_.HoldHorizontal(o.ascent_start_m);
      v.z() = config_.climb_speed_mps;
      if (o.misses >= 3 || o.above >= 3 ||
          ctx_.self.position_m.z() >= config_.max_altitude_m) {
        o.ascent_altitude_m = ctx_.self.position_m.z();
        o.phase = Phase::kAbstract;
        o.retry_tick = ctx_.tick;
      }
      break;
    }
    case Phase::kAbstract:
    case Phase::kCompute: {
      // Back down to cruise altitude beside the wall, where the ascent
      // started, before leaving, so that exploring never starts above a
      // roof.
      v.head<2>() = motion_.HoldHorizontal(o.ascent_start_m);
      v.z() = Clamp(z_err, -config_.climb_speed_mps, config_.climb_speed_mps);
      if (o.plan && std::abs(z_err) < 0.5) {
        Finish();
        sp = motion_.Steer(v, sp.yaw_rad);
        return;
      }
      if (o.request_id == 0 && ctx_.tick >= o.retry_tick) {
        o.request_id = ctx_.NewRequestId();
        if (o.phase == Phase::kAbstract) {
          ctx_.out->abstract_requests.push_back(
              {o.request_id, o.object_id, o.samples});
        } else {
          ctx_.out->compute_requests.push_back(
              host_.MakeComputeRequest(o.request_id, o.object_id, o.model, 1));
        }
      }
      break;
    }
  }
  // Kept clear of peers and of what the map shows.
  sp = motion_.Steer(v, sp.yaw_rad);
  if (o.phase == Phase::kApproach && z_err < -kHighAboveCruiseM) {
    // Coming down to the loop's altitude: above a roof the map refuses it.
    o.high_held_s =
        sp.velocity_mps.z() > 0.5 * v.z() ? o.high_held_s + config_.tick_s : 0;
    if (o.high_held_s > kHighHeldS) {
      wait_for_cruise_ = true;
      Abandon();
      sp = motion_.Hover();
      return;
    }
  }
  const double wanted = v.head<2>().norm();
  if (wanted > 0.5 &&
      sp.velocity_mps.head<2>().norm() < kHeldFraction * wanted) {
    o.held_s += config_.tick_s;
  } else {
    o.held_s = std::max(0.0, o.held_s - kUnwidenRate * config_.tick_s);
  }
  // Keep the extent estimate current for peers' association.
  if (!o.samples.empty() && o.phase != Phase::kCompute) {
    std::vector<geo::Vec2> pts;
    pts.reserve(o.samples.size());
    for (const auto& s : o.samples) pts.push_back(Xy(s.surface_point_m));
    KnownObject& k = ctx_.known[o.object_id];
    if (!k.has_model) Extent(pts, k.center_m, k.radius_m);
  }
}

}  // namespace simcov::agent
