// One mission from start to end: starts (or connects to) the world,
// perception, constellation and broker services and m agent processes,
// loads the scenario, runs the lockstep clock until the mission ends, and
// assembles the MissionRecord from world truth, broker counters and the
// agents' reports.
#ifndef SIMCOV_CLI_MISSION_H_
#define SIMCOV_CLI_MISSION_H_

#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "services/common/supervisor.h"
#include "storage/mission.h"

namespace simcov::cli {

struct MissionOptions {
  std::string scenario_path;     // scenario YAML file
  int drones = 4;                // m >= 1
  int k = 2;                     // views per constellation, 1..8, <= m
  std::string variant = "AD";    // AD, OB, SB or FP
  uint64_t seed = 1;             // mission seed (world, agents, broker)
  double loss = 0;               // broker loss probability, 0..0.9
  int latency_ticks = 1;         // broker latency, ticks >= 1
  double comm_range_m = 0;       // broker range, metres; 0 = unlimited
  double max_sim_time_s = 3600;  // simulated-time limit, seconds
  double realtime = 0;           // pace: 0 = fast as possible, 1 = real time
  double tick_s = 0.1;           // world tick (control period), seconds
  // An object counts as covered once this fraction of its walls and roof
  // (world truth, 0.5 m cells) was captured, (0, 1].
  double covered_fraction = 0.99;
  // "covered": all objects covered (Sec. 5.1, the paper's experiments);
  // "explored": the area explored and every object covered (Sec. 3).
  std::string end = "covered";
  // Addresses of running services; empty = start one on loopback.
  std::string world_address, perception_address, constellation_address,
      broker_address;
  std::string log_dir;  // service and agent logs; "" = a temporary folder
  std::string log_level = "warn";    // of the started processes
  std::optional<std::string> study;  // study the mission belongs to
  std::optional<int> run_index;      // run within its study cell
  // Called about once a wall second with (simulated s, coverage 0..1).
  std::function<void(double, double)> progress;
  // When set, filled with the CPU time of every process the mission started
  // (the services it started and the agents), once they have exited.
  std::vector<rpc::ChildUsage>* cpu_usage = nullptr;

  absl::Status Validate() const;
};

// Runs one mission. The record's status says how it ended (completed, time
// limit, failed); an error means it could not run at all (bad scenario,
// services that would not start), with the reason.
absl::StatusOr<storage::MissionRecord> RunMission(
    const MissionOptions& options);

// A short, fixed-width summary table of a mission for the terminal.
std::string FormatSummary(const storage::MissionRecord& record);

// CPU time by process group ("world", "perception", "constellation",
// "broker", "agents" summed over every agent): {"<group>": {"user_s": u,
// "system_s": s}, ...} plus "total" and "ms_per_sim_s" (CPU milliseconds
// per simulated second of a mission of `mission_time_s`).
nlohmann::json CpuJson(const std::vector<rpc::ChildUsage>& usage,
                       double mission_time_s);

// One line for the terminal: CPU seconds of each group, the CPU per
// simulated second and the kernel's share.
std::string FormatCpu(const std::vector<rpc::ChildUsage>& usage,
                      double mission_time_s);

// FNV-1a 64-bit hash of `text`, as 16 hex digits (the scenario content hash).
std::string ContentHash(const std::string& text);

}  // namespace simcov::cli

#endif  // SIMCOV_CLI_MISSION_H_
