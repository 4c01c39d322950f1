// Runs the real simcov-broker binary and drives it with several agents in
// threads, checking lockstep delivery and that a run repeats exactly.
#include <gtest/gtest.h>

#include <mutex>
#include <sstream>
#include <thread>

#include "services/common/client.h"
#include "services/common/supervisor.h"
#include "simcov/v1/broker.grpc.pb.h"

namespace simcov::broker {
namespace {

constexpr int kAgents = 3;
constexpr int kTicks = 200;

// Each agent sends, per tick, a heartbeat broadcast and every 7th tick a bid
// to the next drone; it logs what it receives.
std::string RunMission(const std::string& address) {
  std::vector<std::string> logs(kAgents);
  std::vector<std::thread> threads;
  for (int a = 0; a < kAgents; ++a) {
    threads.emplace_back([&, a] {
      const uint32_t id = a + 1;
      auto stub = v1::Broker::NewStub(rpc::MakeChannel(address));
      grpc::ClientContext context;
      auto stream = stub->Connect(&context);
      std::ostringstream log;
      uint64_t seq = 0;
      for (int t = 0; t < kTicks; ++t) {
        v1::Up up;
        if (t == 0) up.mutable_hello()->set_drone_id(id);
        up.set_tick(t);
        up.mutable_position()->set_x(id * 10.0);
        v1::Envelope* hb = up.add_outgoing();
        hb->set_from(id);
        hb->set_sent_tick(t);
        hb->set_seq(seq++);
        hb->mutable_heartbeat()->mutable_position()->set_x(t);
        if (t % 7 == a) {
          v1::Envelope* bid = up.add_outgoing();
          bid->set_from(id);
          bid->set_to(id % kAgents + 1);
          bid->set_sent_tick(t);
          bid->set_seq(seq++);
          bid->mutable_bid()->set_cost_s(t + 0.5);
        }
        ASSERT_TRUE(stream->Write(up));
        v1::Down down;
        ASSERT_TRUE(stream->Read(&down));
        ASSERT_EQ(down.tick(), t + 1);
        for (const v1::Envelope& e : down.incoming()) {
          EXPECT_EQ(e.sent_tick() + 2, down.tick()) << "latency is 2 ticks";
          EXPECT_TRUE(e.to() == 0 || e.to() == id);
          EXPECT_NE(e.from(), id);
          log << down.tick() << ":" << e.from() << "/" << e.seq() << " ";
        }
      }
      stream->WritesDone();
      EXPECT_TRUE(stream->Finish().ok());
      logs[a] = log.str();
    });
  }
  for (auto& t : threads) t.join();
  std::string all;
  for (const auto& l : logs) all += l + "\n";
  return all;
}

class BrokerServiceTest : public ::testing::Test {
 protected:
  std::string StartBroker(std::vector<std::string> args) {
    rpc::ChildSpec spec;
    spec.name = "broker";
    spec.binary = "simcov-broker";
    spec.args = std::move(args);
    auto address = supervisor_.Start(spec);
    EXPECT_TRUE(address.ok()) << address.status();
    return address.value_or("");
  }
  rpc::Supervisor supervisor_;
};

TEST_F(BrokerServiceTest, LockstepDeliveryRepeatsExactly) {
  const std::vector<std::string> args = {"--expected-agents",
                                         "3",
                                         "--latency-ticks",
                                         "2",
                                         "--loss",
                                         "0.2",
                                         "--seed",
                                         "11"};
  const std::string first = RunMission(StartBroker(args));
  supervisor_.StopAll();
  const std::string second = RunMission(StartBroker(args));
  EXPECT_FALSE(first.empty());
  EXPECT_EQ(first, second);
}

TEST_F(BrokerServiceTest, CountersAndValidation) {
  const std::string address =
      StartBroker({"--expected-agents", "3", "--latency-ticks", "2"});
  RunMission(address);
  auto stub = v1::Broker::NewStub(rpc::MakeChannel(address));
  {
    grpc::ClientContext context;
    v1::Counters counters;
    ASSERT_TRUE(stub->GetCounters(&context, {}, &counters).ok());
    // kTicks heartbeats per agent, each to the two others; bids every 7th.
    uint64_t bids = 0;
    for (int a = 0; a < kAgents; ++a) {
      for (int t = 0; t < kTicks; ++t) bids += (t % 7 == a);
    }
    EXPECT_EQ(counters.sent(), kAgents * kTicks + bids);
    EXPECT_EQ(counters.dropped(), 0u);
    uint64_t heartbeat_sent = 0;
    for (const auto& type : counters.by_type()) {
      if (type.type() == "heartbeat") heartbeat_sent = type.sent();
    }
    EXPECT_EQ(heartbeat_sent, static_cast<uint64_t>(kAgents * kTicks));
    // Envelopes sent in the last (latency - 1) ticks are never due.
    EXPECT_LT(counters.delivered(), 2 * kAgents * kTicks + bids);
    EXPECT_GT(counters.delivered(), 2 * kAgents * (kTicks - 2));
  }
  {
    grpc::ClientContext context;
    auto stream = stub->Connect(&context);
    v1::Up up;
    up.set_tick(0);  // no hello
    ASSERT_TRUE(stream->Write(up));
    stream->WritesDone();
    v1::Down down;
    EXPECT_FALSE(stream->Read(&down));
    grpc::Status status = stream->Finish();
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_NE(status.error_message().find("hello"), std::string::npos);
  }
  {
    grpc::ClientContext context;
    v1::ChannelConfig bad;
    bad.set_latency_ticks(1);
    bad.set_loss_probability(2);
    v1::ChannelConfig out;
    grpc::Status status = stub->Configure(&context, bad, &out);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_NE(status.error_message().find("loss_probability"),
              std::string::npos);
  }
}

}  // namespace
}  // namespace simcov::broker
