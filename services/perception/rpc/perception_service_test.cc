// The perception service over gRPC against an in-process world that serves
// synthetic depth frames through the real WorldDrive.GetDepthFrame contract.
#include "services/perception/rpc/perception_service.h"

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <thread>

#include "services/common/client.h"
#include "services/perception/core/testing/synthetic_scene.h"
#include "services/perception/rpc/convert.h"
#include "services/perception/rpc/world_frame_source.h"
#include "simcov/v1/world.grpc.pb.h"

namespace simcov::perception {
namespace {

// Serves stored frames by (drone, tick), tick 0 the latest, and with
// capture = true stored capture images by (drone, tick), apart from the
// frames.
class FakeWorld final : public v1::WorldDrive::Service {
 public:
  void Add(uint32_t drone, uint64_t tick, DepthFrame frame) {
    frame.drone_id = static_cast<int32_t>(drone);
    frame.tick = static_cast<int64_t>(tick);
    std::lock_guard<std::mutex> lock(mu_);
    frames_[{drone, tick}] = FrameToProto(frame);
  }
  void AddCapture(uint32_t drone, uint64_t tick, DepthFrame image) {
    image.drone_id = static_cast<int32_t>(drone);
    image.tick = static_cast<int64_t>(tick);
    std::lock_guard<std::mutex> lock(mu_);
    captures_[{drone, tick}] = FrameToProto(image);
  }
  grpc::Status GetDepthFrame(grpc::ServerContext*,
                             const v1::DepthFrameRequest* request,
                             v1::DepthFrame* reply) override {
    std::lock_guard<std::mutex> lock(mu_);
    if (request->capture()) {
      if (request->tick() == 0) {
        return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                            "tick is required with capture");
      }
      auto it = captures_.find({request->drone_id(), request->tick()});
      if (it == captures_.end()) {
        return grpc::Status(grpc::StatusCode::NOT_FOUND,
                            "no capture image of drone " +
                                std::to_string(request->drone_id()) +
                                " at tick " + std::to_string(request->tick()));
      }
      *reply = it->second;
      return grpc::Status::OK;
    }
    auto it = frames_.end();
    if (request->tick() == 0) {
      for (auto f = frames_.begin(); f != frames_.end(); ++f) {
        if (f->first.first == request->drone_id()) it = f;
      }
    } else {
      it = frames_.find({request->drone_id(), request->tick()});
    }
    if (it == frames_.end()) {
      return grpc::Status(grpc::StatusCode::NOT_FOUND,
                          "no frame of drone " +
                              std::to_string(request->drone_id()) +
                              " at tick " + std::to_string(request->tick()));
    }
    *reply = it->second;
    return grpc::Status::OK;
  }

 private:
  std::mutex mu_;
  std::map<std::pair<uint32_t, uint64_t>, v1::DepthFrame> frames_;
  std::map<std::pair<uint32_t, uint64_t>, v1::DepthFrame> captures_;
};

std::unique_ptr<grpc::Server> Serve(grpc::Service* service,
                                    std::string* address) {
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(),
                           &port);
  builder.RegisterService(service);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  *address = "127.0.0.1:" + std::to_string(port);
  return server;
}

const testing::Prism kLShape{
    {{0, 0}, {20, 0}, {20, 8}, {8, 8}, {8, 18}, {0, 18}}, 15};

// A wall facing -x at x = 28 (y in [-20, 20], 20 m high) and a camera 20 m
// in front of it at 6 m looking at it: the image spans y within +-11.5 m
// and z in [-0.5, 12.5] on the wall.
const testing::Scene kWallScene{{{geo::BoxFootprint({30, 0}, {4, 40}, 0), 20}}};
const CameraPose kFacingWall{Vec3(8, 0, 6), 0, 0};

// CheckCapture of the 10 x 6 m partition in the plane x = `x`, y in
// [y - 5, y + 5], z in [3, 9], corners in order.
v1::CheckCaptureRequest WallCheck(uint32_t drone, uint64_t tick, double x = 28,
                                  double y = 0) {
  v1::CheckCaptureRequest request;
  request.set_drone_id(drone);
  request.set_tick(tick);
  for (const Vec3& c : {Vec3(x, y + 5, 3), Vec3(x, y - 5, 3), Vec3(x, y - 5, 9),
                        Vec3(x, y + 5, 9)}) {
    ToProto(c, request.add_partition());
  }
  return request;
}

class PerceptionServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    world_server_ = Serve(&world_, &world_address_);
    auto frames = std::make_shared<WorldFrameSource>(
        rpc::MakeChannel(world_address_), std::chrono::milliseconds(2000));
    service_ = std::make_unique<PerceptionServiceImpl>(Config{}, frames);
    std::string address;
    server_ = Serve(service_.get(), &address);
    stub_ = v1::Perception::NewStub(rpc::MakeChannel(address));
  }
  void TearDown() override {
    service_->Shutdown();  // ends Subscribe streams a test left open
    server_->Shutdown();
    world_server_->Shutdown();
  }

  grpc::Status Perceive(const v1::PerceiveRequest& request,
                        v1::PerceiveReply* reply) {
    grpc::ClientContext context;
    rpc::SetDeadline(context, std::chrono::seconds(10));
    return stub_->Perceive(&context, request, reply);
  }
  grpc::Status Abstract(const v1::AbstractRequest& request,
                        v1::AbstractReply* reply) {
    grpc::ClientContext context;
    rpc::SetDeadline(context, std::chrono::seconds(30));
    return stub_->Abstract(&context, request, reply);
  }
  grpc::Status CheckCapture(const v1::CheckCaptureRequest& request,
                            v1::CheckCaptureReply* reply) {
    grpc::ClientContext context;
    rpc::SetDeadline(context, std::chrono::seconds(10));
    return stub_->CheckCapture(&context, request, reply);
  }

  // Renders the loop around `kLShape` and an ascent for drone 1 from tick
  // 100 on; returns the loop's and the ascent's ticks.
  void AddLoopFrames(std::vector<uint64_t>* loop_ticks,
                     std::vector<uint64_t>* ascent_ticks) {
    const testing::Scene scene{{kLShape}};
    std::vector<double> yaws;
    const std::vector<Vec3> loop =
        testing::LoopViewpoints(kLShape, 6, 8, 2.0, &yaws);
    uint64_t tick = 100;
    for (size_t i = 0; i < loop.size(); ++i, ++tick) {
      world_.Add(1, tick, testing::Render(scene, {loop[i], yaws[i], 0}, {}));
      loop_ticks->push_back(tick);
    }
    for (double z = 8; z <= 18; z += 1, ++tick) {
      Vec3 p = loop[0];
      p.z() = z;
      world_.Add(1, tick, testing::Render(scene, {p, yaws[0], 0}, {}));
      ascent_ticks->push_back(tick);
    }
  }

  FakeWorld world_;
  std::string world_address_;
  std::unique_ptr<grpc::Server> world_server_;
  std::unique_ptr<PerceptionServiceImpl> service_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<v1::Perception::Stub> stub_;
};

TEST_F(PerceptionServiceTest, PerceiveFetchesTheFrameFromTheWorld) {
  const testing::Scene scene{
      {{geo::BoxFootprint({20, 0}, {4, 6}, 0), 10},
       {geo::BoxFootprint({12, 8}, {2, 2}, 0), 4, PixelClass::kObstacle}}};
  world_.Add(2, 7, testing::Render(scene, {Vec3(0, 0, 2), 0, 0}, {}));
  v1::PerceiveRequest request;
  request.set_drone_id(2);
  request.set_tick(7);
  request.set_max_points_per_detection(50);
  v1::PerceiveReply reply;
  ASSERT_TRUE(Perceive(request, &reply).ok());
  EXPECT_EQ(reply.drone_id(), 2u);
  EXPECT_EQ(reply.tick(), 7u);
  EXPECT_EQ(reply.width(), 160u);
  ASSERT_EQ(reply.detections_size(), 2);
  // Nearest first: the obstacle at 11 m, then the object's face at 18 m.
  EXPECT_EQ(reply.detections(0).detection_class(),
            v1::DETECTION_CLASS_OBSTACLE);
  EXPECT_EQ(reply.detections(0).points_size(), 0);
  const v1::Detection& object = reply.detections(1);
  EXPECT_EQ(object.detection_class(), v1::DETECTION_CLASS_OBJECT);
  EXPECT_NEAR(object.face_position().x(), 18, 0.1);
  EXPECT_NEAR(object.bearing(), 0, 0.01);
  EXPECT_EQ(object.points_size(), 50);
  for (const v1::Vec3& p : object.points()) EXPECT_NEAR(p.x(), 18, 0.05);
  EXPECT_GT(reply.ground_px(), 0u);
  // The object stands in the corridor ahead.
  EXPECT_FALSE(reply.corridor_clear());
  EXPECT_NEAR(reply.free_distance_ahead_m(), 18, 0.05);

  // Tick 0 is the latest frame.
  world_.Add(2, 9,
             testing::Render(testing::Scene{}, {Vec3(0, 0, 2), 0, 0}, {}));
  request.set_tick(0);
  reply.Clear();
  ASSERT_TRUE(Perceive(request, &reply).ok());
  EXPECT_EQ(reply.tick(), 9u);
  EXPECT_EQ(reply.detections_size(), 0);
}

TEST_F(PerceptionServiceTest, SubscribePushesWhatPerceiveGivesForEachFrame) {
  auto subscribe = [&](grpc::ClientContext* context, uint32_t drone,
                       uint32_t points) {
    rpc::SetDeadline(*context, std::chrono::seconds(10));
    v1::SubscribeRequest request;
    request.set_drone_id(drone);
    request.set_max_points_per_detection(points);
    return stub_->Subscribe(context, request);
  };
  grpc::ClientContext c2, c3;
  auto drone2 = subscribe(&c2, 2, 50);
  // The first message comes once the feed follows the world's frames.
  std::thread open([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    service_->OnFeedState(true);
  });
  v1::PerceiveReply reply;
  ASSERT_TRUE(drone2->Read(&reply));
  open.join();
  EXPECT_TRUE(reply.subscribed());
  EXPECT_EQ(reply.drone_id(), 2u);
  auto drone3 = subscribe(&c3, 3, 0);
  ASSERT_TRUE(drone3->Read(&reply));  // confirmed at once now
  EXPECT_TRUE(reply.subscribed());

  const testing::Scene scene{
      {{geo::BoxFootprint({20, 0}, {4, 6}, 0), 10},
       {geo::BoxFootprint({12, 8}, {2, 2}, 0), 4, PixelClass::kObstacle}}};
  DepthFrame frame = testing::Render(scene, {Vec3(0, 0, 2), 0, 0}, {});
  frame.drone_id = 2;
  frame.tick = 7;
  world_.Add(2, 7, frame);
  service_->OnFrame(FrameToProto(frame));
  frame.drone_id = 1;  // nobody subscribed to drone 1
  service_->OnFrame(FrameToProto(frame));
  frame.drone_id = 3;
  frame.tick = 8;
  service_->OnFrame(FrameToProto(frame));

  v1::PerceiveRequest request;
  request.set_drone_id(2);
  request.set_tick(7);
  request.set_max_points_per_detection(50);
  v1::PerceiveReply perceived;
  ASSERT_TRUE(Perceive(request, &perceived).ok());
  ASSERT_TRUE(drone2->Read(&reply));
  EXPECT_FALSE(reply.subscribed());
  EXPECT_EQ(reply.detections_size(), 2);
  EXPECT_EQ(reply.SerializeAsString(), perceived.SerializeAsString());
  ASSERT_TRUE(drone3->Read(&reply));
  EXPECT_EQ(reply.drone_id(), 3u);
  EXPECT_EQ(reply.tick(), 8u);
  EXPECT_EQ(reply.detections(1).points_size(), 0);  // it asked for none

  // A frame that cannot be perceived gives an error reply, not the end.
  v1::DepthFrame broken = FrameToProto(frame);
  broken.set_tick(9);
  broken.mutable_depth_m()->RemoveLast();
  service_->OnFrame(broken);
  ASSERT_TRUE(drone3->Read(&reply));
  EXPECT_EQ(reply.tick(), 9u);
  EXPECT_EQ(reply.error_code(),
            static_cast<int>(absl::StatusCode::kInvalidArgument));
  EXPECT_FALSE(reply.error_message().empty());

  // Frames may have been missed once the feed breaks: the streams end.
  service_->OnFeedState(false);
  EXPECT_FALSE(drone2->Read(&reply));
  EXPECT_EQ(drone2->Finish().error_code(), grpc::StatusCode::UNAVAILABLE);
  EXPECT_FALSE(drone3->Read(&reply));
  EXPECT_EQ(drone3->Finish().error_code(), grpc::StatusCode::UNAVAILABLE);

  // Bad requests.
  grpc::ClientContext c0, cp;
  auto zero = subscribe(&c0, 0, 0);
  EXPECT_FALSE(zero->Read(&reply));
  grpc::Status status = zero->Finish();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(status.error_message(), "drone_id must be >= 1, got 0");
  auto many = subscribe(&cp, 1, 1u << 20);
  EXPECT_FALSE(many->Read(&reply));
  status = many->Finish();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(status.error_message().find("max_points_per_detection"),
            std::string::npos)
      << status.error_message();
}

TEST_F(PerceptionServiceTest,
       BadPerceiveRequestsFailAndTheServiceKeepsRunning) {
  v1::PerceiveRequest request;
  v1::PerceiveReply reply;
  grpc::Status s = Perceive(request, &reply);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("drone_id"), std::string::npos);

  request.set_drone_id(42);
  s = Perceive(request, &reply);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_NE(s.error_message().find("drone 42"), std::string::npos);

  request.set_drone_id(1);
  request.set_max_points_per_detection(1000000);
  EXPECT_EQ(Perceive(request, &reply).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);

  // A malformed frame from the world is named, not crashed on.
  DepthFrame broken =
      testing::Render(testing::Scene{}, {Vec3(0, 0, 2), 0, 0}, {});
  broken.pixel_class.resize(10);
  world_.Add(1, 3, broken);
  request.set_max_points_per_detection(0);
  request.set_tick(3);
  s = Perceive(request, &reply);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("pixel_class"), std::string::npos);

  world_.Add(1, 4,
             testing::Render(testing::Scene{}, {Vec3(0, 0, 2), 0, 0}, {}));
  request.set_tick(4);
  EXPECT_TRUE(Perceive(request, &reply).ok());
}

TEST_F(PerceptionServiceTest, WorldDownIsUnavailable) {
  world_server_->Shutdown();
  world_server_->Wait();
  v1::PerceiveRequest request;
  request.set_drone_id(1);
  v1::PerceiveReply reply;
  EXPECT_EQ(Perceive(request, &reply).error_code(),
            grpc::StatusCode::UNAVAILABLE);
  v1::CheckCaptureRequest check = WallCheck(1, 5);
  v1::CheckCaptureReply checked;
  EXPECT_EQ(CheckCapture(check, &checked).error_code(),
            grpc::StatusCode::UNAVAILABLE);
}

TEST_F(PerceptionServiceTest, CheckCaptureJudgesTheShuttersImage) {
  // The capture image of drone 3 at tick 40: the wall 20 m ahead.
  world_.AddCapture(3, 40, testing::Render(kWallScene, kFacingWall, {}));
  v1::CheckCaptureRequest request = WallCheck(3, 40);
  v1::CheckCaptureReply reply;
  grpc::Status s = CheckCapture(request, &reply);
  ASSERT_TRUE(s.ok()) << s.error_message();
  EXPECT_TRUE(reply.ok());
  EXPECT_GT(reply.samples(), 300u);
  EXPECT_LE(reply.samples(), 400u);
  EXPECT_DOUBLE_EQ(reply.in_image_fraction(), 1);
  EXPECT_DOUBLE_EQ(reply.matched_fraction(), 1);
  EXPECT_NEAR(reply.median_depth_error_m(), 0, 0.01);
  EXPECT_NEAR(reply.mean_distance_m(), 20, 1e-6);

  // The same partition planned 5 m in front of the wall: in view, not there.
  v1::CheckCaptureRequest floating = WallCheck(3, 40, 23);
  s = CheckCapture(floating, &reply);
  ASSERT_TRUE(s.ok()) << s.error_message();
  EXPECT_FALSE(reply.ok());
  EXPECT_DOUBLE_EQ(reply.in_image_fraction(), 1);
  EXPECT_DOUBLE_EQ(reply.matched_fraction(), 0);
  EXPECT_NEAR(reply.median_depth_error_m(), 5, 0.01);
  EXPECT_NEAR(reply.mean_distance_m(), 15, 1e-6);
  // A tolerance beyond the offset accepts it.
  floating.set_depth_tolerance_m(5.5);
  ASSERT_TRUE(CheckCapture(floating, &reply).ok());
  EXPECT_TRUE(reply.ok());

  // Half the partition out of view: fails at the default 0.9, passes when
  // the request asks for less.
  v1::CheckCaptureRequest aside = WallCheck(3, 40, 28, 11.5);
  ASSERT_TRUE(CheckCapture(aside, &reply).ok());
  EXPECT_FALSE(reply.ok());
  EXPECT_NEAR(reply.in_image_fraction(), 0.505, 0.03);  // y < 11.55 m
  aside.set_min_fraction(0.45);
  ASSERT_TRUE(CheckCapture(aside, &reply).ok());
  EXPECT_TRUE(reply.ok());

  // Only capture images count: a camera-rate frame at a tick is not one.
  world_.Add(3, 41, testing::Render(kWallScene, kFacingWall, {}));
  s = CheckCapture(WallCheck(3, 41), &reply);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_NE(s.error_message().find("GetDepthFrame(drone 3, tick 41, capture)"),
            std::string::npos)
      << s.error_message();
  EXPECT_EQ(CheckCapture(WallCheck(9, 40), &reply).error_code(),
            grpc::StatusCode::NOT_FOUND);
}

TEST_F(PerceptionServiceTest, BadCheckCaptureRequestsAreNamed) {
  // Named before the image is fetched: none is stored here.
  auto expect_named = [&](const v1::CheckCaptureRequest& request,
                          const std::string& field) {
    v1::CheckCaptureReply reply;
    const grpc::Status s = CheckCapture(request, &reply);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << field;
    EXPECT_NE(s.error_message().find(field), std::string::npos)
        << s.error_message();
  };
  expect_named(WallCheck(0, 40), "drone_id must be >= 1, got 0");
  v1::CheckCaptureRequest nan_vertex = WallCheck(3, 40);
  nan_vertex.mutable_corner_vertex()->set_x(std::nan(""));
  expect_named(nan_vertex, "corner_vertex must be finite");
  v1::CheckCaptureRequest r = WallCheck(3, 40);
  r.mutable_partition()->RemoveLast();
  expect_named(r, "partition must have 4 corners, got 3");
  r = WallCheck(3, 40);
  r.mutable_partition(1)->set_z(std::nan(""));
  expect_named(r, "partition[1] must be finite");
  r = WallCheck(3, 40);
  r.mutable_partition(2)->set_x(29);
  expect_named(r, "planar parallelogram");
  r = WallCheck(3, 40);
  for (v1::Vec3& p : *r.mutable_partition()) p.set_z(p.z() > 5 ? 3.05 : 3);
  expect_named(r, "partition sides must be >= 0.1 m");
  r = WallCheck(3, 40);
  r.set_depth_tolerance_m(-0.5);
  expect_named(r, "depth_tolerance_m must be finite and >= 0, got -0.5");
  r.set_depth_tolerance_m(std::numeric_limits<double>::infinity());
  expect_named(r, "depth_tolerance_m");
  r = WallCheck(3, 40);
  r.set_min_fraction(1.2);
  expect_named(r, "min_fraction must be in [0, 1], got 1.2");
  r.set_min_fraction(-0.1);
  expect_named(r, "min_fraction");
  r.set_min_fraction(std::nan(""));
  expect_named(r, "min_fraction");

  // A malformed image from the world is named, not crashed on.
  DepthFrame broken = testing::Render(kWallScene, kFacingWall, {});
  broken.pixel_class.resize(10);
  world_.AddCapture(3, 40, broken);
  expect_named(WallCheck(3, 40), "pixel_class");
}

TEST_F(PerceptionServiceTest, AbstractFromFramesFetchedByTick) {
  std::vector<uint64_t> loop_ticks, ascent_ticks;
  AddLoopFrames(&loop_ticks, &ascent_ticks);
  v1::AbstractRequest request;
  request.set_drone_id(1);
  for (uint64_t t : loop_ticks) request.add_loop_ticks(t);
  for (uint64_t t : ascent_ticks) request.add_ascent_ticks(t);
  v1::AbstractReply reply;
  const grpc::Status s = Abstract(request, &reply);
  ASSERT_TRUE(s.ok()) << s.error_message();
  ASSERT_EQ(reply.model().footprint_size(), 6);
  EXPECT_NEAR(reply.model().height(), 15, 0.5);
  ASSERT_EQ(reply.model().walls_size(), 6);
  ASSERT_EQ(reply.walls_size(), 6);
  EXPECT_NEAR(std::abs(reply.loop_winding()), 2 * M_PI, 0.2);
  for (int i = 0; i < 6; ++i) {
    double best = 1e9;
    for (const Vec2& t : kLShape.footprint) {
      best = std::min(best, (Vec2(reply.model().footprint(i).x(),
                                  reply.model().footprint(i).y()) -
                             t)
                                .norm());
    }
    EXPECT_LE(best, 0.5) << "vertex " << i;
    const v1::Wall& w = reply.model().walls(i);
    EXPECT_NEAR(w.height(), reply.model().height(), 1e-9);
    EXPECT_NEAR(std::hypot(w.normal().x(), w.normal().y()), 1, 1e-9);
  }
}

TEST_F(PerceptionServiceTest, AbstractFromPointsAndItsErrors) {
  const std::vector<Vec3> points = testing::SampleWalls(kLShape, {});
  v1::AbstractRequest request;
  for (const Vec3& p : points) ToProto(p, request.add_wall_points());
  v1::AbstractReply reply;
  ASSERT_TRUE(Abstract(request, &reply).ok());
  EXPECT_EQ(reply.model().footprint_size(), 6);
  EXPECT_NEAR(reply.simplify_tolerance_m(), 0.5, 1e-12);

  v1::AbstractRequest empty;
  grpc::Status s = Abstract(empty, &reply);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("wall_points"), std::string::npos);

  v1::AbstractRequest nan = request;
  nan.mutable_wall_points(3)->set_z(std::nan(""));
  s = Abstract(nan, &reply);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("wall_points[3]"), std::string::npos);

  v1::AbstractRequest half;
  for (const Vec3& p : points) {
    if (p.x() < 10) ToProto(p, half.add_wall_points());
  }
  s = Abstract(half, &reply);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::FAILED_PRECONDITION)
      << s.error_message();

  v1::AbstractRequest ticks;
  ticks.add_loop_ticks(5);
  EXPECT_EQ(Abstract(ticks, &reply).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);  // no drone_id
  ticks.set_drone_id(1);
  EXPECT_EQ(Abstract(ticks, &reply).error_code(), grpc::StatusCode::NOT_FOUND);
}

}  // namespace
}  // namespace simcov::perception
