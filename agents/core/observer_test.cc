#include "agents/core/observer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <vector>

#include "agents/core/nav/testing/synthetic_frames.h"

namespace simcov::agent {
namespace {

class FakeHost : public Observer::Host {
 public:
  ComputeRequest MakeComputeRequest(RequestId request, ObjectId id,
                                    const geo::ObjectModel& model,
                                    int parallel_teams) const override {
    ComputeRequest r;
    r.request_id = request;
    r.object_id = id;
    r.model = model;
    r.parallel_teams = parallel_teams;
    return r;
  }
  void ObjectPlanned(ObjectId id, const geo::ObjectModel&,
                     const ConstellationPlan& plan) override {
    planned_id = id;
    planned = plan;
  }
  std::optional<ObjectId> planned_id;
  std::optional<ConstellationPlan> planned;
};

// A round object of radius kRadiusM and height kHeightM at the origin, and
// a drone that flies the observer's setpoints exactly (turning at once),
// with a depth frame every fourth tick.
constexpr double kRadiusM = 5;
constexpr double kHeightM = 10;

struct Sim {
  Sim()
      : ctx(MakeConfig()),
        roles(ctx.config,
              [this] {
                return RoleMachine::Activity{.observing = observer.observing()};
              }),
        nav(ctx),
        observer(ctx, roles, nav, host) {
    ctx.tick = 0;
    ctx.self.position_m = geo::Vec3(-25, 0, 6);
  }
  static Config MakeConfig() {
    Config c;
    c.id = 3;
    c.area_min_m = geo::Vec2(-100, -100);
    c.area_max_m = geo::Vec2(100, 100);
    return c;
  }

  // What the camera sees of the object now.
  PerceptionResult Frame() const {
    PerceptionResult p;
    p.tick = ctx.tick;
    p.camera_position_m = ctx.self.position_m;
    p.camera_yaw_rad = ctx.self.yaw_rad;
    const geo::Vec2 pos = Xy(ctx.self.position_m);
    const geo::Vec2 u = pos.normalized();
    const geo::Vec2 face = u * kRadiusM;
    const double z = std::min(ctx.self.position_m.z(), kHeightM);
    Detection d;
    d.distance_m = pos.norm() - kRadiusM;
    d.bearing_rad = Wrap(std::atan2(-u.y(), -u.x()) - ctx.self.yaw_rad);
    d.face_position_m = geo::Vec3(face.x(), face.y(), z);
    d.pixel_count = 1000;
    for (double a : {-0.2, 0.0, 0.2}) {
      const double b = std::atan2(u.y(), u.x()) + a;
      d.points_m.emplace_back(kRadiusM * std::cos(b), kRadiusM * std::sin(b),
                              z);
    }
    p.detections.push_back(d);
    return p;
  }

  // One tick: a frame every fourth tick, the observer's step, the motion.
  TickOutput Tick(bool frames = true) {
    TickOutput out;
    ctx.out = &out;
    if (frames && ctx.tick % 4 == 0) {
      const PerceptionResult p = Frame();
      std::vector<const Detection*> objects = {&p.detections.front()};
      observer.OnObjects(objects, p);
    }
    if (observer.observing()) observer.Step();
    ctx.out = nullptr;
    ctx.self.position_m += out.setpoint.velocity_mps * ctx.config.tick_s;
    ctx.self.yaw_rad = out.setpoint.yaw_rad;
    ++ctx.tick;
    return out;
  }

  // Ticks (with frames) until the observer asks Abstract.
  std::optional<AbstractRequest> UntilAbstractRequest() {
    for (int i = 0; i < 20000; ++i) {
      const TickOutput out = Tick();
      if (!out.abstract_requests.empty()) return out.abstract_requests[0];
    }
    return std::nullopt;
  }
  // Abstract's answer, between ticks; what the observer sent on it.
  TickOutput Deliver(const AbstractResult& r) {
    TickOutput out;
    ctx.out = &out;
    observer.OnAbstractResult(r);
    ctx.out = nullptr;
    return out;
  }

  AgentContext ctx;
  FakeHost host;
  RoleMachine roles;
  Motion nav;
  Observer observer;
};

const ObjectAnnouncement* FindAnnouncement(const TickOutput& out) {
  for (const Envelope& e : out.outbox) {
    if (const auto* a = std::get_if<ObjectAnnouncement>(&e.payload)) return a;
  }
  return nullptr;
}

TEST(ObserverTest, AnUnknownObjectIsAnnouncedAndObserved) {
  Sim sim;
  const TickOutput out = sim.Tick();
  ASSERT_TRUE(sim.observer.observing());
  EXPECT_EQ(*sim.observer.object_id(), 3 * kObjectIdStride + 1);
  EXPECT_EQ(sim.roles.role(), Role::kObserve);
  ASSERT_EQ(out.role_changes.size(), 1u);
  EXPECT_EQ(out.role_changes[0].to, Role::kObserve);
  const ObjectAnnouncement* a = FindAnnouncement(out);
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(a->object_id, 3 * kObjectIdStride + 1);
  EXPECT_EQ(a->detected_tick, 0);
  EXPECT_FALSE(a->withdrawn);
  EXPECT_FALSE(a->model.has_value());
  // It flies towards the face.
  EXPECT_GT(out.setpoint.velocity_mps.x(), 0);
}

TEST(ObserverTest, AnObjectAlreadyKnownIsNotObservedAgain) {
  Sim sim;
  KnownObject k;
  k.id = 2 * kObjectIdStride + 1;
  k.center_m = geo::Vec2(0, 0);
  k.radius_m = kRadiusM;
  sim.ctx.known[k.id] = k;
  sim.Tick();
  EXPECT_FALSE(sim.observer.observing());
  EXPECT_EQ(sim.roles.role(), Role::kExplore);
}

TEST(ObserverTest, AsksAbstractOnlyAfterAClosedLoopAndTheAscent) {
  Sim sim;
  double swept = 0;
  double last =
      std::atan2(sim.ctx.self.position_m.y(), sim.ctx.self.position_m.x());
  std::optional<AbstractRequest> request;
  double min_range = 1e9, max_range = 0;
  for (int i = 0; i < 20000 && !request; ++i) {
    const TickOutput out = sim.Tick();
    const geo::Vec2 pos = Xy(sim.ctx.self.position_m);
    const double now = std::atan2(pos.y(), pos.x());
    swept += Wrap(now - last);
    last = now;
    if (std::abs(swept) > 0.5) {  // on the loop
      min_range = std::min(min_range, pos.norm() - kRadiusM);
      max_range = std::max(max_range, pos.norm() - kRadiusM);
    }
    if (!out.abstract_requests.empty()) request = out.abstract_requests[0];
  }
  ASSERT_TRUE(request.has_value());
  // A full turn around the object, at about the wall distance.
  EXPECT_GE(std::abs(swept), 2 * kPi - 0.35);
  EXPECT_GT(min_range, 6 - 1.5);
  EXPECT_LT(max_range, 6 + 1.5);
  // Above the roof by more than 1 m: the camera looks over it.
  EXPECT_GT(sim.ctx.self.position_m.z(), kHeightM + 1);
  EXPECT_EQ(request->object_id, 3 * kObjectIdStride + 1);
  EXPECT_GT(request->samples.size(), 100u);

  // The model comes back: announced with it, and Compute is asked.
  AbstractResult model;
  model.request_id = request->request_id;
  model.ok = true;
  model.model.footprint = {{-5, -5}, {5, -5}, {5, 5}, {-5, 5}};
  model.model.height_m = kHeightM;
  const TickOutput out = sim.Deliver(model);
  const ObjectAnnouncement* a = FindAnnouncement(out);
  ASSERT_NE(a, nullptr);
  ASSERT_TRUE(a->model.has_value());
  EXPECT_EQ(a->model->footprint.size(), 4u);
  std::optional<ComputeRequest> compute;
  for (int i = 0; i < 10 && !compute; ++i) {
    const TickOutput o = sim.Tick(/*frames=*/false);
    if (!o.compute_requests.empty()) compute = o.compute_requests[0];
  }
  ASSERT_TRUE(compute.has_value());
  EXPECT_EQ(compute->parallel_teams, 1);
  EXPECT_EQ(compute->model.footprint.size(), 4u);

  // The plan comes back: once at the cruise altitude, Algorithm 1 has it.
  ComputeResult plan;
  plan.request_id = compute->request_id;
  plan.ok = true;
  plan.plan.partitions.resize(3);
  EXPECT_FALSE(sim.observer.OnComputeResult(ComputeResult{}));
  EXPECT_TRUE(sim.observer.OnComputeResult(plan));
  for (int i = 0; i < 2000 && sim.observer.observing(); ++i) {
    sim.Tick(/*frames=*/false);
  }
  EXPECT_FALSE(sim.observer.observing());
  ASSERT_TRUE(sim.host.planned_id.has_value());
  EXPECT_EQ(*sim.host.planned_id, 3 * kObjectIdStride + 1);
  EXPECT_EQ(sim.host.planned->partitions.size(), 3u);
  EXPECT_NEAR(sim.ctx.self.position_m.z(), 6, 0.5);
  EXPECT_EQ(sim.roles.role(), Role::kExplore);
}

TEST(ObserverTest, AnObserverHighAboveTheCruiseAltitudeComesDownFirst) {
  // Back from a capture 8 m higher up, the drone sees the object on its
  // way down: it descends where it is and approaches only near the loop's
  // altitude, so that it never crosses the roof on the way.
  Sim sim;
  sim.ctx.self.position_m.z() = 14;
  const TickOutput first = sim.Tick();
  ASSERT_TRUE(sim.observer.observing());
  EXPECT_LT(first.setpoint.velocity_mps.z(), 0);
  bool approached = false;
  for (int i = 0; i < 200 && !approached; ++i) {
    const TickOutput out = sim.Tick();
    approached = out.setpoint.velocity_mps.head<2>().norm() > 0.5;
    if (approached) {
      EXPECT_LT(sim.ctx.self.position_m.z(), 6 + 1.5 + 0.3);
    } else {
      EXPECT_NEAR(sim.ctx.self.position_m.x(), -25, 1e-9);
    }
  }
  EXPECT_TRUE(approached);
}

TEST(ObserverTest, AnObserverThatCannotComeDownGivesUp) {
  // Above a roof its map knows, the descent is refused: the observation is
  // withdrawn within seconds and the drone explores on (off the roof).
  Sim sim;
  for (const nav::MapFrame& f :
       nav::testing::Survey({nav::testing::Box(-30, -5, -20, 5, 10)},
                            geo::Vec2(-60, -60), geo::Vec2(60, 60), 30)) {
    sim.nav.OnFrame(f);
  }
  sim.ctx.self.position_m.z() = 14;
  bool gave_up = false;
  for (int i = 0; i < 100 && !gave_up; ++i) {
    const TickOutput out = sim.Tick();
    gave_up = FindAnnouncement(out) && FindAnnouncement(out)->withdrawn;
  }
  EXPECT_TRUE(gave_up);
  EXPECT_FALSE(sim.observer.observing());
  EXPECT_EQ(sim.roles.role(), Role::kExplore);
  EXPECT_GT(sim.ctx.self.position_m.z(), 10 + 3);
  // Up there it does not start again at the next frame...
  for (int i = 0; i < 8; ++i) sim.Tick();
  EXPECT_FALSE(sim.observer.observing());
  // ... but once it is back at the cruise altitude.
  sim.ctx.self.position_m = geo::Vec3(-25, 12, 6);
  for (int i = 0; i < 8; ++i) sim.Tick();
  EXPECT_TRUE(sim.observer.observing());
}

TEST(ObserverTest, SamplesTheServiceRefusesEndTheObservation) {
  // Abstract answers that the loop's samples cannot make a model: asking
  // again with the same samples would never end, so the object is
  // withdrawn and the drone explores on.
  Sim sim;
  const std::optional<AbstractRequest> request = sim.UntilAbstractRequest();
  ASSERT_TRUE(request.has_value());
  AbstractResult refused;
  refused.request_id = request->request_id;
  refused.rejected = true;
  const TickOutput out = sim.Deliver(refused);
  EXPECT_FALSE(sim.observer.observing());
  EXPECT_EQ(sim.roles.role(), Role::kExplore);
  const ObjectAnnouncement* a = FindAnnouncement(out);
  ASSERT_NE(a, nullptr);
  EXPECT_TRUE(a->withdrawn);
  EXPECT_FALSE(sim.ctx.known.contains(request->object_id));
}

TEST(ObserverTest, AFailedAbstractCallIsAskedAgain) {
  Sim sim;
  const std::optional<AbstractRequest> request = sim.UntilAbstractRequest();
  ASSERT_TRUE(request.has_value());
  AbstractResult failed;  // the call itself failed (a timeout, say)
  failed.request_id = request->request_id;
  sim.Deliver(failed);
  EXPECT_TRUE(sim.observer.observing());
  std::optional<AbstractRequest> again;
  const int ticks = sim.ctx.config.Ticks(sim.ctx.config.service_retry_s) + 10;
  for (int i = 0; i < ticks && !again; ++i) {
    const TickOutput o = sim.Tick(/*frames=*/false);
    if (!o.abstract_requests.empty()) again = o.abstract_requests[0];
  }
  ASSERT_TRUE(again.has_value());
  EXPECT_NE(again->request_id, request->request_id);
  EXPECT_EQ(again->samples.size(), request->samples.size());
}

TEST(ObserverTest, ALoopStartedOffTheWallDistanceClosesAfterAFullTurn) {
  // The wall following starts 0.5 m from the wall (the drone came too
  // close): the loop at the wall distance never passes there again, and
  // it closes a little past one full turn.
  Sim sim;
  sim.ctx.self.position_m = geo::Vec3(-5.5, 0, 6);
  double swept = 0;
  double last = kPi;
  std::optional<int> asked_at;
  for (int i = 0; i < 20000 && !asked_at; ++i) {
    const TickOutput out = sim.Tick();
    const geo::Vec2 pos = Xy(sim.ctx.self.position_m);
    const double now = std::atan2(pos.y(), pos.x());
    swept += Wrap(now - last);
    last = now;
    if (!out.abstract_requests.empty()) asked_at = i;
  }
  ASSERT_TRUE(asked_at.has_value());
  EXPECT_GE(std::abs(swept), 2 * kPi - 0.35);
  EXPECT_LT(std::abs(swept), 2 * kPi + 1.0);
}

TEST(ObserverTest, AWallLostForGoodEndsTheLoopAtTheTimeout) {
  // On the loop, the camera stops showing the object (the drone drifted
  // over the roof, say): the observer turns to find the wall, and once
  // observe_timeout_s has passed it climbs on with what it has.
  Sim sim;
  double swept = 0;
  double last =
      std::atan2(sim.ctx.self.position_m.y(), sim.ctx.self.position_m.x());
  int64_t started = -1;
  for (int i = 0; i < 20000 && started < 0; ++i) {
    sim.Tick();
    const geo::Vec2 pos = Xy(sim.ctx.self.position_m);
    const double now = std::atan2(pos.y(), pos.x());
    swept += Wrap(now - last);
    last = now;
    if (std::abs(swept) > 0.5) started = sim.ctx.tick;
  }
  ASSERT_GE(started, 0);
  const int64_t timeout =
      sim.ctx.config.Ticks(sim.ctx.config.observe_timeout_s);
  bool climbing = false;
  int64_t climbing_at = -1;
  for (int i = 0; i < timeout + 100 && !climbing; ++i) {
    const TickOutput out = sim.Tick(/*frames=*/false);
    climbing =
        out.setpoint.velocity_mps.z() > 0.9 * sim.ctx.config.climb_speed_mps;
    climbing_at = sim.ctx.tick;
  }
  EXPECT_TRUE(climbing);
  EXPECT_TRUE(sim.observer.observing());
  // Not before the timeout (counted from the observation's start).
  EXPECT_GT(climbing_at - started, timeout / 2);
}

TEST(ObserverTest, AnEarlierAnnouncementOfTheSameObjectWins) {
  Sim sim;
  for (int i = 0; i < 10; ++i) sim.Tick();
  ASSERT_TRUE(sim.observer.observing());
  const ObjectId mine = *sim.observer.object_id();
  ObjectAnnouncement theirs;
  theirs.object_id = 5 * kObjectIdStride + 1;
  theirs.detected_tick = -20;  // before this drone's detection
  theirs.center_m = geo::Vec2(1, 0);
  theirs.radius_m = kRadiusM;
  TickOutput out;
  sim.ctx.out = &out;
  sim.observer.OnAnnouncement(5, theirs);
  sim.ctx.out = nullptr;
  EXPECT_FALSE(sim.observer.observing());
  EXPECT_EQ(sim.roles.role(), Role::kExplore);
  const ObjectAnnouncement* a = FindAnnouncement(out);
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(a->object_id, mine);
  EXPECT_TRUE(a->withdrawn);
  EXPECT_FALSE(sim.ctx.known.contains(mine));
  EXPECT_TRUE(sim.ctx.known.contains(theirs.object_id));
}

TEST(ObserverTest, ALaterAnnouncementDoesNotStopTheObservation) {
  Sim sim;
  for (int i = 0; i < 10; ++i) sim.Tick();
  ObjectAnnouncement theirs;
  theirs.object_id = 5 * kObjectIdStride + 1;
  theirs.detected_tick = 5;  // after this drone's detection at tick 0
  theirs.center_m = geo::Vec2(1, 0);
  theirs.radius_m = kRadiusM;
  TickOutput out;
  sim.ctx.out = &out;
  sim.observer.OnAnnouncement(5, theirs);
  sim.ctx.out = nullptr;
  EXPECT_TRUE(sim.observer.observing());
  EXPECT_EQ(FindAnnouncement(out), nullptr);
}

TEST(ObserverTest, ADetectionLostBeforeTheWallIsAbandoned) {
  Sim sim;
  sim.Tick();
  ASSERT_TRUE(sim.observer.observing());
  // No frame for 3 s (60 ticks) and a little more.
  int ticks = 0;
  while (sim.observer.observing() && ticks < 200) {
    sim.Tick(/*frames=*/false);
    ++ticks;
  }
  EXPECT_FALSE(sim.observer.observing());
  EXPECT_GT(ticks, 60);
  EXPECT_LE(ticks, 62);
}

}  // namespace
}  // namespace simcov::agent
