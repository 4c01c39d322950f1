// simcov-probe: exits 0 when the gRPC server at ADDRESS reports SERVING.
// Used as the health check of deployed services.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>

#include "services/common/client.h"

int main(int argc, char** argv) {
  CLI::App app{"simcov-probe: check a simcov server's gRPC health"};
  std::string address;
  std::string service;
  int timeout_ms = 2000;
  app.add_option("address", address, "HOST:PORT of the server")->required();
  app.add_option("--service", service, "service name ('' = whole server)");
  app.add_option("--timeout-ms", timeout_ms, "how long to wait")
      ->check(CLI::Range(1, 600000));
  CLI11_PARSE(app, argc, argv);
  absl::Status status = simcov::rpc::WaitForServing(
      simcov::rpc::MakeChannel(address), std::chrono::milliseconds(timeout_ms),
      service);
  if (!status.ok()) {
    std::fprintf(stderr, "%s: %s\n", address.c_str(),
                 std::string(status.message()).c_str());
    return 1;
  }
  std::printf("%s: SERVING\n", address.c_str());
  return 0;
}
