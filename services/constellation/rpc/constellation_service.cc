#include "services/constellation/rpc/constellation_service.h"

#include "services/common/status.h"
#include "services/constellation/core/planner.h"
#include "services/constellation/rpc/convert.h"

namespace simcov::constellation {

grpc::Status ConstellationServiceImpl::Compute(
    grpc::ServerContext*, const v1::ComputeRequest* request,
    v1::ComputeReply* reply) {
  return rpc::Guard("Compute", [&]() -> absl::Status {
    auto plan = ComputePlan(FromProto(*request));
    if (!plan.ok()) return plan.status();
    ToProto(*plan, request->object_id(), PlanId(*request), reply);
    return absl::OkStatus();
  });
}

}  // namespace simcov::constellation
