#include "services/broker/core/channel.h"

#include <gtest/gtest.h>

#include <string>

namespace simcov::broker {
namespace {

using R = Relay<std::string>;

R::Item Msg(DroneId from, DroneId to, int64_t tick, uint64_t seq,
            std::string text, int type = 1) {
  return R::Item{Header{from, to, tick, seq, type}, std::move(text)};
}

std::vector<std::string> Texts(const std::vector<R::Item>& items) {
  std::vector<std::string> out;
  for (const auto& item : items) out.push_back(item.payload);
  return out;
}

const geo::Vec3 kOrigin = geo::Vec3::Zero();

TEST(Relay, DeliversAfterLatencyAndOnlyToAddressees) {
  ChannelConfig config;
  config.latency_ticks = 3;
  R relay(config);
  for (DroneId d : {1u, 2u, 3u}) ASSERT_TRUE(relay.Join(d, 0).ok());
  ASSERT_TRUE(relay
                  .Submit(1, 0,
                          {Msg(1, 0, 0, 0, "all"), Msg(1, 2, 0, 1, "to2")},
                          kOrigin)
                  .ok());
  EXPECT_FALSE(relay.Complete(0));
  ASSERT_TRUE(relay.Submit(2, 0, {}, kOrigin).ok());
  ASSERT_TRUE(relay.Submit(3, 0, {}, kOrigin).ok());
  EXPECT_TRUE(relay.Complete(0));
  for (int64_t t = 1; t <= 2; ++t) {
    for (DroneId d : {1u, 2u, 3u}) {
      EXPECT_TRUE(relay.Deliver(d, t).empty()) << "tick " << t;
      ASSERT_TRUE(relay.Submit(d, t, {}, kOrigin).ok());
    }
  }
  EXPECT_TRUE(relay.Deliver(1, 3).empty());  // no echo of its broadcast
  EXPECT_EQ(Texts(relay.Deliver(2, 3)),
            (std::vector<std::string>{"all", "to2"}));
  EXPECT_EQ(Texts(relay.Deliver(3, 3)), (std::vector<std::string>{"all"}));
  EXPECT_TRUE(relay.Deliver(2, 4).empty());  // delivered once
  EXPECT_EQ(relay.sent(), 2u);
  EXPECT_EQ(relay.delivered(), 3u);
  EXPECT_EQ(relay.dropped(), 0u);
}

TEST(Relay, OrderIsTickSenderSequenceWhateverTheSubmissionOrder) {
  R relay(ChannelConfig{});
  for (DroneId d : {1u, 2u, 3u}) ASSERT_TRUE(relay.Join(d, 0).ok());
  ASSERT_TRUE(
      relay
          .Submit(3, 0, {Msg(3, 1, 0, 0, "3a"), Msg(3, 1, 0, 1, "3b")}, kOrigin)
          .ok());
  ASSERT_TRUE(relay.Submit(2, 0, {Msg(2, 1, 0, 0, "2a")}, kOrigin).ok());
  ASSERT_TRUE(relay.Submit(1, 0, {}, kOrigin).ok());
  EXPECT_EQ(Texts(relay.Deliver(1, 1)),
            (std::vector<std::string>{"2a", "3a", "3b"}));
}

TEST(Relay, BarrierWaitsForExpectedAgentsAndIgnoresLeavers) {
  ChannelConfig config;
  config.expected_agents = 2;
  R relay(config);
  ASSERT_TRUE(relay.Join(1, 0).ok());
  ASSERT_TRUE(relay.Submit(1, 0, {}, kOrigin).ok());
  EXPECT_FALSE(relay.Complete(0)) << "only one of two expected agents joined";
  ASSERT_TRUE(relay.Join(2, 0).ok());
  EXPECT_FALSE(relay.Complete(0));
  ASSERT_TRUE(relay.Submit(2, 0, {Msg(2, 1, 0, 0, "bye")}, kOrigin).ok());
  EXPECT_TRUE(relay.Complete(0));
  ASSERT_TRUE(relay.Submit(1, 1, {}, kOrigin).ok());
  EXPECT_FALSE(relay.Complete(1));
  relay.Leave(2);
  EXPECT_TRUE(relay.Complete(1));
  EXPECT_EQ(Texts(relay.Deliver(1, 1)), (std::vector<std::string>{"bye"}));
}

TEST(Relay, LossIsSeededAndNearItsProbability) {
  auto run = [](uint64_t seed) {
    ChannelConfig config;
    config.loss_probability = 0.3;
    config.seed = seed;
    R relay(config);
    EXPECT_TRUE(relay.Join(1, 0).ok());
    EXPECT_TRUE(relay.Join(2, 0).ok());
    std::vector<R::Item> burst;
    for (uint64_t i = 0; i < 10000; ++i) {
      burst.push_back(Msg(1, 2, 0, i, std::to_string(i)));
    }
    EXPECT_TRUE(relay.Submit(1, 0, std::move(burst), kOrigin).ok());
    EXPECT_TRUE(relay.Submit(2, 0, {}, kOrigin).ok());
    return Texts(relay.Deliver(2, 1));
  };
  const auto a = run(7), b = run(7), c = run(8);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  const double kept = a.size() / 10000.0;
  EXPECT_GT(kept, 0.67);
  EXPECT_LT(kept, 0.73);
}

TEST(Relay, RangeDropsFarReceiversAndCountsPerType) {
  ChannelConfig config;
  config.comm_range_m = 50;
  R relay(config);
  for (DroneId d : {1u, 2u, 3u}) ASSERT_TRUE(relay.Join(d, 0).ok());
  ASSERT_TRUE(relay.Submit(1, 0, {Msg(1, 0, 0, 0, "hi", 13)}, kOrigin).ok());
  ASSERT_TRUE(relay.Submit(2, 0, {}, geo::Vec3(30, 30, 10)).ok());  // 43.6 m
  ASSERT_TRUE(relay.Submit(3, 0, {}, geo::Vec3(60, 0, 10)).ok());   // 60.8 m
  EXPECT_EQ(relay.Deliver(2, 1).size(), 1u);
  EXPECT_TRUE(relay.Deliver(3, 1).empty());
  EXPECT_EQ(relay.by_type().at(13).sent, 1u);
  EXPECT_EQ(relay.by_type().at(13).delivered, 1u);
  EXPECT_EQ(relay.by_type().at(13).dropped, 1u);
}

TEST(Relay, RejectsMalformedSubmissions) {
  R relay(ChannelConfig{});
  ASSERT_TRUE(relay.Join(1, 0).ok());
  ASSERT_TRUE(relay.Join(2, 0).ok());
  EXPECT_FALSE(relay.Join(1, 0).ok());
  EXPECT_FALSE(relay.Join(0, 0).ok());
  absl::Status s = relay.Submit(1, 5, {}, kOrigin);
  EXPECT_TRUE(absl::IsInvalidArgument(s));
  EXPECT_NE(s.message().find("up.tick must be 0"), std::string::npos) << s;
  EXPECT_FALSE(relay.Submit(1, 0, {Msg(2, 0, 0, 0, "forged")}, kOrigin).ok());
  EXPECT_FALSE(relay.Submit(1, 0, {Msg(1, 1, 0, 0, "self")}, kOrigin).ok());
  EXPECT_FALSE(relay.Submit(1, 0, {Msg(1, 0, 3, 0, "stale")}, kOrigin).ok());
  EXPECT_FALSE(relay.Submit(1, 0, {}, geo::Vec3(std::nan(""), 0, 0)).ok());
  EXPECT_FALSE(relay.Submit(3, 0, {}, kOrigin).ok());  // not a member
  // Nothing of the rejected submissions was taken.
  EXPECT_EQ(relay.sent(), 0u);
  ASSERT_TRUE(relay.Submit(1, 0, {}, kOrigin).ok());
}

TEST(ChannelConfig, ValidateNamesTheField) {
  ChannelConfig config;
  EXPECT_TRUE(config.Validate().ok());
  config.latency_ticks = 0;
  EXPECT_NE(config.Validate().message().find("latency_ticks"),
            std::string::npos);
  config = ChannelConfig{};
  config.loss_probability = 0.95;
  EXPECT_NE(config.Validate().message().find("loss_probability"),
            std::string::npos);
  config = ChannelConfig{};
  config.comm_range_m = -1;
  EXPECT_NE(config.Validate().message().find("comm_range_m"),
            std::string::npos);
}

}  // namespace
}  // namespace simcov::broker
