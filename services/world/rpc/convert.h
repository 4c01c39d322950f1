// Conversions between simcov.v1 world messages and the world's domain
// types. Input conversions validate what the domain cannot see (missing
// sub-messages, counts) and name the field in the error.
#ifndef SIMCOV_SERVICES_WORLD_RPC_CONVERT_H_
#define SIMCOV_SERVICES_WORLD_RPC_CONVERT_H_

#include "absl/status/status.h"
#include "simcov/v1/world.pb.h"
#include "world/mission_host.h"
#include "world/simulation.h"

namespace simcov::world::rpc {

// Fills `out` from `in`: every field left 0 keeps its default. The result
// still has to pass WorldConfig::Validate().
absl::Status ConfigFromProto(const v1::WorldConfig& in, WorldConfig* out);
void ConfigToProto(const WorldConfig& in, v1::WorldConfig* out);

absl::Status CommandFromProto(const v1::DriveCommand& in, DroneCommand* out);

void ObservationToProto(const ObservationView& in, v1::Observation* out);
void DroneStateToProto(const DroneState& in, v1::DroneState* out);
void GroupResultToProto(const GroupResult& in, v1::CaptureResult* out);
void FrameToProto(const DepthFrame& in, v1::DepthFrame* out);
void GroundTruthToProto(const Simulation& sim, v1::GroundTruth* out);
void SummaryToProto(const Simulation& sim, v1::ScenarioSummary* out);
void CoverageToProto(const Simulation& sim, v1::Coverage* out);
void StatsToProto(const Simulation& sim, double wall_time_s, bool running,
                  v1::Stats* out);

}  // namespace simcov::world::rpc

#endif  // SIMCOV_SERVICES_WORLD_RPC_CONVERT_H_
