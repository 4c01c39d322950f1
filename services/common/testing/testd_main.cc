// simcov-testd: a server with nothing but the common bootstrap (health and
// reflection), used to test the bootstrap and the supervisor.
#include <signal.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <thread>

#include "services/common/server.h"

int main(int argc, char** argv) {
  CLI::App app{"simcov-testd: health and reflection only"};
  simcov::rpc::ServerOptions options;
  simcov::rpc::AddServerFlags(app, options);
  int exit_after_ms = 0;
  int spin_ms = 0;
  bool fail_at_start = false;
  app.add_option("--exit-after-ms", exit_after_ms,
                 "exit with code 3 this long after start (0 = never)");
  app.add_option("--spin-ms", spin_ms,
                 "busy-loop this long on the CPU before listening");
  app.add_flag("--fail-at-start", fail_at_start,
               "write to stderr and exit 4 before listening");
  CLI11_PARSE(app, argc, argv);
  if (fail_at_start) {
    std::fprintf(stderr, "testd: refusing to start as asked\n");
    return 4;
  }
  const auto spin_until =
      std::chrono::steady_clock::now() + std::chrono::milliseconds(spin_ms);
  for (volatile int sink = 0; std::chrono::steady_clock::now() < spin_until;) {
    sink = sink + 1;
  }
  if (exit_after_ms > 0) {
    std::thread([exit_after_ms] {
      std::this_thread::sleep_for(std::chrono::milliseconds(exit_after_ms));
      std::fprintf(stderr, "testd: exiting after %d ms as asked\n",
                   exit_after_ms);
      std::fflush(stderr);
      _exit(3);
    }).detach();
  }
  return simcov::rpc::RunServer(options, {});
}
