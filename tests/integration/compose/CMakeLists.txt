# The deployment (docker/): what can be checked without a Docker engine.

# The compose file validates (Debian's docker-compose).
# Run by name, so a missing tool fails the test instead of hiding it.
add_test(NAME deployment_compose_config
         COMMAND docker-compose -f
                 ${SIMCOV_SOURCE_DIR}/docker/docker-compose.yml config -q)
set_tests_properties(deployment_compose_config PROPERTIES LABELS deployment)

# The Dockerfile lints clean (npm's dockerfile-utils, from tests/browser's
# lock file).
add_test(NAME deployment_dockerfile_lint
         COMMAND ${SIMCOV_SOURCE_DIR}/tests/browser/node_modules/.bin/dockerfile-utils
                 lint ${SIMCOV_SOURCE_DIR}/docker/Dockerfile)
set_tests_properties(
  deployment_dockerfile_lint PROPERTIES FIXTURES_REQUIRED
  dashboard_browser_node_modules LABELS deployment)

# Every compose service's exact command and environment as local processes
# (host names mapped to 127.0.0.1, a throwaway PostgreSQL for the postgres
# service), one mission of the cli service's default command through them,
# completed and found through the dashboard API. By hand:
#   build/bin/dashboard_fixture --missions 0 -- python3 \
#     tests/integration/compose/compose_commands_test.py \
#     docker/docker-compose.yml build/bin . build/compose-logs
add_test(
  NAME deployment_compose_commands
  COMMAND
    dashboard_fixture --missions 0 -- python3
    ${CMAKE_CURRENT_SOURCE_DIR}/compose_commands_test.py
    ${SIMCOV_SOURCE_DIR}/docker/docker-compose.yml $<TARGET_FILE_DIR:simcov>
    ${SIMCOV_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/logs)
set_tests_properties(deployment_compose_commands
                     PROPERTIES LABELS "deployment;postgres" TIMEOUT 300)
