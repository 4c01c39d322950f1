// Client-side helpers: channels, per-call deadlines, retries on UNAVAILABLE,
// and waiting for a server's health to be SERVING.
#ifndef SIMCOV_SERVICES_COMMON_CLIENT_H_
#define SIMCOV_SERVICES_COMMON_CLIENT_H_

#include <grpcpp/grpcpp.h>

#include <chrono>
#include <memory>
#include <string>
#include <thread>

#include "absl/status/status.h"

namespace simcov::rpc {

// An insecure channel to HOST:PORT with simcov's message size limits.
std::shared_ptr<grpc::Channel> MakeChannel(const std::string& address);

// Sets the deadline of `context` to now + `timeout`.
void SetDeadline(grpc::ClientContext& context,
                 std::chrono::milliseconds timeout);

struct RetryPolicy {
  int max_attempts = 5;                           // including the first
  std::chrono::milliseconds initial_backoff{50};  // before the 2nd attempt
  std::chrono::milliseconds max_backoff{2000};    // cap of each wait
  double multiplier = 2.0;                        // backoff growth
};

// Calls `call` (returning grpc::Status; it must build a fresh ClientContext
// each time) until it returns anything but UNAVAILABLE or the attempts run
// out, waiting with exponential backoff in between.
template <class F>
grpc::Status WithRetry(F&& call, const RetryPolicy& policy = {}) {
  std::chrono::milliseconds backoff = policy.initial_backoff;
  grpc::Status status;
  for (int attempt = 1;; ++attempt) {
    status = call();
    if (status.error_code() != grpc::StatusCode::UNAVAILABLE ||
        attempt >= policy.max_attempts) {
      return status;
    }
    std::this_thread::sleep_for(backoff);
    backoff = std::min(policy.max_backoff,
                       std::chrono::milliseconds(static_cast<long>(
                           backoff.count() * policy.multiplier)));
  }
}

// Polls grpc.health.v1.Health/Check on `channel` until it answers SERVING
// or `timeout` passes. `service` "" asks about the whole server.
absl::Status WaitForServing(const std::shared_ptr<grpc::Channel>& channel,
                            std::chrono::milliseconds timeout,
                            const std::string& service = "");

}  // namespace simcov::rpc

#endif  // SIMCOV_SERVICES_COMMON_CLIENT_H_
