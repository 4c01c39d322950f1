# Perception benchmarks: core latency on synthetic scenes, and the service
# with the world round trip.
simcov_add_bench(bench_perception_core SOURCES perception_core_bench.cc
                 LIBS simcov::perception_testing)
simcov_add_bench(bench_perception_service SOURCES perception_service_bench.cc
                 LIBS simcov::perception_rpc simcov::perception_testing
                      simcov::rpc_client)
target_compile_definitions(bench_perception_service
                           PRIVATE SIMCOV_SOURCE_DIR="${SIMCOV_SOURCE_DIR}")
add_dependencies(bench_perception_service simcov-world simcov-perception)
