// simcov.v1.Perception over the perception core: validate, convert, call the
// core, convert back, map the status. Stateless and thread-safe.
#ifndef SIMCOV_SERVICES_PERCEPTION_RPC_PERCEPTION_SERVICE_H_
#define SIMCOV_SERVICES_PERCEPTION_RPC_PERCEPTION_SERVICE_H_

#include <grpcpp/grpcpp.h>

#include <memory>

#include "services/perception/core/config.h"
#include "services/perception/core/frame_source.h"
#include "simcov/v1/perception.grpc.pb.h"

namespace simcov::perception {

class PerceptionServiceImpl final : public v1::Perception::Service {
 public:
  // REQUIRES: config.Validate().ok(); `frames` outlives no call (shared).
  PerceptionServiceImpl(Config config, std::shared_ptr<FrameSource> frames);

  grpc::Status Perceive(grpc::ServerContext* context,
                        const v1::PerceiveRequest* request,
                        v1::PerceiveReply* reply) override;
  grpc::Status Abstract(grpc::ServerContext* context,
                        const v1::AbstractRequest* request,
                        v1::AbstractReply* reply) override;

 private:
  absl::Status DoPerceive(const v1::PerceiveRequest& request,
                          v1::PerceiveReply* reply);
  absl::Status DoAbstract(const v1::AbstractRequest& request,
                          v1::AbstractReply* reply);

  const Config config_;
  const std::shared_ptr<FrameSource> frames_;
};

}  // namespace simcov::perception

#endif  // SIMCOV_SERVICES_PERCEPTION_RPC_PERCEPTION_SERVICE_H_
