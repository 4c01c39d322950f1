# Whole-mission speed: simcov run with every service and agent in its own
# process, and where the CPU goes.
simcov_add_bench(bench_mission SOURCES bench_mission.cc
                 LIBS nlohmann_json::nlohmann_json absl::strings)
target_compile_definitions(bench_mission
                           PRIVATE SIMCOV_SOURCE_DIR="${SIMCOV_SOURCE_DIR}")
add_dependencies(bench_mission simcov simcov-agent simcov-world
                 simcov-perception simcov-constellation simcov-broker)

# An agent that takes no decision, for `bench_mission --null-agents`.
add_executable(bench_null_agent null_agent.cc)
target_link_libraries(bench_null_agent PRIVATE simcov::proto simcov::rpc_client
                                               simcov::rpc_common absl::strings)
add_dependencies(bench_mission bench_null_agent)
