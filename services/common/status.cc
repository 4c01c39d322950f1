#include "services/common/status.h"

#include <spdlog/spdlog.h>

namespace simcov::rpc {

grpc::Status ToGrpcStatus(const absl::Status& status) {
  if (status.ok()) return grpc::Status::OK;
  return grpc::Status(static_cast<grpc::StatusCode>(status.code()),
                      std::string(status.message()));
}

absl::Status FromGrpcStatus(const grpc::Status& status) {
  if (status.ok()) return absl::OkStatus();
  return absl::Status(static_cast<absl::StatusCode>(status.error_code()),
                      status.error_message());
}

grpc::Status InternalFromException(const char* method, const char* what) {
  spdlog::error("{}: unhandled exception: {}", method, what);
  return grpc::Status(grpc::StatusCode::INTERNAL,
                      std::string(method) + ": internal error: " + what);
}

}  // namespace simcov::rpc
