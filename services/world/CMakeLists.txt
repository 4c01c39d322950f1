# simcov world service: gRPC adapters over the world domain (world/).
add_library(simcov_world_rpc rpc/convert.cc rpc/world_service.cc)
add_library(simcov::world_rpc ALIAS simcov_world_rpc)
target_link_libraries(
  simcov_world_rpc
  PUBLIC simcov::world simcov::proto simcov::rpc_common gRPC::grpc++
  PRIVATE spdlog::spdlog)

add_executable(simcov-world main.cc)
target_link_libraries(simcov-world PRIVATE simcov::world_rpc
                                           simcov::rpc_common CLI11::CLI11)

simcov_add_test(world_service_test SOURCES rpc/world_service_test.cc
                LIBS simcov::world_rpc simcov::rpc_client TIMEOUT 300)
