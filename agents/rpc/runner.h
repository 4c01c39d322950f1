// Drives one agent::Agent over gRPC: the world's Drive stream (the clock),
// the broker's Connect stream (peers), and calls to perception and
// constellation. Results of service calls are handed to the agent at a fixed
// simulated delay after the request, whatever the wall-clock latency was, so
// a mission is reproducible.
#ifndef SIMCOV_AGENTS_RPC_RUNNER_H_
#define SIMCOV_AGENTS_RPC_RUNNER_H_

#include <string>

#include "absl/status/status.h"
#include "agents/core/config.h"

namespace simcov::agent {

struct RunnerOptions {
  std::string world_address;          // WorldDrive, HOST:PORT
  std::string broker_address;         // Broker, HOST:PORT
  std::string perception_address;     // Perception, HOST:PORT
  std::string constellation_address;  // Constellation, HOST:PORT
  Config config;  // tick_s is taken from the world's first observation
  std::string report_path;  // JSON report written at the end; "" = none
  // Simulated time between a service request and its result reaching the
  // agent, seconds (onboard computation time).
  double abstract_delay_s = 0.5;
  double compute_delay_s = 1.0;
  double capture_check_delay_s = 0.2;  // checking a capture's own image
  uint64_t constellation_seed = 1;     // NSGA-II seed base, mixed per request
  int constellation_budget_generations = 0;  // 0 = service default
  int rpc_timeout_ms = 30000;  // deadline of each unary call, milliseconds

  absl::Status Validate() const;
};

// Runs until the world ends the mission or this drone fails. OK in both
// cases; an error when a service is unreachable or a stream breaks.
absl::Status RunAgent(const RunnerOptions& options);

}  // namespace simcov::agent

#endif  // SIMCOV_AGENTS_RPC_RUNNER_H_
