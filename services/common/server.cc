#include "services/common/server.h"

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/health_check_service_interface.h>
#include <malloc.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"

namespace simcov::rpc {
namespace {

// Self-pipe: the signal handler only writes a byte; a watcher thread does the
// shutdown work outside signal context.
int g_signal_pipe[2] = {-1, -1};

void OnSignal(int signo) {
  const char byte = static_cast<char>(signo);
  [[maybe_unused]] ssize_t n = write(g_signal_pipe[1], &byte, 1);
}

bool InstallSignalHandlers() {
  if (pipe(g_signal_pipe) != 0) return false;
  struct sigaction action = {};
  action.sa_handler = OnSignal;
  sigemptyset(&action.sa_mask);
  return sigaction(SIGTERM, &action, nullptr) == 0 &&
         sigaction(SIGINT, &action, nullptr) == 0;
}

}  // namespace

void AddServerFlags(CLI::App& app, ServerOptions& options) {
  app.add_option("--listen", options.listen,
                 "HOST:PORT to listen on (port 0 picks a free port)")
      ->capture_default_str();
  app.add_option("--log-level", options.log_level,
                 "trace, debug, info, warn, error or off")
      ->capture_default_str();
}

void SetUpProcess() {
  absl::SetMutexDeadlockDetectionMode(absl::OnDeadlockCycle::kIgnore);
  // Frames and messages of the same few sizes are allocated and freed every
  // tick: fixed thresholds keep glibc from handing their pages back to the
  // kernel and faulting them in again on the next one (page faults are
  // dear on a virtual machine).
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
}

absl::Status SetLogLevel(const std::string& level) {
  const auto parsed = spdlog::level::from_str(level);
  if (parsed == spdlog::level::off && level != "off") {
    return absl::InvalidArgumentError(
        absl::StrCat("--log-level must be one of trace, debug, info, warn, "
                     "error, off; got '",
                     level, "'"));
  }
  spdlog::set_level(parsed);
  return absl::OkStatus();
}

absl::Status ParseHostPort(const std::string& address, std::string* host,
                           int* port) {
  const size_t colon = address.rfind(':');
  if (colon == std::string::npos || colon == 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("address must be HOST:PORT, got '", address, "'"));
  }
  int value = -1;
  if (!absl::SimpleAtoi(address.substr(colon + 1), &value) || value < 0 ||
      value > 65535) {
    return absl::InvalidArgumentError(
        absl::StrCat("port in '", address, "' must be an integer in 0..65535"));
  }
  *host = address.substr(0, colon);
  *port = value;
  return absl::OkStatus();
}

int RunServer(const ServerOptions& options,
              const std::vector<grpc::Service*>& services,
              std::function<void()> on_shutdown) {
  SetUpProcess();
  if (absl::Status s = SetLogLevel(options.log_level); !s.ok()) {
    spdlog::error("{}", std::string(s.message()));
    return 1;
  }
  std::string host;
  int requested_port = 0;
  if (absl::Status s = ParseHostPort(options.listen, &host, &requested_port);
      !s.ok()) {
    spdlog::error("--listen: {}", std::string(s.message()));
    return 1;
  }
  if (!InstallSignalHandlers()) {
    spdlog::error("cannot install signal handlers");
    return 1;
  }

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  int bound_port = 0;
  builder.AddListeningPort(options.listen, grpc::InsecureServerCredentials(),
                           &bound_port);
  builder.SetMaxReceiveMessageSize(64 << 20);
  builder.SetMaxSendMessageSize(64 << 20);
  for (grpc::Service* service : services) builder.RegisterService(service);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (!server || bound_port == 0) {
    spdlog::error("cannot listen on {}", options.listen);
    return 1;
  }
  server->GetHealthCheckService()->SetServingStatus(true);
  std::printf("listening on %s:%d\n", host.c_str(), bound_port);
  std::fflush(stdout);
  spdlog::info("listening on {}:{}", host, bound_port);

  std::thread watcher([&] {
    char byte = 0;
    while (read(g_signal_pipe[0], &byte, 1) < 0 && errno == EINTR) {
    }
    spdlog::info("signal {} received, shutting down", static_cast<int>(byte));
    server->GetHealthCheckService()->SetServingStatus(false);
    if (on_shutdown) on_shutdown();
    // In-flight calls get one second, then are cancelled.
    server->Shutdown(std::chrono::system_clock::now() +
                     std::chrono::milliseconds(1000));
  });
  server->Wait();
  watcher.join();
  return 0;
}

}  // namespace simcov::rpc
