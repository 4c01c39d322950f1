// How every simcov server starts, reports readiness and stops.
//
// A server listens on --listen (default 127.0.0.1:0, a port from the OS),
// prints exactly one line "listening on HOST:PORT" to stdout once it accepts
// calls, serves the gRPC health service (SERVING once ready) and server
// reflection, and shuts down cleanly within 2 s of SIGTERM or SIGINT.
#ifndef SIMCOV_SERVICES_COMMON_SERVER_H_
#define SIMCOV_SERVICES_COMMON_SERVER_H_

#include <grpcpp/grpcpp.h>

#include <functional>
#include <string>
#include <vector>

#include "absl/status/status.h"

namespace CLI {
class App;
}

namespace simcov::rpc {

struct ServerOptions {
  std::string listen = "127.0.0.1:0";  // HOST:PORT; port 0 = any free port
  std::string log_level = "info";      // trace|debug|info|warn|error|off
};

// Adds --listen and --log-level to `app`.
void AddServerFlags(CLI::App& app, ServerOptions& options);

// Sets spdlog's level (logs go to stderr). Error names the bad value.
absl::Status SetLogLevel(const std::string& level);

// Process-wide settings every simcov binary starts with, before it starts
// threads: abseil's mutex deadlock detection off (Debian's abseil has it on;
// it keeps a global lock graph that every gRPC mutex acquisition updates),
// and glibc's malloc thresholds fixed, so that freed memory is kept.
void SetUpProcess();

// Splits "HOST:PORT" ("[::1]:5" for IPv6). Error names the bad value.
absl::Status ParseHostPort(const std::string& address, std::string* host,
                           int* port);

// Builds and runs a server with `services` until SIGTERM/SIGINT, then calls
// `on_shutdown` (to release handlers blocked in long calls) and stops.
// Returns the process exit code: 0 after a clean stop, 1 if it could not
// start (the reason is logged).
int RunServer(const ServerOptions& options,
              const std::vector<grpc::Service*>& services,
              std::function<void()> on_shutdown = {});

}  // namespace simcov::rpc

#endif  // SIMCOV_SERVICES_COMMON_SERVER_H_
