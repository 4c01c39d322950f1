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

# compose_commands_test.py (every compose service's command and environment
# as local processes, one mission through them, found through the dashboard
# API) is not registered yet: it needs `simcov run` to complete a mission,
# which it does not do yet. Run it by hand with
#   dashboard_fixture --missions 0 -- python3 compose_commands_test.py \
#     docker/docker-compose.yml build/bin . build/compose-logs
