// simcov-broker: relays peer messages between drone agents with a seeded
// channel model. It never decides anything of the protocol.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "services/broker/rpc/broker_service.h"
#include "services/common/server.h"

int main(int argc, char** argv) {
  CLI::App app{"simcov-broker: peer message relay with a channel model"};
  simcov::rpc::ServerOptions options;
  simcov::rpc::AddServerFlags(app, options);
  simcov::broker::ChannelConfig config;
  app.add_option("--latency-ticks", config.latency_ticks,
                 "delivery delay in ticks (>= 1)")
      ->capture_default_str();
  app.add_option("--loss", config.loss_probability,
                 "probability an envelope is lost, per receiver (0..0.9)")
      ->capture_default_str();
  app.add_option("--comm-range", config.comm_range_m,
                 "communication range in metres (0 = unlimited)")
      ->capture_default_str();
  app.add_option("--seed", config.seed, "seed of the loss draws")
      ->capture_default_str();
  app.add_option("--expected-agents", config.expected_agents,
                 "agents to wait for before tick 0 (0 = any)")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  if (absl::Status s = config.Validate(); !s.ok()) {
    std::fprintf(stderr, "simcov-broker: %s\n",
                 std::string(s.message()).c_str());
    return 2;
  }
  simcov::broker::BrokerServiceImpl service(config);
  return simcov::rpc::RunServer(options, {&service},
                                [&] { service.Shutdown(); });
}
