// simcov-world: the world simulation service (WorldDrive + WorldAdmin).
#include <CLI/CLI.hpp>
#include <iostream>

#include "services/common/server.h"
#include "services/world/rpc/world_service.h"
#include "spdlog/spdlog.h"
#include "world/config.h"
#include "world/mission_host.h"
#include "world/scenario.h"

int main(int argc, char** argv) {
  simcov::rpc::ServerOptions options;
  simcov::world::WorldConfig config;
  std::string scenario_path;
  int drones = 0;
  uint64_t seed = 1;
  CLI::App app{"simcov world service: clock, scene, drones, capture checks"};
  simcov::rpc::AddServerFlags(app, options);
  app.add_option("--tick-s", config.tick_s, "simulated seconds per tick")
      ->capture_default_str();
  app.add_option("--camera-rate-hz", config.camera_rate_hz,
                 "depth frames per simulated second")
      ->capture_default_str();
  app.add_option("--frame-width", config.frame_width,
                 "sampled columns of a depth frame")
      ->capture_default_str();
  app.add_option("--frame-height", config.frame_height,
                 "sampled rows of a depth frame")
      ->capture_default_str();
  app.add_option("--depth-noise-m", config.depth_noise_stddev_m,
                 "stddev of Gaussian depth noise, metres")
      ->capture_default_str();
  app.add_option("--max-range-m", config.max_range_m, "depth range, metres")
      ->capture_default_str();
  app.add_option("--cruise-speed-mps", config.limits.cruise_speed_mps,
                 "go_to speed when none is given, m/s")
      ->capture_default_str();
  app.add_option("--max-speed-mps", config.limits.max_speed_mps,
                 "horizontal speed limit, m/s")
      ->capture_default_str();
  app.add_option("--safe-distance-m", config.safe_distance_m,
                 "minimum drone-drone and drone-object distance, metres")
      ->capture_default_str();
  app.add_option("--max-sim-time-s", config.max_sim_time_s,
                 "mission time limit, simulated seconds")
      ->capture_default_str();
  app.add_option("--scenario", scenario_path,
                 "load this scenario at start-up (needs --drones)");
  app.add_option("--drones", drones, "drone count for --scenario");
  app.add_option("--seed", seed, "seed for --scenario")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  simcov::rpc::SetUpProcess();
  if (absl::Status s = simcov::rpc::SetLogLevel(options.log_level); !s.ok()) {
    std::cerr << "simcov-world: " << s.message() << "\n";
    return 2;
  }
  if (absl::Status s = config.Validate(); !s.ok()) {
    std::cerr << "simcov-world: " << s.message() << "\n";
    return 2;
  }
  simcov::world::MissionHost host;
  if (!scenario_path.empty()) {
    absl::StatusOr<simcov::world::ScenarioSpec> scenario =
        simcov::world::LoadScenarioFile(scenario_path);
    if (!scenario.ok()) {
      std::cerr << "simcov-world: " << scenario.status().message() << "\n";
      return 2;
    }
    if (absl::Status s = host.Load(*scenario, drones, seed, config); !s.ok()) {
      std::cerr << "simcov-world: " << s.message() << "\n";
      return 2;
    }
  }
  simcov::world::rpc::WorldDriveImpl drive(&host);
  simcov::world::rpc::WorldAdminImpl admin(&host, config);
  return simcov::rpc::RunServer(options, {&drive, &admin}, [&host, &drive] {
    host.Shutdown();
    drive.Shutdown();
  });
}
