// Service test: a real gRPC server on 127.0.0.1:0 with both world faces;
// scripted drones drive it through the lockstep stream.
#include "services/world/rpc/world_service.h"

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <cmath>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>

#include "services/common/client.h"

namespace simcov::world::rpc {
namespace {

constexpr char kScenario[] = R"(name: two-blocks
area: {size_x_m: 240, size_y_m: 240}
objects:
  - id: block-1
    box: {center_m: [60, -40], size_m: [20, 12], height_m: 18, yaw_deg: 15}
  - id: block-2
    box: {center_m: [-70, 55], size_m: [30, 16], height_m: 26, yaw_deg: 0}
obstacles:
  - box: {center_m: [0, 60], size_m: [3, 3], height_m: 30, yaw_deg: 0}
)";

// A 10 x 40 x 20 m box whose west wall is the plane x = 25.
constexpr char kWall[] = R"(name: wall
area: {size_x_m: 240, size_y_m: 240}
objects:
  - id: box
    box: {center_m: [30, 0], size_m: [10, 40], height_m: 20, yaw_deg: 0}
)";

class WorldServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    drive_ = std::make_unique<WorldDriveImpl>(&host_);
    admin_ = std::make_unique<WorldAdminImpl>(&host_, WorldConfig{});
    grpc::ServerBuilder builder;
    int port = 0;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(),
                             &port);
    builder.RegisterService(drive_.get());
    builder.RegisterService(admin_.get());
    server_ = builder.BuildAndStart();
    ASSERT_NE(server_, nullptr);
    channel_ = simcov::rpc::MakeChannel("127.0.0.1:" + std::to_string(port));
    drive_stub_ = v1::WorldDrive::NewStub(channel_);
    admin_stub_ = v1::WorldAdmin::NewStub(channel_);
  }
  void TearDown() override {
    host_.Shutdown();
    drive_->Shutdown();
    server_->Shutdown(std::chrono::system_clock::now() +
                      std::chrono::seconds(2));
  }

  grpc::Status Load(int drones, double max_time_s, uint64_t seed = 3,
                    const char* yaml = kScenario,
                    v1::MissionEnd end = v1::MISSION_END_UNSPECIFIED) {
    v1::LoadScenarioRequest req;
    req.set_yaml(yaml);
    req.mutable_config()->set_mission_end(end);
    req.set_source_name("two-blocks.yaml");
    req.set_drone_count(drones);
    req.set_seed(seed);
    req.mutable_config()->set_max_sim_time_s(max_time_s);
    req.mutable_config()->set_depth_noise_stddev_m(0.02);
    v1::ScenarioSummary summary;
    grpc::ClientContext ctx;
    return admin_stub_->LoadScenario(&ctx, req, &summary);
  }
  grpc::Status Start(uint32_t k = 1) {
    grpc::ClientContext ctx;
    v1::StartRequest req;
    req.set_k(k);
    v1::StartResponse resp;
    return admin_stub_->Start(&ctx, req, &resp);
  }
  v1::Stats Stats() {
    grpc::ClientContext ctx;
    v1::Stats stats;
    EXPECT_TRUE(admin_stub_->GetStats(&ctx, v1::StatsRequest(), &stats).ok());
    return stats;
  }
  grpc::Status FetchFrame(uint32_t id, uint64_t tick, bool capture,
                          v1::DepthFrame* frame) {
    v1::DepthFrameRequest req;
    req.set_drone_id(id);
    req.set_tick(tick);
    req.set_capture(capture);
    grpc::ClientContext ctx;
    return drive_stub_->GetDepthFrame(&ctx, req, frame);
  }

  // Drone `id` answers every observation with `script`'s command (the tick
  // is filled in) until mission_over, or until `script` returns false (the
  // agent closes its stream). Returns every observation received.
  using Script = std::function<bool(const v1::Observation&, v1::DriveCommand*)>;
  std::vector<v1::Observation> Run(int id, const Script& script) {
    std::vector<v1::Observation> seen;
    grpc::ClientContext ctx;
    auto stream = drive_stub_->Drive(&ctx);
    v1::DriveCommand join;
    join.set_drone_id(id);
    if (!stream->Write(join)) return seen;
    v1::Observation obs;
    while (stream->Read(&obs)) {
      seen.push_back(obs);
      if (obs.mission_over()) break;
      v1::DriveCommand cmd;
      if (!script(obs, &cmd)) break;
      cmd.set_tick(obs.tick());
      if (!stream->Write(cmd)) break;
    }
    stream->WritesDone();
    stream->Finish();
    return seen;
  }

  // Drone `id` follows its script until mission_over; returns its trajectory
  // (x, y, z, yaw per tick) and the number of observations.
  struct Trace {
    std::vector<double> samples;
    int observations = 0;
    int frames = 0;
    bool over = false;
    std::vector<v1::CommandStatus> errors;
  };
  Trace Fly(int id, bool send_nan_at_50 = false) {
    Trace trace;
    grpc::ClientContext ctx;
    auto stream = drive_stub_->Drive(&ctx);
    v1::DriveCommand join;
    join.set_drone_id(id);
    if (!stream->Write(join)) return trace;
    v1::Observation obs;
    while (stream->Read(&obs)) {
      ++trace.observations;
      const v1::DroneState& s = obs.state();
      trace.samples.insert(
          trace.samples.end(),
          {s.position().x(), s.position().y(), s.position().z(), s.yaw()});
      if (obs.command_status().code() != 0)
        trace.errors.push_back(obs.command_status());
      if (obs.frame_ready()) {
        ++trace.frames;
        if (obs.tick() % 200 == 0) {
          v1::DepthFrameRequest fr;
          fr.set_drone_id(id);
          fr.set_tick(obs.tick());
          v1::DepthFrame frame;
          grpc::ClientContext fctx;
          if (drive_stub_->GetDepthFrame(&fctx, fr, &frame).ok()) {
            trace.samples.push_back(frame.depth_m(frame.depth_m_size() / 2));
          }
        }
      }
      if (obs.mission_over()) {
        trace.over = true;
        break;
      }
      v1::DriveCommand cmd;
      cmd.set_tick(obs.tick());
      const double t = obs.sim_time_s();
      if (id == 1) {
        // A climbing circle in velocity mode.
        v1::VelocitySetpoint* v = cmd.mutable_velocity();
        v->set_vx(4 * std::cos(0.2 * t));
        v->set_vy(4 * std::sin(0.2 * t));
        v->set_vz(t < 5 ? 1.0 : 0.0);
        v->set_yaw_rate(0.2);
        if (send_nan_at_50 && obs.tick() == 50) v->set_vx(std::nan(""));
      } else {
        // Waypoints in go-to mode.
        v1::GoToSetpoint* g = cmd.mutable_go_to();
        const int leg = static_cast<int>(t / 12) % 3;
        const double wx[] = {20, -20, 0}, wy[] = {-15, -25, 20};
        g->mutable_position()->set_x(wx[leg]);
        g->mutable_position()->set_y(wy[leg]);
        g->mutable_position()->set_z(8);
        g->set_yaw(leg);
      }
      if (!stream->Write(cmd)) break;
    }
    stream->WritesDone();
    stream->Finish();
    return trace;
  }

  // Drones 1 and 2 fly their scripts side by side to the mission's end.
  std::pair<Trace, Trace> FlyBoth(bool send_nan_at_50 = false) {
    Trace t1, t2;
    std::thread a([&] { t1 = Fly(1, send_nan_at_50); });
    std::thread b([&] { t2 = Fly(2); });
    a.join();
    b.join();
    return {t1, t2};
  }

  MissionHost host_;
  std::unique_ptr<WorldDriveImpl> drive_;
  std::unique_ptr<WorldAdminImpl> admin_;
  std::unique_ptr<grpc::Server> server_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::WorldDrive::Stub> drive_stub_;
  std::unique_ptr<v1::WorldAdmin::Stub> admin_stub_;
};

TEST_F(WorldServiceTest, TwoScriptedDronesTwiceGiveIdenticalTrajectories) {
  std::vector<Trace> runs[2];
  for (int run = 0; run < 2; ++run) {
    // 1000 ticks of 0.05 s.
    ASSERT_TRUE(Load(2, 50.0).ok());
    ASSERT_TRUE(Start().ok());
    const auto [t1, t2] = FlyBoth();
    EXPECT_TRUE(t1.over);
    EXPECT_TRUE(t2.over);
    EXPECT_EQ(t1.observations, 1001);  // ticks 0..1000, the last one final
    EXPECT_EQ(t2.observations, 1001);
    EXPECT_EQ(t1.frames, 101);  // 2 Hz over 50 s, plus tick 0
    EXPECT_TRUE(t1.errors.empty());
    v1::Stats stats;
    grpc::ClientContext ctx;
    ASSERT_TRUE(admin_stub_->GetStats(&ctx, v1::StatsRequest(), &stats).ok());
    EXPECT_EQ(stats.tick(), 1000u);
    EXPECT_TRUE(stats.mission_over());
    EXPECT_EQ(stats.end_reason(), "time limit reached");
    EXPECT_GT(stats.drones(0).distance_flown_m(), 150);
    runs[run] = {t1, t2};
  }
  for (int d = 0; d < 2; ++d) {
    ASSERT_EQ(runs[0][d].samples.size(), runs[1][d].samples.size());
    EXPECT_TRUE(runs[0][d].samples == runs[1][d].samples) << "drone " << d + 1;
  }
}

TEST_F(WorldServiceTest, WatchFramesFollowsEveryFrameAcrossMissions) {
  grpc::ClientContext watch_ctx;
  auto watch = drive_stub_->WatchFrames(&watch_ctx, v1::WatchFramesRequest());
  v1::DepthFrame first;
  ASSERT_TRUE(watch->Read(&first));
  EXPECT_EQ(first.drone_id(), 0u);  // the empty first message
  EXPECT_EQ(first.depth_m_size(), 0);
  std::mutex mu;
  std::condition_variable arrived;
  std::vector<v1::DepthFrame> frames;
  std::thread reader([&] {
    v1::DepthFrame f;
    while (watch->Read(&f)) {
      std::lock_guard<std::mutex> lock(mu);
      frames.push_back(f);
      arrived.notify_all();
    }
  });
  auto await = [&](size_t n) {
    std::unique_lock<std::mutex> lock(mu);
    return arrived.wait_for(lock, std::chrono::seconds(10),
                            [&] { return frames.size() >= n; });
  };

  // 100 ticks of 0.05 s, 2 Hz: frames at ticks 0, 10, ..., 100 of both.
  ASSERT_TRUE(Load(2, 5.0).ok());
  ASSERT_TRUE(Start().ok());
  FlyBoth();
  ASSERT_TRUE(await(22));
  {
    std::lock_guard<std::mutex> lock(mu);
    ASSERT_EQ(frames.size(), 22u);
    for (size_t i = 0; i < frames.size(); ++i) {
      EXPECT_EQ(frames[i].tick(), 10 * (i / 2)) << i;   // tick order,
      EXPECT_EQ(frames[i].drone_id(), 1 + i % 2) << i;  // then drone order
      EXPECT_EQ(frames[i].depth_m_size(), 160 * 90) << i;
    }
    // The same frames GetDepthFrame gives (it keeps the last eight).
    for (size_t i = 6; i < frames.size(); ++i) {
      v1::DepthFrameRequest request;
      request.set_drone_id(frames[i].drone_id());
      request.set_tick(frames[i].tick());
      v1::DepthFrame fetched;
      grpc::ClientContext ctx;
      ASSERT_TRUE(drive_stub_->GetDepthFrame(&ctx, request, &fetched).ok());
      EXPECT_EQ(fetched.SerializeAsString(), frames[i].SerializeAsString())
          << "drone " << frames[i].drone_id() << " tick " << frames[i].tick();
    }
  }

  // The stream outlives the mission: the next one's frames start at tick 0.
  ASSERT_TRUE(Load(1, 1.0).ok());
  ASSERT_TRUE(Start().ok());
  Fly(1);
  ASSERT_TRUE(await(25));
  {
    std::lock_guard<std::mutex> lock(mu);
    ASSERT_EQ(frames.size(), 25u);
    for (size_t i = 22; i < 25; ++i) {
      EXPECT_EQ(frames[i].drone_id(), 1u);
      EXPECT_EQ(frames[i].tick(), 10 * (i - 22));
    }
  }
  watch_ctx.TryCancel();
  reader.join();
  watch->Finish();
}

TEST_F(WorldServiceTest, BadCommandIsReportedAndTheWorldKeepsRunning) {
  ASSERT_TRUE(Load(2, 5.0).ok());
  ASSERT_TRUE(Start().ok());
  const auto [t1, t2] = FlyBoth(/*send_nan_at_50=*/true);
  EXPECT_TRUE(t1.over);
  EXPECT_EQ(t1.observations, 101);
  ASSERT_EQ(t1.errors.size(), 1u);
  EXPECT_EQ(t1.errors[0].code(),
            static_cast<int>(grpc::StatusCode::INVALID_ARGUMENT));
  EXPECT_EQ(t1.errors[0].message(), "velocity.vx must be finite, got nan");
}

TEST_F(WorldServiceTest, AdminValidatesAndReportsGroundTruth) {
  // Malformed scenario: file, line, key and value.
  v1::LoadScenarioRequest bad;
  bad.set_yaml(
      "area: {size_x_m: 240, size_y_m: 240}\nobjects:\n  - id: a\n"
      "    box: {center_m: [50, 50], size_m: [10, 10], height_m: -3}\n");
  bad.set_source_name("bad.yaml");
  bad.set_drone_count(2);
  v1::ScenarioSummary summary;
  {
    grpc::ClientContext ctx;
    const grpc::Status s = admin_stub_->LoadScenario(&ctx, bad, &summary);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_EQ(s.error_message(),
              "bad.yaml:4: objects[0].box.height_m must be > 0, got -3");
  }
  // Queries before any scenario: FAILED_PRECONDITION.
  {
    grpc::ClientContext ctx;
    v1::Coverage cov;
    EXPECT_EQ(admin_stub_->GetCoverage(&ctx, v1::CoverageRequest(), &cov)
                  .error_code(),
              grpc::StatusCode::FAILED_PRECONDITION);
  }
  // Bad config values name the field.
  {
    v1::LoadScenarioRequest req;
    req.set_yaml(kScenario);
    req.set_drone_count(2);
    req.mutable_config()->set_tick_s(std::nan(""));
    grpc::ClientContext ctx;
    const grpc::Status s = admin_stub_->LoadScenario(&ctx, req, &summary);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_EQ(s.error_message(), "config.tick_s must be finite, got nan");
  }
  {
    v1::LoadScenarioRequest req;
    req.set_yaml(kScenario);
    req.set_drone_count(0);
    grpc::ClientContext ctx;
    EXPECT_EQ(admin_stub_->LoadScenario(&ctx, req, &summary).error_code(),
              grpc::StatusCode::INVALID_ARGUMENT);
  }
  ASSERT_TRUE(Load(2, 10).ok());
  v1::GroundTruth truth;
  {
    grpc::ClientContext ctx;
    ASSERT_TRUE(
        admin_stub_->GetGroundTruth(&ctx, v1::GroundTruthRequest(), &truth)
            .ok());
  }
  ASSERT_EQ(truth.objects_size(), 2);
  ASSERT_EQ(truth.obstacles_size(), 1);
  EXPECT_EQ(truth.objects(0).id(), "block-1");
  EXPECT_EQ(truth.objects(0).walls_size(), 4);
  EXPECT_NEAR(truth.scenario().roof_area_m2(), 20 * 12 + 30 * 16, 1e-6);
  v1::Coverage cov;
  {
    grpc::ClientContext ctx;
    ASSERT_TRUE(
        admin_stub_->GetCoverage(&ctx, v1::CoverageRequest(), &cov).ok());
  }
  EXPECT_EQ(cov.surfaces_size(), 10);  // 2 x (4 walls + roof)
  EXPECT_EQ(cov.overall_fraction(), 0);
  // Unknown drone: NOT_FOUND; a second join of one id: ALREADY_EXISTS.
  {
    v1::DepthFrameRequest fr;
    fr.set_drone_id(9);
    v1::DepthFrame frame;
    grpc::ClientContext ctx;
    const grpc::Status s = drive_stub_->GetDepthFrame(&ctx, fr, &frame);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::NOT_FOUND);
    EXPECT_EQ(s.error_message(), "drone_id must be in [1, 2], got 9");
  }
  {
    grpc::ClientContext ctx;
    auto stream = drive_stub_->Drive(&ctx);
    v1::DriveCommand join;
    join.set_drone_id(7);
    stream->Write(join);
    v1::Observation obs;
    EXPECT_FALSE(stream->Read(&obs));
    EXPECT_EQ(stream->Finish().error_code(), grpc::StatusCode::NOT_FOUND);
  }
  // Depth frame of tick 0 is served before the mission starts.
  {
    v1::DepthFrameRequest fr;
    fr.set_drone_id(1);
    v1::DepthFrame frame;
    grpc::ClientContext ctx;
    ASSERT_TRUE(drive_stub_->GetDepthFrame(&ctx, fr, &frame).ok());
    EXPECT_EQ(frame.width(), 160u);
    EXPECT_EQ(frame.height(), 90u);
    EXPECT_EQ(frame.depth_m_size(), 160 * 90);
    EXPECT_EQ(frame.pixel_class().size(), 160u * 90u);
  }
  // Start twice: FAILED_PRECONDITION.
  ASSERT_TRUE(Start().ok());
  EXPECT_EQ(Start().error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  // Stop ends the mission for drones that join later as well.
  {
    grpc::ClientContext ctx;
    v1::Stats stats;
    ASSERT_TRUE(admin_stub_->Stop(&ctx, v1::StopRequest(), &stats).ok());
    EXPECT_TRUE(stats.mission_over());
    EXPECT_EQ(stats.end_reason(), "stopped");
  }
}

TEST_F(WorldServiceTest, WatchStateStreamsSnapshots) {
  ASSERT_TRUE(Load(2, 2.0).ok());
  ASSERT_TRUE(Start().ok());
  std::vector<uint64_t> ticks;
  std::thread watcher([&] {
    grpc::ClientContext ctx;
    v1::WatchStateRequest req;
    req.set_every_ticks(10);
    auto reader = admin_stub_->WatchState(&ctx, req);
    v1::StateSnapshot snap;
    while (reader->Read(&snap)) {
      EXPECT_EQ(snap.drones_size(), 2);
      ticks.push_back(snap.tick());
    }
    reader->Finish();
  });
  Trace t1, t2;
  std::thread a([&] { t1 = Fly(1); });
  std::thread b([&] { t2 = Fly(2); });
  a.join();
  b.join();
  watcher.join();
  ASSERT_GE(ticks.size(), 2u);
  EXPECT_EQ(ticks.back(), 40u);
  for (size_t i = 1; i < ticks.size(); ++i) EXPECT_GT(ticks[i], ticks[i - 1]);
}

TEST_F(WorldServiceTest, StartRequiresTheMissionsK) {
  ASSERT_TRUE(Load(2, 5.0).ok());
  grpc::Status s = Start(0);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(s.error_message(), "k must be in [1, 2], got 0");
  s = Start(3);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(s.error_message(), "k must be in [1, 2], got 3");
  ASSERT_TRUE(Start(2).ok());
  EXPECT_EQ(Stats().k(), 2u);
}

TEST_F(WorldServiceTest, ShutterAndCaptureImageInsteadOfAVerdict) {
  // Field 5 (the capture verdict) is gone from what a drone receives.
  EXPECT_EQ(v1::Observation::descriptor()->FindFieldByNumber(5), nullptr);
  grpc::ClientContext watch_ctx;
  auto watch = drive_stub_->WatchFrames(&watch_ctx, v1::WatchFramesRequest());
  v1::DepthFrame first;
  ASSERT_TRUE(watch->Read(&first));
  std::mutex mu;
  std::condition_variable arrived;
  std::vector<v1::DepthFrame> watched;
  std::thread reader([&] {
    v1::DepthFrame f;
    while (watch->Read(&f)) {
      std::lock_guard<std::mutex> lock(mu);
      watched.push_back(f);
      arrived.notify_all();
    }
  });

  // 20 ticks, k = 1; drone 1 captures at tick 5 and sends a k = 2 capture
  // at tick 7, drone 2 hovers.
  ASSERT_TRUE(Load(2, 1.0, 3, kWall).ok());
  ASSERT_TRUE(Start(1).ok());
  auto capture = [](v1::DriveCommand* cmd, const std::string& group,
                    uint32_t k) {
    v1::CaptureRequest* c = cmd->mutable_capture();
    c->set_group_id(group);
    for (auto [y, z] :
         {std::pair{3.0, 1.0}, {-3.0, 1.0}, {-3.0, 4.0}, {3.0, 4.0}}) {
      v1::Vec3* p = c->add_partition();
      p->set_x(25);
      p->set_y(y);
      p->set_z(z);
    }
    c->set_delta_px_per_m(50);
    c->set_k(k);
  };
  std::vector<v1::Observation> seen1, seen2;
  std::thread other([&] {
    seen2 =
        Run(2, [](const v1::Observation&, v1::DriveCommand*) { return true; });
  });
  seen1 = Run(1, [&](const v1::Observation& obs, v1::DriveCommand* cmd) {
    if (obs.tick() == 5) capture(cmd, "g1", 1);
    if (obs.tick() == 7) capture(cmd, "g2", 2);
    return true;
  });
  other.join();
  ASSERT_EQ(seen1.size(), 21u);
  for (const v1::Observation& obs : seen1) {
    EXPECT_TRUE(obs.GetReflection()->GetUnknownFields(obs).empty());
    EXPECT_EQ(obs.shutters_size(), obs.tick() == 6 ? 1 : 0) << obs.tick();
  }
  // The observation after the capture says the shutter fired, no more.
  EXPECT_EQ(seen1[6].shutters(0).group_id(), "g1");
  EXPECT_EQ(seen1[6].shutters(0).tick(), 5u);
  EXPECT_EQ(seen1[6].command_status().code(), 0);
  // The k = 2 capture was refused as a contract violation, not scored.
  EXPECT_EQ(seen1[8].command_status().code(),
            static_cast<int>(grpc::StatusCode::INVALID_ARGUMENT));
  EXPECT_EQ(seen1[8].command_status().message(),
            "capture.k must be the mission's k = 1, got 2");
  for (const v1::Observation& obs : seen2) EXPECT_EQ(obs.shutters_size(), 0);

  // The image the shutter took, from the pose of tick 5.
  v1::DepthFrame image;
  ASSERT_TRUE(FetchFrame(1, 5, true, &image).ok());
  EXPECT_EQ(image.tick(), 5u);
  EXPECT_EQ(image.drone_id(), 1u);
  EXPECT_EQ(image.camera_pose().position().x(),
            seen1[5].state().position().x());
  EXPECT_EQ(image.camera_pose().position().y(),
            seen1[5].state().position().y());
  EXPECT_EQ(image.camera_pose().position().z(),
            seen1[5].state().position().z());
  EXPECT_EQ(image.camera_pose().yaw(), seen1[5].state().yaw());
  EXPECT_EQ(image.depth_m_size(), 160 * 90);
  // No capture at tick 6 or 0 (the tick is never "latest" for captures),
  // and a camera-rate frame is no capture image.
  EXPECT_EQ(FetchFrame(1, 6, true, &image).error_code(),
            grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(FetchFrame(1, 0, true, &image).error_code(),
            grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(FetchFrame(1, 10, true, &image).error_code(),
            grpc::StatusCode::NOT_FOUND);
  EXPECT_TRUE(FetchFrame(1, 10, false, &image).ok());
  EXPECT_EQ(FetchFrame(2, 5, true, &image).error_code(),
            grpc::StatusCode::NOT_FOUND);

  // The verdict is on the admin face only.
  {
    grpc::ClientContext ctx;
    v1::CaptureLog log;
    ASSERT_TRUE(
        admin_stub_->GetCaptureLog(&ctx, v1::CaptureLogRequest(), &log).ok());
    ASSERT_EQ(log.groups_size(), 1);
    EXPECT_EQ(log.groups(0).group_id(), "g1");
    EXPECT_EQ(log.groups(0).tick(), 5u);
    EXPECT_EQ(log.groups(0).planned_delta_px_per_m(), 50);
  }

  // Capture images do not go out on WatchFrames: camera-rate frames only
  // (ticks 0, 10, 20 of both drones).
  {
    std::unique_lock<std::mutex> lock(mu);
    ASSERT_TRUE(arrived.wait_for(lock, std::chrono::seconds(10),
                                 [&] { return watched.size() >= 6; }));
    for (const v1::DepthFrame& f : watched) {
      EXPECT_EQ(f.tick() % 10, 0u) << f.tick();
    }
  }
  watch_ctx.TryCancel();
  reader.join();
  watch->Finish();
}

TEST_F(WorldServiceTest, AgentsDoneEndsTheMissionAndAFailedDroneDoesNotBlock) {
  ASSERT_TRUE(Load(2, 60.0, 3, kWall, v1::MISSION_END_AGENTS_DONE).ok());
  ASSERT_TRUE(Start(2).ok());
  std::vector<v1::Observation> seen1, seen2;
  // Drone 1 reports done from tick 5 on; drone 2 never does, but its agent
  // goes away at tick 20.
  std::thread other([&] {
    seen2 = Run(2, [](const v1::Observation& obs, v1::DriveCommand*) {
      return obs.tick() < 20;
    });
  });
  seen1 = Run(1, [](const v1::Observation& obs, v1::DriveCommand* cmd) {
    cmd->set_done(obs.tick() >= 5);
    return true;
  });
  other.join();
  ASSERT_FALSE(seen1.empty());
  EXPECT_TRUE(seen1.back().mission_over());
  EXPECT_EQ(seen1.back().tick(), 20u);
  const v1::Stats stats = Stats();
  EXPECT_TRUE(stats.mission_over());
  EXPECT_EQ(stats.end_reason(), "every drone reported done");
  // The reports of tick 19's commands: drone 1's done, drone 2 gone.
  EXPECT_NEAR(stats.agents_done_at_s(), 19 * 0.05, 1e-9);
  EXPECT_EQ(stats.k(), 2u);

  // Both done: the mission ends with the tick that made it so.
  ASSERT_TRUE(Load(2, 60.0, 3, kWall, v1::MISSION_END_AGENTS_DONE).ok());
  ASSERT_TRUE(Start(1).ok());
  auto done_from = [](uint64_t tick) {
    return [tick](const v1::Observation& obs, v1::DriveCommand* cmd) {
      cmd->set_done(obs.tick() >= tick);
      return true;
    };
  };
  std::thread late([&] { seen2 = Run(2, done_from(30)); });
  seen1 = Run(1, done_from(10));
  late.join();
  EXPECT_EQ(seen1.size(), 32u);  // ticks 0..31, the last with mission_over
  EXPECT_TRUE(seen2.back().mission_over());
  EXPECT_NEAR(Stats().agents_done_at_s(), 30 * 0.05, 1e-9);
  EXPECT_EQ(Stats().collision_time_s(), 0);
}

}  // namespace
}  // namespace simcov::world::rpc
