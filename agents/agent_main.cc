// simcov-agent: one drone. Talks to the world (its own state and sensors),
// the broker (its peers), perception and constellation, and nothing else.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstdio>

#include "agents/rpc/runner.h"
#include "services/common/server.h"

int main(int argc, char** argv) {
  CLI::App app{"simcov-agent: one drone of a simultaneous-coverage mission"};
  simcov::agent::RunnerOptions options;
  simcov::agent::Config& config = options.config;
  int id = 1;
  std::string variant = "AD";
  double area_x_m = 240, area_y_m = 240;
  std::string log_level = "info";
  app.add_option("--id", id, "drone id, 1..m")->required();
  app.add_option("--world", options.world_address, "world HOST:PORT")
      ->required();
  app.add_option("--broker", options.broker_address, "broker HOST:PORT")
      ->required();
  app.add_option("--perception", options.perception_address,
                 "perception HOST:PORT")
      ->required();
  app.add_option("--constellation", options.constellation_address,
                 "constellation HOST:PORT")
      ->required();
  app.add_option("--variant", variant, "AD, OB, SB or FP")
      ->capture_default_str();
  app.add_option("--k", config.k, "views per constellation")
      ->capture_default_str();
  app.add_option("--drones", config.num_drones, "m, drones in the mission")
      ->capture_default_str();
  app.add_option("--seed", config.seed, "exploration seed")
      ->capture_default_str();
  app.add_option("--objects", config.object_count,
                 "p, objects of interest known a priori: the drone reports "
                 "done once it knows this many covered (0 = never)")
      ->capture_default_str();
  std::string end = "covered";
  app.add_option("--end", end,
                 "covered: done once p objects are covered; explored: and "
                 "the area explored as far as the drone knows")
      ->capture_default_str();
  app.add_option("--explored-fraction", config.explored_fraction_done,
                 "with --end explored: the fraction of the area that counts "
                 "as explored")
      ->capture_default_str();
  app.add_option("--area-x", area_x_m, "area size along x, metres (centred)")
      ->capture_default_str();
  app.add_option("--area-y", area_y_m, "area size along y, metres (centred)")
      ->capture_default_str();
  app.add_option("--report", options.report_path,
                 "write a JSON report of roles and objects here at the end");
  app.add_option("--compute-delay", options.compute_delay_s,
                 "simulated seconds a constellation computation takes")
      ->capture_default_str();
  app.add_option("--abstract-delay", options.abstract_delay_s,
                 "simulated seconds a surface abstraction takes")
      ->capture_default_str();
  app.add_option("--constellation-seed", options.constellation_seed,
                 "NSGA-II seed base")
      ->capture_default_str();
  app.add_option("--log-level", log_level, "trace|debug|info|warn|error|off")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  simcov::rpc::SetUpProcess();
  spdlog::set_default_logger(spdlog::stderr_color_mt("agent"));
  if (absl::Status s = simcov::rpc::SetLogLevel(log_level); !s.ok()) {
    std::fprintf(stderr, "simcov-agent: %s\n",
                 std::string(s.message()).c_str());
    return 2;
  }
  config.id = id;
  if (variant == "AD") {
    config.variant = simcov::agent::Variant::kAD;
  } else if (variant == "OB") {
    config.variant = simcov::agent::Variant::kOB;
  } else if (variant == "SB") {
    config.variant = simcov::agent::Variant::kSB;
  } else if (variant == "FP") {
    config.variant = simcov::agent::Variant::kFP;
  } else {
    std::fprintf(stderr,
                 "simcov-agent: --variant must be AD, OB, SB or FP, got '%s'\n",
                 variant.c_str());
    return 2;
  }
  if (end != "covered" && end != "explored") {
    std::fprintf(stderr,
                 "simcov-agent: --end must be 'covered' or 'explored', got "
                 "'%s'\n",
                 end.c_str());
    return 2;
  }
  config.end_explored = end == "explored";
  if (!(area_x_m > 0) || !(area_y_m > 0)) {
    std::fprintf(
        stderr, "simcov-agent: --area-x and --area-y must be > 0, got %g, %g\n",
        area_x_m, area_y_m);
    return 2;
  }
  config.area_min_m = simcov::geo::Vec2(-area_x_m / 2, -area_y_m / 2);
  config.area_max_m = simcov::geo::Vec2(area_x_m / 2, area_y_m / 2);
  if (absl::Status s = options.Validate(); !s.ok()) {
    std::fprintf(stderr, "simcov-agent: %s\n",
                 std::string(s.message()).c_str());
    return 2;
  }
  absl::Status status = simcov::agent::RunAgent(options);
  if (!status.ok()) {
    spdlog::error("drone {}: {}", id, std::string(status.message()));
    return 1;
  }
  return 0;
}
