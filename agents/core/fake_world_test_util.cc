#include "agents/core/fake_world_test_util.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "agents/core/nav/testing/synthetic_frames.h"

namespace simcov::agent::testing {
namespace {

constexpr double kHalfHfov = std::numbers::pi / 6;  // 30 degrees
const double kTanHalfVfov = 540.0 / 1662.8;

double Wrap(double a) { return std::remainder(a, 2 * std::numbers::pi); }

// Entry distance of the ray p + t d into the rectangle, or +inf.
double RayBox(const geo::Vec2& p, const geo::Vec2& d, const Box& b) {
  double t0 = 0, t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 2; ++a) {
    if (std::abs(d[a]) < 1e-12) {
      if (p[a] < b.min_m[a] || p[a] > b.max_m[a]) {
        return std::numeric_limits<double>::infinity();
      }
      continue;
    }
    double ta = (b.min_m[a] - p[a]) / d[a];
    double tb = (b.max_m[a] - p[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 <= t1 ? t0 : std::numeric_limits<double>::infinity();
}

bool InsideBox(const geo::Vec2& p, const Box& b, double margin) {
  return p.x() > b.min_m.x() - margin && p.x() < b.max_m.x() + margin &&
         p.y() > b.min_m.y() - margin && p.y() < b.max_m.y() + margin;
}

geo::ObjectModel AbstractSamples(const std::vector<DepthSample>& samples) {
  geo::ObjectModel m;
  if (samples.empty()) return m;
  geo::Vec2 lo(1e18, 1e18), hi(-1e18, -1e18);
  for (const auto& s : samples) {
    lo = lo.cwiseMin(s.surface_point_m.head<2>());
    hi = hi.cwiseMax(s.surface_point_m.head<2>());
    m.height_m = std::max(m.height_m, s.surface_point_m.z());
  }
  m.footprint = {lo, {hi.x(), lo.y()}, hi, {lo.x(), hi.y()}};
  m.walls = geo::WallsFromFootprint(m.footprint, m.height_m);
  return m;
}

ConstellationPlan PlanFor(const geo::ObjectModel& model, int k,
                          int parallel_teams,
                          const std::vector<int>& wall_indices) {
  ConstellationPlan plan;
  plan.k = k;
  plan.parallel_teams = parallel_teams;
  const double distance = parallel_teams <= 1 ? 8 : parallel_teams == 2 ? 7 : 6;
  plan.delta_px_per_m = 1662.8 / distance;
  const double baseline = 4;
  const double max_len = 12;
  int id = 0;
  for (size_t w = 0; w < model.walls.size(); ++w) {
    if (!wall_indices.empty() &&
        std::find(wall_indices.begin(), wall_indices.end(),
                  static_cast<int>(w)) == wall_indices.end()) {
      continue;
    }
    const geo::Wall& wall = model.walls[w];
    const int parts =
        std::max(1, static_cast<int>(std::ceil(wall.LengthM() / max_len)));
    const geo::Vec2 dir = wall.Direction();
    const geo::Vec2 normal = wall.OutwardNormal();
    const double z = std::max(3.0, wall.height_m / 2);
    for (int p = 0; p < parts; ++p) {
      Partition part;
      part.id = id++;
      part.surface_index = static_cast<int>(w);
      const geo::Vec2 a = wall.start + dir * (wall.LengthM() * p / parts);
      const geo::Vec2 b = wall.start + dir * (wall.LengthM() * (p + 1) / parts);
      part.corners_m = {geo::Vec3(a.x(), a.y(), 0), geo::Vec3(b.x(), b.y(), 0),
                        geo::Vec3(b.x(), b.y(), wall.height_m),
                        geo::Vec3(a.x(), a.y(), wall.height_m)};
      const geo::Vec2 mid = 0.5 * (a + b) + normal * distance;
      for (int i = 0; i < k; ++i) {
        const double off = (i - (k - 1) / 2.0) * baseline;
        const geo::Vec2 xy = mid + dir * off;
        Viewpoint v;
        v.position_m = geo::Vec3(xy.x(), xy.y(), z);
        v.yaw_rad = std::atan2(-normal.y(), -normal.x());
        part.viewpoints.push_back(v);
      }
      plan.partitions.push_back(std::move(part));
    }
  }
  return plan;
}

}  // namespace

FakeWorld::FakeWorld(const WorldOptions& options, std::vector<Box> boxes,
                     const Config& base, int num_agents, int num_drones)
    : options_(options),
      boxes_(std::move(boxes)),
      base_(base),
      num_agents_(num_agents),
      num_drones_(num_drones),
      rng_(options.seed) {
  const int cols = static_cast<int>(std::ceil(std::sqrt(num_drones)));
  for (DroneId id = 1; id <= num_drones; ++id) {
    DroneState s;
    const int i = id - 1;
    s.position_m = geo::Vec3((i % cols) * 4.0 - 2.0 * (cols - 1),
                             (i / cols) * 4.0 - 2.0 * (cols - 1), 0.5);
    states_[id] = s;
    if (id <= num_agents) {
      Config c = base;
      c.id = id;
      c.num_drones = num_drones;
      agents_[id] = std::make_unique<Agent>(c);
    }
  }
}

void FakeWorld::SetScriptedPosition(DroneId id, const geo::Vec3& p) {
  states_[id].position_m = p;
}

void FakeWorld::Inject(DroneId from, DroneId to, Payload payload) {
  Envelope e{from, to, tick_, std::move(payload)};
  if (to == 0) {
    for (DroneId r = 1; r <= num_drones_; ++r) {
      if (r != from)
        in_flight_.push_back({tick_ + options_.latency_ticks, r, e});
    }
  } else {
    in_flight_.push_back({tick_ + options_.latency_ticks, to, e});
  }
}

std::vector<Envelope> FakeWorld::TakeFor(DroneId scripted) {
  std::vector<Envelope> out;
  out.swap(scripted_inbox_[scripted]);
  return out;
}

void FakeWorld::Route(const Envelope& e) {
  sent_.push_back(e);
  std::uniform_real_distribution<double> u(0, 1);
  for (DroneId r = 1; r <= num_drones_; ++r) {
    if (r == e.from || (e.to != 0 && e.to != r)) continue;
    if (drop && drop(e, r)) continue;
    if (options_.loss > 0 && u(rng_) < options_.loss) continue;
    in_flight_.push_back({tick_ + options_.latency_ticks, r, e});
  }
}

PerceptionResult FakeWorld::Perceive(DroneId id) const {
  const DroneState& s = states_.at(id);
  PerceptionResult r;
  r.tick = tick_;
  r.camera_position_m = s.position_m;
  r.camera_yaw_rad = s.yaw_rad;
  r.free_distance_ahead_m = std::numeric_limits<double>::infinity();
  // With roof_points the camera takes the pitch the drone commanded;
  // without, it stays level.
  double pitch = 0;
  if (auto it = setpoints_.find(id);
      options_.roof_points && it != setpoints_.end()) {
    pitch = it->second.camera_pitch_rad;
  }
  r.camera_pitch_rad = pitch;
  const bool level = std::abs(pitch) < 0.2;
  const geo::Vec2 p = s.position_m.head<2>();
  // Rays every 2 degrees across the horizontal field of view; the nearest
  // hit of each box is its detection (nearest pixel of the cluster).
  for (const Box& b : boxes_) {
    const double above = s.position_m.z() - b.height_m;
    const bool over = InsideBox(p, b, 0);
    if (over && !(options_.roof_points && above > 0)) continue;
    double best_t = std::numeric_limits<double>::infinity();
    double best_bearing = 0;
    std::vector<geo::Vec3> hits;  // one surface point per ray, at eye level
    for (int i = -15; level && !over && i <= 15; ++i) {
      const double bearing = i * kHalfHfov / 15;
      const geo::Vec2 dir(std::cos(s.yaw_rad + bearing),
                          std::sin(s.yaw_rad + bearing));
      const double t = RayBox(p, dir, b);
      if (t < best_t) {
        best_t = t;
        best_bearing = bearing;
      }
      if (t <= options_.camera_range_m) {
        const geo::Vec2 q = p + t * dir;
        hits.emplace_back(q.x(), q.y(), std::min(s.position_m.z(), b.height_m));
      }
      if (std::abs(i) <= 3 && b.height_m + 0.5 > s.position_m.z() &&
          t <= options_.camera_range_m) {
        r.free_distance_ahead_m = std::min(r.free_distance_ahead_m, t);
      }
    }
    // The roof, from above: rays at five elevations across the vertical
    // field of view, those below the horizon.
    std::vector<geo::Vec3> roof;
    double roof_t = std::numeric_limits<double>::infinity();
    double roof_bearing = 0;
    const double half_vfov = std::atan(kTanHalfVfov);
    for (int i = -15; options_.roof_points && above > 0 && i <= 15; ++i) {
      const double bearing = i * kHalfHfov / 15;
      const geo::Vec2 dir(std::cos(s.yaw_rad + bearing),
                          std::sin(s.yaw_rad + bearing));
      for (int j = -2; j <= 2; ++j) {
        const double elevation = pitch + half_vfov * j / 2;
        if (elevation > -0.01) continue;
        const double t = above / std::tan(-elevation);
        const geo::Vec2 q = p + t * dir;
        if (std::hypot(t, above) > options_.camera_range_m ||
            !InsideBox(q, b, 0)) {
          continue;
        }
        roof.emplace_back(q.x(), q.y(), b.height_m);
        if (std::hypot(t, above) < roof_t) {
          roof_t = std::hypot(t, above);
          roof_bearing = bearing;
        }
      }
    }
    const bool wall_seen =
        std::isfinite(best_t) && best_t <= options_.camera_range_m &&
        s.position_m.z() <= b.height_m + best_t * kTanHalfVfov;
    if (!wall_seen && roof.empty()) continue;
    geo::Vec3 face;
    if (wall_seen) {
      const geo::Vec2 f =
          p + best_t * geo::Vec2(std::cos(s.yaw_rad + best_bearing),
                                 std::sin(s.yaw_rad + best_bearing));
      face = geo::Vec3(f.x(), f.y(), std::min(s.position_m.z(), b.height_m));
      hits.insert(hits.end(), roof.begin(), roof.end());
    } else {
      hits = roof;
      best_t = roof_t;
      best_bearing = roof_bearing;
      face = *std::min_element(roof.begin(), roof.end(),
                               [&](const geo::Vec3& a, const geo::Vec3& c) {
                                 return (a - s.position_m).norm() <
                                        (c - s.position_m).norm();
                               });
    }
    Detection det;
    det.cls = b.obstacle ? DetectionClass::kObstacle : DetectionClass::kObject;
    det.distance_m = best_t;
    det.bearing_rad = best_bearing;
    det.face_position_m = face;
    det.pixel_count = static_cast<int>(1e5 / (best_t * best_t + 1)) + 100;
    if (!b.obstacle) det.points_m = std::move(hits);  // as perception does
    r.detections.push_back(det);
  }
  // The depth frame's map points, as perception gives them: the camera at
  // the pitch the drone commanded, every fourth pixel.
  std::vector<nav::testing::Prism> scene;
  scene.reserve(boxes_.size());
  for (const Box& b : boxes_) {
    scene.push_back(nav::testing::Box(b.min_m.x(), b.min_m.y(), b.max_m.x(),
                                      b.max_m.y(), b.height_m));
  }
  double map_pitch = 0;
  if (auto it = setpoints_.find(id); it != setpoints_.end()) {
    map_pitch = it->second.camera_pitch_rad;
  }
  r.map_frame = nav::testing::Render(
      scene,
      {.position_m = s.position_m,
       .yaw_rad = s.yaw_rad,
       .pitch_rad = map_pitch},
      {.max_range_m = options_.camera_range_m, .stride_px = 4}, tick_);
  return r;
}

void FakeWorld::Integrate(DroneId id, const MotionSetpoint& sp) {
  DroneState& s = states_[id];
  const double dt = base_.tick_s;
  geo::Vec3 want = sp.velocity_mps;
  if (sp.mode == MotionSetpoint::Mode::kPosition) {
    want = 1.2 * (sp.position_m - s.position_m);
    if (want.norm() > 3) want *= 3 / want.norm();
  }
  if (want.norm() > options_.max_speed_mps) {
    want *= options_.max_speed_mps / want.norm();
  }
  geo::Vec3 dv = want - s.velocity_mps;
  const double max_dv = options_.max_accel_mps2 * dt;
  if (dv.norm() > max_dv) dv *= max_dv / dv.norm();
  s.velocity_mps += dv;
  s.position_m += s.velocity_mps * dt;
  s.position_m.z() = std::max(0.5, s.position_m.z());
  const double dyaw = Wrap(sp.yaw_rad - s.yaw_rad);
  const double max_yaw = 2.0 * dt;
  s.yaw_rad = Wrap(s.yaw_rad + std::max(-max_yaw, std::min(max_yaw, dyaw)));
}

int FakeWorld::BoxOf(const geo::Polygon& footprint) const {
  geo::Vec2 c = geo::Vec2::Zero();
  for (const auto& v : footprint) c += v;
  c /= static_cast<double>(std::max<size_t>(1, footprint.size()));
  int best = -1;
  double best_d = 1e18;
  for (size_t i = 0; i < boxes_.size(); ++i) {
    const double d = (0.5 * (boxes_[i].min_m + boxes_[i].max_m) - c).norm();
    if (d < best_d) {
      best_d = d;
      best = static_cast<int>(i);
    }
  }
  return best;
}

void FakeWorld::Step() {
  // Deliveries due now, in (sent tick, sender) order.
  std::vector<Delivery> due;
  std::vector<Delivery> later;
  for (auto& d : in_flight_) {
    (d.due_tick <= tick_ ? due : later).push_back(std::move(d));
  }
  in_flight_.swap(later);
  std::stable_sort(due.begin(), due.end(),
                   [](const Delivery& a, const Delivery& b) {
                     return a.envelope.sent_tick != b.envelope.sent_tick
                                ? a.envelope.sent_tick < b.envelope.sent_tick
                                : a.envelope.from < b.envelope.from;
                   });
  std::map<DroneId, std::vector<Envelope>> inbox;
  for (auto& d : due) {
    if (!states_[d.to].alive) continue;
    if (d.to > num_agents_) {
      scripted_inbox_[d.to].push_back(std::move(d.envelope));
    } else {
      inbox[d.to].push_back(std::move(d.envelope));
    }
  }

  std::map<GroupId, std::vector<std::pair<DroneId, CaptureCommand>>> groups;
  for (DroneId id = 1; id <= num_agents_; ++id) {
    if (!states_[id].alive) continue;
    TickInput in;
    in.tick = tick_;
    in.time_s = time_s();
    in.self = states_[id];
    auto take_due = [&](auto& queue, auto& target) {
      for (auto it = queue.begin(); it != queue.end();) {
        if (it->first <= tick_) {
          target.push_back(std::move(it->second));
          it = queue.erase(it);
        } else {
          ++it;
        }
      }
    };
    std::vector<PerceptionResult> frames;
    take_due(perceptions_[id], frames);
    if (!frames.empty()) in.perception = frames.back();
    take_due(abstracts_[id], in.abstract_results);
    take_due(computes_[id], in.compute_results);
    take_due(checks_[id], in.capture_checks);
    in.shutters.swap(shutters_[id]);
    in.inbox = std::move(inbox[id]);

    TickOutput out = agents_[id]->Step(in);
    if (on_output) on_output(id, out);
    setpoints_[id] = out.setpoint;
    if (out.done) {
      done_.insert(id);
    } else {
      done_.erase(id);
    }
    for (Envelope& e : out.outbox) {
      e.sent_tick = tick_;
      Route(e);
    }
    if (out.perceive) perceptions_[id].push_back({tick_ + 1, Perceive(id)});
    for (const auto& r : out.abstract_requests) {
      AbstractResult res;
      res.request_id = r.request_id;
      res.model = AbstractSamples(r.samples);
      res.ok = res.model.footprint.size() >= 3;
      res.rejected = !res.ok;
      abstracts_[id].push_back({tick_ + options_.service_delay_ticks, res});
    }
    for (const auto& r : out.compute_requests) {
      compute_requests_.push_back(r);
      ComputeResult res;
      res.request_id = r.request_id;
      res.ok = true;
      res.plan = PlanFor(r.model, r.k, r.parallel_teams, r.wall_indices);
      std::vector<PlanRecord>& records = plans_[r.object_id];
      if (r.wall_indices.empty()) {
        records = {{res.plan, 0}};
      } else {
        int offset = 0;
        for (const PlanRecord& rec : records) {
          for (const Partition& p : rec.plan.partitions) {
            offset = std::max(offset, rec.id_offset + p.id + 1);
          }
        }
        records.push_back({res.plan, offset});
      }
      object_box_[r.object_id] = BoxOf(r.model.footprint);
      computes_[id].push_back({tick_ + options_.service_delay_ticks, res});
    }
    if (out.capture) {
      groups[out.capture->group_id].push_back({id, *out.capture});
      images_[id][out.capture->group_id] = {states_[id], *out.capture};
      shutters_[id].push_back({out.capture->group_id, tick_});
    }
    // The drone's own check: the image shows the partition when the drone
    // was at its viewpoint, facing it.
    for (const CaptureCheckRequest& r : out.capture_check_requests) {
      CaptureCheckResult res;
      res.request_id = r.request_id;
      res.group_id = r.group_id;
      auto image = images_[id].find(r.group_id);
      if (image != images_[id].end()) {
        const Viewpoint& vp = image->second.command.viewpoint;
        res.ok =
            (image->second.state.position_m - vp.position_m).norm() <=
                options_.capture_tolerance_m &&
            std::abs(Wrap(image->second.state.yaw_rad - vp.yaw_rad)) <= 0.3 &&
            !(fail_check && fail_check(id, image->second.command));
        res.matched_fraction = res.ok ? 1 : 0;
      }
      failed_checks_ += !res.ok;
      checks_[id].push_back({tick_ + 2, res});
    }
  }

  // Simultaneous captures: k members, same tick, each at its viewpoint.
  for (const auto& [group, members] : groups) {
    bool ok = static_cast<int>(members.size()) == base_.k;
    for (const auto& [id, c] : members) {
      ok = ok && (states_[id].position_m - c.viewpoint.position_m).norm() <=
                     options_.capture_tolerance_m;
    }
    if (ok) {
      ++successful_captures_;
      captured_[members.front().second.object_id].insert(
          members.front().second.partition_id);
    }
  }

  CheckInvariants();
  for (DroneId id = 1; id <= num_agents_; ++id) {
    if (states_[id].alive) Integrate(id, setpoints_[id]);
  }
  // Collisions and separation (world truth).
  for (DroneId a = 1; a <= num_agents_; ++a) {
    if (!states_[a].alive) continue;
    const geo::Vec3& p = states_[a].position_m;
    for (const Box& b : boxes_) {
      if (p.z() < b.height_m && InsideBox(p.head<2>(), b, 0.3)) ++collisions_;
    }
    for (DroneId c = a + 1; c <= num_agents_; ++c) {
      if (!states_[c].alive) continue;
      if ((states_[c].position_m - p).norm() < 3.0 && p.z() > 1) {
        ++separation_violations_;
      }
    }
  }
  ++tick_;
}

void FakeWorld::CheckInvariants() {
  std::map<std::pair<ObjectId, int>, TeamId> held;
  bool any = false;
  for (DroneId id = 1; id <= num_agents_; ++id) {
    if (!states_[id].alive) continue;
    const auto h = agents_[id]->holding();
    if (!h) continue;
    any = true;
    for (int pid : h->partition_ids) {
      auto [it, inserted] = held.try_emplace({h->object_id, pid}, h->team_id);
      if (!inserted && it->second != h->team_id) ++double_holdings_;
    }
  }
  holding_ticks_ += any;
}

int FakeWorld::covered_boxes() const {
  std::set<int> covered;
  for (const auto& [object, records] : plans_) {
    auto it = captured_.find(object);
    if (it == captured_.end() || records.empty()) continue;
    // Every wall of the full plan, with all partitions of one of its plans
    // captured.
    std::set<int> walls;
    for (const Partition& p : records.front().plan.partitions) {
      walls.insert(p.surface_index);
    }
    bool all = true;
    for (int w : walls) {
      bool wall_covered = false;
      for (const PlanRecord& rec : records) {
        bool planned = false, captured = true;
        for (const Partition& p : rec.plan.partitions) {
          if (p.surface_index != w) continue;
          planned = true;
          captured = captured && it->second.contains(rec.id_offset + p.id);
        }
        wall_covered = wall_covered || (planned && captured);
      }
      all = all && wall_covered;
    }
    if (all) covered.insert(object_box_.at(object));
  }
  int n = 0;
  for (size_t i = 0; i < boxes_.size(); ++i) {
    n += !boxes_[i].obstacle && covered.contains(static_cast<int>(i));
  }
  return n;
}

bool FakeWorld::AllDone() const {
  bool any = false;
  for (DroneId id = 1; id <= num_agents_; ++id) {
    if (!states_.at(id).alive) continue;
    any = true;
    if (!done_.contains(id)) return false;
  }
  return any;
}

bool FakeWorld::AllCovered() const {
  int targets = 0;
  for (const Box& b : boxes_) targets += !b.obstacle;
  return covered_boxes() == targets;
}

}  // namespace simcov::agent::testing
