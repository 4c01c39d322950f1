// One mapping between absl::Status (domain code) and grpc::Status (wire),
// and the guard every handler runs in so that no exception escapes.
#ifndef SIMCOV_SERVICES_COMMON_STATUS_H_
#define SIMCOV_SERVICES_COMMON_STATUS_H_

#include <grpcpp/support/status.h>

#include <exception>
#include <string>

#include "absl/status/status.h"

namespace simcov::rpc {

// Same code and message. absl and gRPC share the canonical code numbers.
grpc::Status ToGrpcStatus(const absl::Status& status);
absl::Status FromGrpcStatus(const grpc::Status& status);

// Logs an exception that reached a handler boundary and turns it into
// INTERNAL naming the method.
grpc::Status InternalFromException(const char* method, const char* what);

// Runs `fn` (returning absl::Status) as the body of RPC `method`: the status
// is mapped with ToGrpcStatus and any exception becomes INTERNAL.
template <class F>
grpc::Status Guard(const char* method, F&& fn) {
  try {
    return ToGrpcStatus(fn());
  } catch (const std::exception& e) {
    return InternalFromException(method, e.what());
  } catch (...) {
    return InternalFromException(method, "unknown exception");
  }
}

}  // namespace simcov::rpc

#endif  // SIMCOV_SERVICES_COMMON_STATUS_H_
