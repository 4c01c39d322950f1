# Cross-component tests over real processes.

# The dashboard in headless Chromium (tests/browser): a throwaway
# PostgreSQL with 12 sample missions (table, filter, sort, paging and study
# checks) and one mission flown by `simcov run` (scenario A, m = 4, k = 2,
# every service and agent as its own process), the simcov-dashboard binary,
# and tests/browser/dashboard.test.mjs driving /usr/bin/chromium through
# playwright-core; its mission view is checked on the flown mission.
# Screenshots land in this binary directory.
set(SIMCOV_BROWSER_DIR ${SIMCOV_SOURCE_DIR}/tests/browser)
add_executable(dashboard_fixture ${SIMCOV_BROWSER_DIR}/dashboard_fixture.cc)
target_link_libraries(
  dashboard_fixture PRIVATE simcov::dashboard_testing simcov::storage
                            simcov::storage_testing CLI11::CLI11)

add_test(NAME dashboard_browser_npm
         COMMAND ${CMAKE_COMMAND} -DDIR=${SIMCOV_BROWSER_DIR} -P
                 ${SIMCOV_BROWSER_DIR}/npm_ci.cmake)
set_tests_properties(dashboard_browser_npm PROPERTIES FIXTURES_SETUP
                     dashboard_browser_node_modules TIMEOUT 300)
add_test(
  NAME dashboard_browser_test
  COMMAND
    dashboard_fixture --dashboard $<TARGET_FILE:simcov-dashboard> --scenario
    ${SIMCOV_SOURCE_DIR}/scenarios/a.yaml --scenario
    ${SIMCOV_SOURCE_DIR}/scenarios/b.yaml --missions 12 --simcov
    $<TARGET_FILE:simcov> --fly ${SIMCOV_SOURCE_DIR}/scenarios/a.yaml
    --fly-drones 4 --fly-k 2 --log-dir
    ${CMAKE_CURRENT_BINARY_DIR}/dashboard-flight-logs -- node
    ${SIMCOV_BROWSER_DIR}/dashboard.test.mjs)
set_tests_properties(
  dashboard_browser_test
  PROPERTIES ENVIRONMENT
             "EXPECT_MISSIONS=13;SCREENSHOT_DIR=${CMAKE_CURRENT_BINARY_DIR}"
             FIXTURES_REQUIRED dashboard_browser_node_modules
             LABELS "postgres;browser"
             TIMEOUT 600)

# `simcov constellation` against a local and a standalone service.
add_executable(constellation_cli_test constellation_cli_test.cc)
target_link_libraries(
  constellation_cli_test PRIVATE simcov::rpc_client nlohmann_json::nlohmann_json
                                 GTest::gtest GTest::gtest_main)
add_dependencies(constellation_cli_test simcov simcov-constellation)
add_test(NAME constellation_cli_test COMMAND constellation_cli_test)

add_subdirectory(compose)

# `make demo` on a machine without a database: the mission lands in a fresh
# embedded cluster and `simcov missions list` shows it.
add_test(NAME demo_stores_its_mission
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/demo_test.sh ${SIMCOV_SOURCE_DIR}
                 ${CMAKE_BINARY_DIR})
set_tests_properties(demo_stores_its_mission PROPERTIES LABELS postgres
                                                        TIMEOUT 600)

# Exact constellation plans of the paper's scenarios, captured from their
# viewpoints and scored on the true surfaces, still cover the objects.
simcov_add_test(true_scoring_test SOURCES true_scoring_test.cc
                LIBS simcov::world simcov::constellation_core)
target_compile_definitions(true_scoring_test
                           PRIVATE SIMCOV_SOURCE_DIR="${SIMCOV_SOURCE_DIR}")
