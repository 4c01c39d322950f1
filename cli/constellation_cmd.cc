#include "cli/constellation_cmd.h"

#include <grpcpp/grpcpp.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>

#include "absl/strings/str_format.h"
#include "services/common/client.h"
#include "services/common/supervisor.h"
#include "simcov/v1/constellation.grpc.pb.h"
#include "world/scenario.h"

namespace simcov::cli {
namespace {

struct ConstellationFlags {
  std::string server;       // HOST:PORT; empty = start a local service
  std::string object_path;  // one object in the scenario-file schema
  int k = 2;
  uint64_t seed = 0;
  bool json = false;
};

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

const char* KindName(v1::SurfaceKind kind) {
  switch (kind) {
    case v1::SURFACE_KIND_ROOF:
      return "roof";
    case v1::SURFACE_KIND_CORNER:
      return "corner";
    default:
      return "wall";
  }
}

nlohmann::json Point(const v1::Vec3& p) {
  return nlohmann::json::array({p.x(), p.y(), p.z()});
}

nlohmann::json ToJson(const v1::ComputeReply& reply) {
  nlohmann::json partitions = nlohmann::json::array();
  for (const v1::Partition& p : reply.partitions()) {
    nlohmann::json corners = nlohmann::json::array();
    for (const v1::Vec3& c : p.corners()) corners.push_back(Point(c));
    nlohmann::json viewpoints = nlohmann::json::array();
    for (const v1::Viewpoint& v : p.viewpoints()) {
      viewpoints.push_back({{"position_m", Point(v.pose().position())},
                            {"yaw_deg", v.pose().yaw() * kDegPerRad},
                            {"pitch_deg", v.pose().pitch() * kDegPerRad},
                            {"distance_m", v.distance_m()}});
    }
    nlohmann::json baselines = nlohmann::json::array();
    for (double b : p.baselines_m()) baselines.push_back(b);
    const bool feasible = p.status() == v1::PARTITION_STATUS_FEASIBLE;
    nlohmann::json out = {{"id", p.id()},
                          {"surface", p.surface()},
                          {"kind", KindName(p.kind())},
                          {"status", feasible ? "feasible" : "infeasible"},
                          {"corners_m", corners},
                          {"viewpoints", viewpoints},
                          {"baselines_m", baselines},
                          {"depth_error", p.depth_error_m()},
                          {"matching_error", p.matching_error()},
                          {"additional_area_m2", p.additional_area_m2()},
                          {"j_co", p.j_co()},
                          {"pareto_front_size", p.pareto_front_size()}};
    if (!feasible) out["reason"] = p.reason();
    partitions.push_back(std::move(out));
  }
  return {{"object_id", reply.object_id()},
          {"plan_id", reply.plan_id()},
          {"delta_px_per_m", reply.delta_px_per_m()},
          {"delta_max_px_per_m", reply.delta_max_px_per_m()},
          {"j_mo", reply.j_mo()},
          {"j_nc", reply.j_nc()},
          {"j_cq", reply.j_cq()},
          {"distance_m", reply.distance_m()},
          {"partition_width_m", reply.partition_width_m()},
          {"partition_height_m", reply.partition_height_m()},
          {"feasible", reply.feasible_count()},
          {"infeasible", reply.infeasible_count()},
          {"partitions", partitions},
          {"compute_ms", reply.compute_ms()}};
}

void PrintSummary(const v1::ComputeReply& reply) {
  std::printf(
      "delta %.2f px/m (max %.2f), distance %.2f m, L_P %.2f m, H_P %.2f m\n"
      "J_mo %.4f = lambda J_nc %.3f + (1 - lambda) J_cq %.3f\n"
      "%d partitions: %u feasible, %u infeasible; %.1f ms\n",
      reply.delta_px_per_m(), reply.delta_max_px_per_m(), reply.distance_m(),
      reply.partition_width_m(), reply.partition_height_m(), reply.j_mo(),
      reply.j_nc(), reply.j_cq(), reply.partitions_size(),
      reply.feasible_count(), reply.infeasible_count(), reply.compute_ms());
  for (const v1::Partition& p : reply.partitions()) {
    std::printf("  %-16s", p.id().c_str());
    if (p.status() != v1::PARTITION_STATUS_FEASIBLE) {
      std::printf(" infeasible: %s\n", p.reason().c_str());
      continue;
    }
    for (const v1::Viewpoint& v : p.viewpoints()) {
      const v1::Pose& pose = v.pose();
      std::printf(" (%.2f, %.2f, %.2f) yaw %.1f pitch %.1f;",
                  pose.position().x(), pose.position().y(), pose.position().z(),
                  pose.yaw() * kDegPerRad, pose.pitch() * kDegPerRad);
    }
    std::printf("\n");
  }
}

int Run(const ConstellationFlags& flags) {
  absl::StatusOr<world::ObjectSpec> object =
      world::LoadObjectFile(flags.object_path);
  if (!object.ok()) {
    std::fprintf(stderr, "simcov constellation: %s\n",
                 std::string(object.status().message()).c_str());
    return 2;
  }
  v1::ComputeRequest request;
  request.set_object_id(object->id);
  for (const geo::Vec2& p : object->footprint) {
    v1::Vec2* out = request.mutable_object()->add_footprint();
    out->set_x(p.x());
    out->set_y(p.y());
  }
  request.mutable_object()->set_height(object->height_m);
  request.set_k(flags.k < 0 ? 0 : static_cast<uint32_t>(flags.k));
  request.set_seed(flags.seed);

  rpc::Supervisor supervisor;
  std::string address = flags.server;
  if (address.empty()) {
    rpc::ChildSpec spec;
    spec.name = "constellation";
    spec.binary = "simcov-constellation";
    absl::StatusOr<std::string> started = supervisor.Start(spec);
    if (!started.ok()) {
      std::fprintf(stderr, "simcov constellation: %s\n",
                   std::string(started.status().message()).c_str());
      return 1;
    }
    address = *started;
  }
  auto stub = v1::Constellation::NewStub(rpc::MakeChannel(address));
  v1::ComputeReply reply;
  const grpc::Status status = rpc::WithRetry([&] {
    grpc::ClientContext context;
    rpc::SetDeadline(context, std::chrono::seconds(120));
    reply.Clear();
    return stub->Compute(&context, request, &reply);
  });
  supervisor.StopAll();
  if (!status.ok()) {
    std::fprintf(stderr, "simcov constellation: %s\n",
                 status.error_message().c_str());
    return status.error_code() == grpc::StatusCode::INVALID_ARGUMENT ? 2 : 1;
  }
  if (flags.json) {
    std::printf("%s\n", ToJson(reply).dump().c_str());
  } else {
    PrintSummary(reply);
  }
  return 0;
}

}  // namespace

void AddConstellationCommand(CLI::App& app) {
  auto flags = std::make_shared<ConstellationFlags>();
  CLI::App* cmd = app.add_subcommand(
      "constellation",
      "compute delta, partitions and k-view constellations for one object");
  cmd->add_option("--server", flags->server,
                  "constellation service HOST:PORT (default: start a local "
                  "one)");
  cmd->add_option("--object", flags->object_path,
                  "object file: one object in the scenario schema (box: or "
                  "footprint_m: + height_m:)")
      ->required();
  cmd->add_option("--k", flags->k, "views per constellation (1..8)")
      ->capture_default_str();
  cmd->add_option("--seed", flags->seed, "NSGA-II seed")->capture_default_str();
  cmd->add_flag("--json", flags->json,
                "print one JSON object (yaw_deg counter-clockwise from +x, "
                "pitch_deg positive up, z up)");
  cmd->callback([flags] { throw CLI::RuntimeError(Run(*flags)); });
}

}  // namespace simcov::cli
