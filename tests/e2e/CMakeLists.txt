# Whole missions through every process (simcov run).
simcov_add_test(mission_e2e_test SOURCES mission_e2e_test.cc
                LIBS simcov::rpc_client nlohmann_json::nlohmann_json
                LABELS e2e TIMEOUT 1500)
target_compile_definitions(mission_e2e_test
                           PRIVATE SIMCOV_SOURCE_DIR="${SIMCOV_SOURCE_DIR}")
add_dependencies(mission_e2e_test simcov simcov-agent simcov-world
                 simcov-perception simcov-constellation simcov-broker)
