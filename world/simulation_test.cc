#include "world/simulation.h"

#include <gtest/gtest.h>

#include <cmath>

namespace simcov::world {
namespace {

ScenarioSpec WallScenario() {
  ScenarioSpec s;
  s.source = "test";
  ObjectSpec box;
  box.id = "box";
  box.footprint = geo::BoxFootprint({30, 0}, {10, 40}, 0);
  box.height_m = 20;
  s.objects.push_back(box);
  return s;
}

// A mission of m drones with k = min(2, m).
std::unique_ptr<Simulation> Make(const ScenarioSpec& s, int m,
                                 WorldConfig config = {}) {
  absl::StatusOr<std::unique_ptr<Simulation>> sim =
      Simulation::Create(s, m, 7, config);
  EXPECT_TRUE(sim.ok()) << sim.status();
  if (!sim.ok()) return nullptr;
  EXPECT_TRUE((*sim)->SetMissionK(std::min(2, m)).ok());
  return *std::move(sim);
}

// The groups scored in the last Step.
std::vector<GroupResult> LastGroups(const Simulation& sim) {
  std::vector<GroupResult> out;
  for (const GroupResult& r : sim.capture_log()) {
    if (r.tick == sim.tick() - 1) out.push_back(r);
  }
  return out;
}

DroneCommand GoTo(const Simulation& sim, const geo::Vec3& p, double yaw = 0) {
  return DroneCommand{sim.tick(), Setpoint::GoTo(p, yaw), std::nullopt};
}

// Flies both drones to the stereo pair in front of the wall (see
// capture_test.cc): 10 m from x = 25, 4 m apart, at z = 10.
void FlyToPair(Simulation& sim) {
  for (int i = 0; i < 300; ++i) {
    sim.Step({{1, GoTo(sim, {15, -2, 10})}, {2, GoTo(sim, {15, 2, 10})}});
  }
}

CaptureRequest Request() {
  CaptureRequest r;
  r.group_id = "box/wall-3/p0";
  r.partition = {geo::Vec3(25, 3.5, 7), geo::Vec3(25, -3.5, 7),
                 geo::Vec3(25, -3.5, 13), geo::Vec3(25, 3.5, 13)};
  r.delta_px_per_m = 160;
  r.k = 2;
  return r;
}

TEST(SimulationTest, SpawnGridKeepsTheSafeDistance) {
  auto sim = Make(WallScenario(), 8);
  for (int i = 1; i <= 8; ++i) {
    for (int j = i + 1; j <= 8; ++j) {
      EXPECT_GE((sim->drone(i).position_m - sim->drone(j).position_m).norm(),
                3);
    }
    EXPECT_NEAR(sim->drone(i).position_m.z(), 2, 1e-12);
  }
}

TEST(SimulationTest, CapturesOfOneGroupMustShareATick) {
  auto sim = Make(WallScenario(), 2);
  FlyToPair(*sim);
  ASSERT_LT((sim->drone(1).position_m - geo::Vec3(15, -2, 10)).norm(), 1e-3);
  // Wrong tick: drone 1 now, drone 2 one tick later. Both fail.
  DroneCommand c1 = GoTo(*sim, {15, -2, 10});
  c1.capture = Request();
  c1.capture->group_id = "alone-1";
  sim->Step({{1, c1}, {2, GoTo(*sim, {15, 2, 10})}});
  ASSERT_EQ(LastGroups(*sim).size(), 1u);
  EXPECT_EQ(LastGroups(*sim)[0].outcome, CaptureOutcome::kIncompleteGroup);
  EXPECT_EQ(LastGroups(*sim)[0].drone_ids, std::vector<int>{1});
  // An id used at an earlier tick is refused whatever became of its group:
  // the refusal must not tell the drone how the world scored it.
  DroneCommand reuse = GoTo(*sim, {15, 2, 10});
  reuse.capture = Request();
  reuse.capture->group_id = "alone-1";
  const absl::Status used = sim->ValidateCommand(2, reuse);
  EXPECT_EQ(used.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(used.message().find("used at an earlier tick"), std::string::npos)
      << used;
  DroneCommand c2 = GoTo(*sim, {15, 2, 10});
  c2.capture = Request();
  c2.capture->group_id = "alone-2";
  sim->Step({{1, GoTo(*sim, {15, -2, 10})}, {2, c2}});
  ASSERT_EQ(LastGroups(*sim).size(), 1u);
  EXPECT_EQ(LastGroups(*sim)[0].outcome, CaptureOutcome::kIncompleteGroup);
  EXPECT_EQ(LastGroups(*sim)[0].drone_ids, std::vector<int>{2});
  EXPECT_EQ(sim->coverage().OverallFraction(), 0);
  // Same tick: valid, cells marked.
  c1 = GoTo(*sim, {15, -2, 10});
  c1.capture = Request();
  c2 = GoTo(*sim, {15, 2, 10});
  c2.capture = Request();
  sim->Step({{1, c1}, {2, c2}});
  ASSERT_EQ(LastGroups(*sim).size(), 1u);
  const GroupResult valid = LastGroups(*sim)[0];
  EXPECT_EQ(valid.outcome, CaptureOutcome::kValid) << valid.reason;
  EXPECT_GT(sim->coverage().ObjectFraction(0), 0);
  EXPECT_EQ(valid.object_id, sim->scene().shapes()[0].id);
  EXPECT_EQ(valid.partition[2], Request().partition[2]);
  EXPECT_EQ(valid.planned_delta_px_per_m, 160);
  EXPECT_NEAR(valid.achieved_delta_px_per_m, 1662.8 / 10, 0.5);
  EXPECT_EQ(sim->Stats().groups_valid, 1);
  EXPECT_EQ(sim->Stats().groups_invalid, 2);
  // Nor one whose group was valid, with the same message.
  c1 = GoTo(*sim, {15, -2, 10});
  c1.capture = Request();
  const absl::Status again = sim->ValidateCommand(1, c1);
  EXPECT_EQ(again.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(again.message().find("used at an earlier tick"), std::string::npos);
}

TEST(SimulationTest, CameraPitchOfTheCommandIsUsedForCaptures) {
  auto sim = Make(WallScenario(), 2);
  FlyToPair(*sim);
  // Both cameras looking straight down cannot see the wall partition.
  DroneCommand c1 = GoTo(*sim, {15, -2, 10});
  c1.capture = Request();
  c1.camera_pitch = -M_PI / 2;
  DroneCommand c2 = GoTo(*sim, {15, 2, 10});
  c2.capture = Request();
  c2.camera_pitch = -M_PI / 2;
  sim->Step({{1, c1}, {2, c2}});
  ASSERT_EQ(LastGroups(*sim).size(), 1u);
  EXPECT_EQ(LastGroups(*sim)[0].outcome, CaptureOutcome::kOffTarget);
  // The capture images were taken looking down all the same.
  ASSERT_NE(sim->CaptureImage(1, sim->tick() - 1), nullptr);
  EXPECT_EQ(sim->CaptureImage(1, sim->tick() - 1)->pose.pitch, -M_PI / 2);
  // Level again (the pitch persists until changed): valid.
  c1 = GoTo(*sim, {15, -2, 10});
  c1.capture = Request();
  c1.capture->group_id = "level";
  c1.camera_pitch = 0;
  c2 = GoTo(*sim, {15, 2, 10});
  c2.capture = c1.capture;
  c2.camera_pitch = 0;
  sim->Step({{1, c1}, {2, c2}});
  ASSERT_EQ(LastGroups(*sim).size(), 1u);
  EXPECT_EQ(LastGroups(*sim)[0].outcome, CaptureOutcome::kValid)
      << LastGroups(*sim)[0].reason;
}

TEST(SimulationTest, InvalidCommandIsHeldAndReported) {
  auto sim = Make(WallScenario(), 1);
  DroneCommand bad{sim->tick(), Setpoint::Velocity({std::nan(""), 0, 0}, 0),
                   std::nullopt};
  const geo::Vec3 before = sim->drone(1).position_m;
  sim->Step({{1, bad}});
  EXPECT_EQ(sim->last_command_status(1).code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(sim->drone(1).position_m, before);
  DroneCommand late = GoTo(*sim, {0, 0, 5});
  late.tick = sim->tick() - 1;
  sim->Step({{1, late}});
  EXPECT_EQ(
      sim->last_command_status(1).message(),
      absl::StrCat("tick must be ", sim->tick() - 1, ", got ", late.tick));
}

TEST(SimulationTest, CollisionsAndSeparationAreCounted) {
  auto sim = Make(WallScenario(), 2);
  // Drone 1 flies into the wall at x = 25 and stops at it.
  for (int i = 0; i < 300; ++i) {
    sim->Step({{1, DroneCommand{sim->tick(), Setpoint::Velocity({5, 0, 0.5}, 0),
                                std::nullopt}},
               {2, GoTo(*sim, {2, -30, 2})}});
  }
  MissionStats st = sim->Stats();
  const int separation_before = st.separation_violations;
  EXPECT_EQ(st.collisions, 1);
  EXPECT_EQ(st.object_distance_violations, 1);
  EXPECT_LT(sim->drone(1).position_m.x(), 25 - 0.5 + 1e-9);
  EXPECT_GT(sim->drone(1).position_m.x(), 25 - 0.5 - 0.3);
  EXPECT_EQ(sim->drone(1).status, DroneStatus::kCollided);
  // Drone 2 comes to 2 m from drone 1: one more separation violation.
  const geo::Vec3 p1 = sim->drone(1).position_m;
  for (int i = 0; i < 600; ++i) {
    sim->Step({{1, DroneCommand{sim->tick(), Setpoint::Hold(), std::nullopt}},
               {2, GoTo(*sim, p1 + geo::Vec3(-2, 0, 0))}});
  }
  st = sim->Stats();
  EXPECT_EQ(st.separation_violations, separation_before + 1);
  EXPECT_GT(st.separation_violation_ticks, 10);
  EXPECT_EQ(st.drone_collisions, 0);
  // Drone 1 reached the wall (24.5 m at <= 5 m/s) within about 6 s of the
  // 15 s it pushed, then held: contact time is that push, nothing after.
  EXPECT_GT(st.collision_time_s, 8);
  EXPECT_LT(st.collision_time_s, 10.5);
}

TEST(SimulationTest, ContactTimeCountsDroneContactsPerDrone) {
  auto sim = Make(WallScenario(), 2);
  // The two spawn 4 m apart on the x axis and fly into each other.
  const geo::Vec3 p1 = sim->drone(1).position_m, p2 = sim->drone(2).position_m;
  ASSERT_NEAR((p2 - p1).norm(), 4, 1e-9);
  const geo::Vec3 towards = (p2 - p1).normalized();
  for (int i = 0; i < 40; ++i) {  // 2 s
    sim->Step(
        {{1, DroneCommand{sim->tick(), Setpoint::Velocity(towards * 2, 0),
                          std::nullopt}},
         {2, DroneCommand{sim->tick(), Setpoint::Velocity(-towards * 2, 0),
                          std::nullopt}}});
  }
  const MissionStats st = sim->Stats();
  EXPECT_EQ(st.drone_collisions, 1);
  // Both in contact for the same time: summed over drones.
  EXPECT_GT(st.collision_time_s, 2 * 0.5);
  EXPECT_LE(st.collision_time_s, 2 * 2.0 + 1e-9);
  EXPECT_NEAR(std::fmod(st.collision_time_s, 2 * 0.05), 0, 1e-9);
}

TEST(SimulationTest, LongTicksAreIntegratedInPhysicsSubsteps) {
  // One 0.2 s tick is four 0.05 s motion steps: the same path at the tick
  // boundaries as four short ticks with the setpoint held.
  WorldConfig fine;
  WorldConfig coarse;
  coarse.tick_s = 0.2;
  EXPECT_EQ(fine.PhysicsSubsteps(), 1);
  EXPECT_EQ(coarse.PhysicsSubsteps(), 4);
  auto a = Make(WallScenario(), 1, fine);
  auto b = Make(WallScenario(), 1, coarse);
  double flown_a = 0;
  for (int i = 0; i < 100; ++i) {
    const Setpoint sp = Setpoint::Velocity({5, 1, 0.5}, 0.2);
    b->Step({{1, DroneCommand{b->tick(), sp, std::nullopt}}});
    for (int j = 0; j < 4; ++j) {
      a->Step({{1, DroneCommand{a->tick(), sp, std::nullopt}}});
    }
    ASSERT_NEAR((a->drone(1).position_m - b->drone(1).position_m).norm(), 0,
                1e-9)
        << "tick " << i;
    flown_a = a->drone(1).distance_flown_m;
  }
  EXPECT_NEAR(b->drone(1).distance_flown_m, flown_a, 1e-9);
  // Contact is checked every sub-step: the drone stops at the wall at
  // x = 25 instead of passing through it within one long tick.
  EXPECT_EQ(b->Stats().collisions, 1);
  EXPECT_LT(b->drone(1).position_m.x(), 25 - 0.5 + 1e-9);
  EXPECT_GT(b->drone(1).position_m.x(), 25 - 0.5 - 0.3);
  EXPECT_NEAR(b->sim_time_s(), 20, 1e-9);
}

TEST(SimulationTest, FramesAtCameraRateAndExplorationGrows) {
  auto sim = Make(WallScenario(), 1);
  EXPECT_TRUE(sim->frame_ready(1));  // tick 0
  int frames = 0;
  for (int i = 0; i < 40; ++i) {
    sim->Step({{1, DroneCommand{sim->tick(), Setpoint::Velocity({0, 0, 1}, 0.5),
                                std::nullopt}}});
    frames += sim->frame_ready(1);
  }
  EXPECT_EQ(frames, 4);  // 2 s at 2 Hz
  EXPECT_EQ(sim->Stats().frames_rendered, 5);
  EXPECT_NE(sim->Frame(1, 20), nullptr);
  EXPECT_EQ(sim->Frame(1, 21), nullptr);
  EXPECT_EQ(sim->Frame(1, -1)->tick, 40);
  EXPECT_GT(sim->ExploredFraction(), 0.001);
  EXPECT_NEAR(sim->object_progress()[0].first_seen_s, 0, 1e-12);
}

TEST(SimulationTest, FailureEventsAndAppearingObjects) {
  ScenarioSpec s = WallScenario();
  s.objects[0].appears_at_s = 1.0;
  s.events.push_back({0.5, 2, 0});
  auto sim = Make(s, 2);
  EXPECT_FALSE(sim->scene().shapes()[0].present);
  for (int i = 0; i < 30; ++i) {
    std::map<int, DroneCommand> c;
    for (int id = 1; id <= 2; ++id) {
      if (sim->alive(id)) c[id] = GoTo(*sim, sim->drone(id).position_m);
    }
    sim->Step(c);
    if (sim->tick() == 10) {
      EXPECT_FALSE(sim->alive(2));
    }
    if (sim->tick() == 9) {
      EXPECT_TRUE(sim->alive(2));
    }
  }
  EXPECT_TRUE(sim->scene().shapes()[0].present);
  EXPECT_EQ(sim->drone(2).status, DroneStatus::kFailed);
  EXPECT_NEAR(sim->Stats().drones[1].failed_at_s, 0.5, 1e-9);
  EXPECT_FALSE(sim->mission_over());
  // Events naming a drone beyond m are refused at load.
  s.events[0].drone_fails = 3;
  EXPECT_FALSE(Simulation::Create(s, 2, 1, WorldConfig{}).ok());
}

TEST(SimulationTest, SameSeedSameMission) {
  absl::StatusOr<ScenarioSpec> b =
      LoadScenarioFile(std::string(SIMCOV_SOURCE_DIR) + "/scenarios/b.yaml");
  ASSERT_TRUE(b.ok()) << b.status();
  WorldConfig config;
  config.depth_noise_stddev_m = 0.05;
  auto run = [&] {
    auto sim = Make(*b, 4, config);
    std::vector<double> trace;
    for (int t = 0; t < 400; ++t) {
      std::map<int, DroneCommand> c;
      for (int id = 1; id <= 4; ++id) {
        const double a = 0.01 * t + id;
        c[id] = DroneCommand{
            sim->tick(),
            Setpoint::Velocity({4 * std::cos(a), 4 * std::sin(a), 0.2}, 0.3),
            std::nullopt};
      }
      sim->Step(c);
      for (int id = 1; id <= 4; ++id) {
        trace.push_back(sim->drone(id).position_m.x());
        trace.push_back(sim->drone(id).yaw);
      }
      if (sim->frame_ready(1))
        trace.push_back(sim->Frame(1, -1)->depth_m[4000]);
    }
    trace.push_back(sim->ExploredFraction());
    return trace;
  };
  EXPECT_EQ(run(), run());
}

TEST(SimulationTest, ShutterFiresAndTheCaptureImageIsKept) {
  auto sim = Make(WallScenario(), 2);
  FlyToPair(*sim);
  EXPECT_TRUE(sim->shutters(1).empty());
  const int64_t t = sim->tick();
  const DroneState before = sim->drone(1);
  DroneCommand c1 = GoTo(*sim, {15, -2, 10});
  c1.capture = Request();
  c1.camera_pitch = 0.1;  // this tick's pitch is the capture's
  // Drone 2 captures alone in a k = 2 mission: its group is incomplete,
  // but its shutter fires all the same.
  DroneCommand c2 = GoTo(*sim, {15, 2, 10});
  c2.capture = Request();
  c2.capture->group_id = "alone";
  sim->Step({{1, c1}, {2, c2}});
  ASSERT_EQ(sim->shutters(1).size(), 1u);
  EXPECT_EQ(sim->shutters(1)[0].group_id, "box/wall-3/p0");
  EXPECT_EQ(sim->shutters(1)[0].tick, t);
  ASSERT_EQ(sim->shutters(2).size(), 1u);
  EXPECT_EQ(sim->shutters(2)[0].group_id, "alone");
  // The image: the pose of tick t, this tick's pitch, at camera sampling.
  std::shared_ptr<const DepthFrame> image = sim->CaptureImage(1, t);
  ASSERT_NE(image, nullptr);
  EXPECT_EQ(image->tick, t);
  EXPECT_EQ(image->pose.position, before.position_m);
  EXPECT_EQ(image->pose.yaw, before.yaw);
  EXPECT_EQ(image->pose.pitch, 0.1);
  EXPECT_EQ(image->width, 160);
  // Looking at the wall 10 m away: the centre pixel is about 10 m deep.
  EXPECT_NEAR(image->depth_m[45 * 160 + 80], 10 / std::cos(0.1), 0.3);
  EXPECT_EQ(sim->CaptureImage(1, t + 1), nullptr);
  // Kept apart from the camera-rate frames.
  if (sim->Frame(1, t) != nullptr) {
    EXPECT_NE(sim->Frame(1, t), image);
  }
  // The next step fires nothing.
  sim->Step({{1, GoTo(*sim, {15, -2, 10})}, {2, GoTo(*sim, {15, 2, 10})}});
  EXPECT_TRUE(sim->shutters(1).empty());
  EXPECT_NE(sim->CaptureImage(1, t), nullptr);
  // The last frames_kept images are kept.
  for (int i = 0; i < 10; ++i) {
    DroneCommand c = GoTo(*sim, {15, -2, 10});
    c.capture = Request();
    c.capture->group_id = absl::StrCat("again-", i);
    sim->Step({{1, c}, {2, GoTo(*sim, {15, 2, 10})}});
  }
  EXPECT_EQ(sim->CaptureImage(1, t), nullptr);
  EXPECT_NE(sim->CaptureImage(1, sim->tick() - 1), nullptr);
  EXPECT_NE(sim->CaptureImage(1, sim->tick() - 8), nullptr);
  EXPECT_EQ(sim->CaptureImage(1, sim->tick() - 9), nullptr);
  // A refused command fires no shutter.
  DroneCommand bad = GoTo(*sim, {15, -2, 10});
  bad.capture = Request();
  bad.capture->k = 1;
  sim->Step({{1, bad}, {2, GoTo(*sim, {15, 2, 10})}});
  EXPECT_TRUE(sim->shutters(1).empty());
  EXPECT_EQ(sim->last_command_status(1).code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(sim->last_command_status(1).message(),
            "capture.k must be the mission's k = 2, got 1");
}

TEST(SimulationTest, TheMissionsKIsRequiredAndBounded) {
  absl::StatusOr<std::unique_ptr<Simulation>> sim =
      Simulation::Create(WallScenario(), 2, 7, WorldConfig{});
  ASSERT_TRUE(sim.ok());
  DroneCommand c = GoTo(**sim, {0, 0, 5});
  c.capture = Request();
  EXPECT_EQ((*sim)->ValidateCommand(1, c).code(),
            absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ((*sim)->SetMissionK(0).message(), "k must be in [1, 2], got 0");
  EXPECT_EQ((*sim)->SetMissionK(3).message(), "k must be in [1, 2], got 3");
  ASSERT_TRUE((*sim)->SetMissionK(2).ok());
  EXPECT_EQ((*sim)->Stats().k, 2);
  EXPECT_TRUE((*sim)->ValidateCommand(1, c).ok());
}

TEST(SimulationTest, AgentsDoneEndsTheMissionWhenEveryLiveDroneSaysSo) {
  WorldConfig config;
  config.mission_end = MissionEnd::kAgentsDone;
  auto sim = Make(WallScenario(), 3, config);
  auto step = [&](bool d1, bool d2, bool d3) {
    std::map<int, DroneCommand> c;
    const bool done[] = {d1, d2, d3};
    for (int id = 1; id <= 3; ++id) {
      if (!sim->alive(id)) continue;
      c[id] = GoTo(*sim, sim->drone(id).position_m);
      c[id].done = done[id - 1];
    }
    sim->Step(c);
  };
  step(true, true, false);
  step(true, true, false);
  EXPECT_FALSE(sim->mission_over());
  EXPECT_EQ(sim->Stats().agents_done_at_s, -1);
  // A drone may take it back.
  step(true, false, true);
  EXPECT_FALSE(sim->mission_over());
  EXPECT_TRUE(sim->done(1));
  EXPECT_FALSE(sim->done(2));
  step(true, true, false);
  EXPECT_FALSE(sim->mission_over());
  // Drone 3 fails: the two live ones are done, so it ends.
  sim->FailDrone(3, "test");
  EXPECT_TRUE(sim->mission_over());
  EXPECT_EQ(sim->end_reason(), "every drone reported done");
  EXPECT_NEAR(sim->Stats().agents_done_at_s, 3 * 0.05, 1e-12);
  // All done in one tick ends it at that tick's time.
  auto again = Make(WallScenario(), 2, config);
  for (int i = 0; i < 5; ++i) {
    std::map<int, DroneCommand> c;
    for (int id = 1; id <= 2; ++id) {
      c[id] = GoTo(*again, again->drone(id).position_m);
      c[id].done = i == 4;
    }
    again->Step(c);
  }
  EXPECT_TRUE(again->mission_over());
  EXPECT_EQ(again->tick(), 5);
  EXPECT_NEAR(again->Stats().agents_done_at_s, 4 * 0.05, 1e-12);
  // Done reports mean nothing under the truth-based ends.
  auto covered = Make(WallScenario(), 1);
  for (int i = 0; i < 3; ++i) {
    DroneCommand c = GoTo(*covered, covered->drone(1).position_m);
    c.done = true;
    covered->Step({{1, c}});
  }
  EXPECT_FALSE(covered->mission_over());
  EXPECT_EQ(covered->Stats().agents_done_at_s, -1);
}

TEST(SimulationTest, MissionEndsWhenObjectsAreCoveredOrTimeIsUp) {
  WorldConfig config;
  config.max_sim_time_s = 1;
  auto sim = Make(WallScenario(), 1, config);
  for (int i = 0; i < 30 && !sim->mission_over(); ++i) {
    sim->Step({{1, GoTo(*sim, {0, 0, 2})}});
  }
  EXPECT_TRUE(sim->mission_over());
  EXPECT_EQ(sim->end_reason(), "time limit reached");
  EXPECT_EQ(sim->tick(), 20);
}

}  // namespace
}  // namespace simcov::world
