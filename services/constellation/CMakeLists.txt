# Constellation service: Eq. (1)-(4) of the paper, NSGA-II via pagmo2.
add_library(simcov_constellation_core
            core/options.cc core/delta.cc core/partitions.cc core/rig.cc
            core/nsga2.cc core/planner.cc)
add_library(simcov::constellation_core ALIAS simcov_constellation_core)
target_link_libraries(
  simcov_constellation_core
  PUBLIC simcov::geometry absl::status absl::statusor absl::strings
         absl::str_format absl::inlined_vector
  PRIVATE Pagmo::pagmo)

simcov_add_test(constellation_core_test
                SOURCES core/delta_test.cc core/partitions_test.cc
                        core/planner_test.cc
                LIBS simcov::constellation_core)

add_library(simcov_constellation_rpc rpc/convert.cc rpc/constellation_service.cc)
add_library(simcov::constellation_rpc ALIAS simcov_constellation_rpc)
target_link_libraries(
  simcov_constellation_rpc
  PUBLIC simcov::constellation_core simcov::proto gRPC::grpc++
  PRIVATE simcov::rpc_client absl::str_format)

add_executable(simcov-constellation main.cc)
target_link_libraries(simcov-constellation PRIVATE simcov::constellation_rpc
                                                   simcov::rpc_common)

simcov_add_test(constellation_service_test
                SOURCES rpc/constellation_service_test.cc
                LIBS simcov::constellation_rpc simcov::rpc_client)
add_dependencies(constellation_service_test simcov-constellation)

# libFuzzer run (clang, separate build under <build>/fuzz): the request
# validator and the planner on random requests, 22 s, no crash allowed.
find_program(SIMCOV_CLANGXX NAMES clang++ clang++-14)
if(SIMCOV_CLANGXX)
  add_test(NAME constellation_fuzz
           COMMAND ${SIMCOV_SOURCE_DIR}/scripts/fuzz.sh ${CMAKE_BINARY_DIR} 22)
  set_tests_properties(constellation_fuzz PROPERTIES LABELS fuzz TIMEOUT 600
                       ENVIRONMENT "FUZZ_CXX=${SIMCOV_CLANGXX}")
endif()
