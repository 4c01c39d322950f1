// simcov-constellation: the stateless constellation service (Sec. 4.1 and
// 4.3). Usage: simcov-constellation [--listen HOST:PORT] [--log-level L]
#include <CLI/CLI.hpp>

#include "services/common/server.h"
#include "services/constellation/rpc/constellation_service.h"

int main(int argc, char** argv) {
  CLI::App app{
      "simcov constellation service: delta, partitions and k-view "
      "constellations (NSGA-II)"};
  simcov::rpc::ServerOptions options;
  simcov::rpc::AddServerFlags(app, options);
  CLI11_PARSE(app, argc, argv);
  simcov::constellation::ConstellationServiceImpl service;
  return simcov::rpc::RunServer(options, {&service});
}
