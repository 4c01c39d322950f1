// gRPC face of the constellation service: validate -> convert -> plan ->
// convert back. Stateless and safe to call from many threads at once.
#ifndef SIMCOV_SERVICES_CONSTELLATION_RPC_CONSTELLATION_SERVICE_H_
#define SIMCOV_SERVICES_CONSTELLATION_RPC_CONSTELLATION_SERVICE_H_

#include <grpcpp/grpcpp.h>

#include "simcov/v1/constellation.grpc.pb.h"

namespace simcov::constellation {

class ConstellationServiceImpl final : public v1::Constellation::Service {
 public:
  grpc::Status Compute(grpc::ServerContext* context,
                       const v1::ComputeRequest* request,
                       v1::ComputeReply* reply) override;
};

}  // namespace simcov::constellation

#endif  // SIMCOV_SERVICES_CONSTELLATION_RPC_CONSTELLATION_SERVICE_H_
