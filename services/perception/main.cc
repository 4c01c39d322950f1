// simcov-perception: the perception service (Sec. 4.5). Fetches depth frames
// from the world given by --world.
#include <CLI/CLI.hpp>
#include <chrono>
#include <iostream>
#include <memory>

#include "services/common/client.h"
#include "services/common/server.h"
#include "services/perception/core/config.h"
#include "services/perception/rpc/perception_service.h"
#include "services/perception/rpc/world_frame_source.h"

int main(int argc, char** argv) {
  using simcov::perception::Config;
  CLI::App app{"simcov perception service: detection and surface abstraction"};
  simcov::rpc::ServerOptions server_options;
  simcov::rpc::AddServerFlags(app, server_options);
  std::string world_address;
  Config config;
  app.add_option("--world", world_address, "world service HOST:PORT")
      ->required();
  app.add_option("--min-cluster-px", config.detection.min_cluster_px,
                 "smallest pixel cluster reported as a detection, pixels")
      ->capture_default_str();
  app.add_option("--ground-clearance-m", config.detection.ground_clearance_m,
                 "points lower than this are ground, metres")
      ->capture_default_str();
  app.add_option("--corridor-half-width-m",
                 config.detection.corridor_half_width_m,
                 "half width of the flight corridor ahead, metres")
      ->capture_default_str();
  app.add_option("--corridor-half-height-m",
                 config.detection.corridor_half_height_m,
                 "half height of the flight corridor ahead, metres")
      ->capture_default_str();
  app.add_option("--simplify-tolerance-m",
                 config.abstraction.simplify_tolerance_m,
                 "Douglas-Peucker tolerance of the footprint, metres")
      ->capture_default_str();
  app.add_option("--gap-closing-m", config.abstraction.gap_closing_m,
                 "largest gap between wall points bridged, metres")
      ->capture_default_str();
  app.add_option("--min-wall-length-m", config.abstraction.min_wall_length_m,
                 "shortest wall kept in a footprint, metres")
      ->capture_default_str();
  app.add_option("--frame-max-range-m", config.frame_max_range_m,
                 "object pixels farther than this are left out of frames "
                 "fetched for Abstract, metres")
      ->capture_default_str();
  app.add_option("--world-timeout-ms", config.world_timeout_ms,
                 "deadline of each call to the world, milliseconds")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  if (absl::Status s = config.Validate(); !s.ok()) {
    std::cerr << "simcov-perception: invalid configuration: " << s.message()
              << "\n";
    return 2;
  }
  auto frames = std::make_shared<simcov::perception::WorldFrameSource>(
      simcov::rpc::MakeChannel(world_address),
      std::chrono::milliseconds(config.world_timeout_ms));
  simcov::perception::PerceptionServiceImpl service(config, frames);
  // Every frame the world renders, for Subscribe.
  simcov::perception::WorldFrameFeed feed(
      simcov::rpc::MakeChannel(world_address),
      [&service](bool open) { service.OnFeedState(open); },
      [&service](simcov::v1::DepthFrame frame) {
        service.OnFrame(std::move(frame));
      });
  service.SetFrameDemand([&feed](bool wanted) { feed.SetWanted(wanted); });
  return simcov::rpc::RunServer(server_options, {&service}, [&] {
    feed.Stop();
    service.Shutdown();
  });
}
