#include "services/constellation/rpc/constellation_service.h"

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "services/common/client.h"
#include "services/common/supervisor.h"
#include "simcov/v1/constellation.grpc.pb.h"

namespace simcov::constellation {
namespace {

v1::ComputeRequest BoxRequest(int k) {
  v1::ComputeRequest r;
  r.set_object_id("box-1");
  for (auto [x, y] :
       {std::pair{0.0, 0.0}, {20.0, 0.0}, {20.0, 12.0}, {0.0, 12.0}}) {
    v1::Vec2* p = r.mutable_object()->add_footprint();
    p->set_x(x);
    p->set_y(y);
  }
  r.mutable_object()->set_height(18);
  r.set_k(k);
  r.set_seed(11);
  return r;
}

class ServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    grpc::ServerBuilder builder;
    int port = 0;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(),
                             &port);
    builder.RegisterService(&service_);
    server_ = builder.BuildAndStart();
    ASSERT_NE(server_, nullptr);
    stub_ = v1::Constellation::NewStub(
        rpc::MakeChannel("127.0.0.1:" + std::to_string(port)));
  }
  void TearDown() override { server_->Shutdown(); }

  grpc::Status Call(const v1::ComputeRequest& req, v1::ComputeReply* reply) {
    grpc::ClientContext ctx;
    rpc::SetDeadline(ctx, std::chrono::seconds(30));
    return stub_->Compute(&ctx, req, reply);
  }

  ConstellationServiceImpl service_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<v1::Constellation::Stub> stub_;
};

TEST_F(ServiceTest, ComputesAPlanForABox) {
  v1::ComputeReply reply;
  ASSERT_TRUE(Call(BoxRequest(2), &reply).ok());
  EXPECT_EQ(reply.object_id(), "box-1");
  EXPECT_EQ(reply.plan_id().size(), 16u);
  EXPECT_NEAR(reply.delta_px_per_m(), 32.9, 0.1);  // Eq. (1)-(2)
  EXPECT_NEAR(reply.j_mo(), 0.7 * reply.j_nc() + 0.3 * reply.j_cq(), 1e-9);
  EXPECT_EQ(reply.infeasible_count(), 0u);
  ASSERT_GT(reply.partitions_size(), 0);
  bool kinds[4] = {};
  for (const v1::Partition& p : reply.partitions()) {
    kinds[p.kind()] = true;
    EXPECT_EQ(p.status(), v1::PARTITION_STATUS_FEASIBLE);
    EXPECT_EQ(p.corners_size(), 4);
    ASSERT_EQ(p.viewpoints_size(), 2);
    EXPECT_LT(p.surface(), 4u);
    EXPECT_GT(p.baselines_m(0), 3.0 - 1e-9);
    EXPECT_GT(p.pareto_front_size(), 0u);
    for (const v1::Viewpoint& v : p.viewpoints()) {
      EXPECT_NEAR(v.resolution_px_per_m() * v.distance_m(), 1662.8, 1e-6);
    }
  }
  EXPECT_TRUE(kinds[v1::SURFACE_KIND_WALL]);
  EXPECT_TRUE(kinds[v1::SURFACE_KIND_ROOF]);
  EXPECT_TRUE(kinds[v1::SURFACE_KIND_CORNER]);
  // The first wall (south, outward -y) is seen looking north: yaw = +90 deg.
  const v1::Pose& pose = reply.partitions(0).viewpoints(0).pose();
  EXPECT_NEAR(pose.yaw(), M_PI / 2, 1e-9);
  EXPECT_NEAR(pose.pitch(), 0, 1e-12);
  EXPECT_LT(pose.position().y(), -3);
}

TEST_F(ServiceTest, SameRequestSameReply) {
  v1::ComputeReply a, b, c;
  ASSERT_TRUE(Call(BoxRequest(3), &a).ok());
  ASSERT_TRUE(Call(BoxRequest(3), &b).ok());
  a.set_compute_ms(0);
  b.set_compute_ms(0);
  EXPECT_EQ(a.SerializeAsString(), b.SerializeAsString());
  v1::ComputeRequest other = BoxRequest(3);
  other.set_seed(99);
  ASSERT_TRUE(Call(other, &c).ok());
  EXPECT_EQ(c.infeasible_count(), 0u);
  EXPECT_NE(c.plan_id(), a.plan_id());
}

TEST_F(ServiceTest, BadInputIsInvalidArgumentNamingTheField) {
  struct Case {
    std::function<void(v1::ComputeRequest&)> mutate;
    std::string field;
  };
  const std::vector<Case> cases = {
      {[](v1::ComputeRequest& r) { r.set_k(0); }, "k must"},
      {[](v1::ComputeRequest& r) { r.set_k(4000000000u); }, "k must"},
      {[](v1::ComputeRequest& r) { r.set_lambda(-0.1); }, "lambda must"},
      {[](v1::ComputeRequest& r) { r.set_lambda_as(0.9); }, "lambda_as"},
      {[](v1::ComputeRequest& r) { r.mutable_object()->set_height(NAN); },
       "object.height"},
      {[](v1::ComputeRequest& r) { r.mutable_camera()->set_focal_px(2000); },
       "camera"},
      {[](v1::ComputeRequest& r) {
         r.mutable_budget()->set_generations(100000);
       },
       "budget.generations"},
      {[](v1::ComputeRequest& r) {
         r.mutable_object()->mutable_footprint(2)->set_x(0);
         r.mutable_object()->mutable_footprint(2)->set_y(0);
       },
       "object.footprint"},
  };
  for (const Case& c : cases) {
    v1::ComputeRequest req = BoxRequest(2);
    c.mutate(req);
    v1::ComputeReply reply;
    const grpc::Status s = Call(req, &reply);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << c.field;
    EXPECT_NE(s.error_message().find(c.field), std::string::npos)
        << s.error_message();
  }
}

TEST_F(ServiceTest, ExplicitWallNormalPicksTheSide) {
  v1::ComputeRequest req;
  v1::Wall* w = req.mutable_object()->add_walls();
  w->mutable_start()->set_x(0);
  w->mutable_end()->set_x(30);
  w->set_height(8);
  w->mutable_normal()->set_y(1);  // facing north (left of start -> end)
  req.set_k(2);
  v1::ComputeReply reply;
  ASSERT_TRUE(Call(req, &reply).ok());
  ASSERT_GT(reply.partitions_size(), 0);
  for (const v1::Partition& p : reply.partitions()) {
    ASSERT_EQ(p.status(), v1::PARTITION_STATUS_FEASIBLE) << p.reason();
    for (const v1::Viewpoint& v : p.viewpoints()) {
      EXPECT_GT(v.pose().position().y(), 3);
    }
  }
}

TEST(ServiceBinaryTest, StandaloneServerAnswers) {
  rpc::Supervisor supervisor;
  rpc::ChildSpec spec;
  spec.name = "constellation";
  spec.binary = "simcov-constellation";
  auto address = supervisor.Start(spec);
  ASSERT_TRUE(address.ok()) << address.status();
  auto stub = v1::Constellation::NewStub(rpc::MakeChannel(*address));
  grpc::ClientContext ctx;
  rpc::SetDeadline(ctx, std::chrono::seconds(30));
  v1::ComputeReply reply;
  ASSERT_TRUE(stub->Compute(&ctx, BoxRequest(1), &reply).ok());
  EXPECT_EQ(reply.infeasible_count(), 0u);
  EXPECT_GT(reply.feasible_count(), 0u);
  supervisor.StopAll();
}

}  // namespace
}  // namespace simcov::constellation
