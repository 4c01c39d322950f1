// simcov.v1 constellation messages <-> domain types.
#ifndef SIMCOV_SERVICES_CONSTELLATION_RPC_CONVERT_H_
#define SIMCOV_SERVICES_CONSTELLATION_RPC_CONVERT_H_

#include <string>

#include "services/constellation/core/options.h"
#include "services/constellation/core/planner.h"
#include "simcov/v1/constellation.pb.h"

namespace simcov::constellation {

// Unset fields take the paper's defaults. Does not validate; the planner
// does (ValidateRequest).
Request FromProto(const v1::ComputeRequest& request);

// Fills `reply` from `plan`; `plan_id` identifies the request.
void ToProto(const Plan& plan, const std::string& object_id,
             const std::string& plan_id, v1::ComputeReply* reply);

// Stable identity of a request: FNV-1a of its serialisation, hex.
std::string PlanId(const v1::ComputeRequest& request);

}  // namespace simcov::constellation

#endif  // SIMCOV_SERVICES_CONSTELLATION_RPC_CONVERT_H_
