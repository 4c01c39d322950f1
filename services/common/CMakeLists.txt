# The bootstrap every simcov server and client shares. Clients link
# simcov::rpc_client; servers link simcov::rpc_common (client + server).
add_library(simcov_rpc_client status.cc client.cc supervisor.cc)
add_library(simcov::rpc_client ALIAS simcov_rpc_client)
target_link_libraries(
  simcov_rpc_client PUBLIC simcov::proto gRPC::grpc++ absl::status
                           absl::statusor absl::strings spdlog::spdlog)

add_library(simcov_rpc_common server.cc)
add_library(simcov::rpc_common ALIAS simcov_rpc_common)
target_link_libraries(
  simcov_rpc_common
  PUBLIC simcov::rpc_client CLI11::CLI11
  PRIVATE gRPC::grpc++_reflection)

add_executable(simcov-probe probe_main.cc)
target_link_libraries(simcov-probe PRIVATE simcov::rpc_client CLI11::CLI11)

add_executable(simcov-testd testing/testd_main.cc)
target_link_libraries(simcov-testd PRIVATE simcov::rpc_common)

simcov_add_test(server_test SOURCES server_test.cc
                LIBS simcov::rpc_client simcov_reflection_client_proto)
simcov_add_test(supervisor_test SOURCES supervisor_test.cc
                LIBS simcov::rpc_client)
add_dependencies(server_test simcov-testd)
add_dependencies(supervisor_test simcov-testd)
