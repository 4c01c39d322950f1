# simcov dashboard: JSON API and web page over the mission store.

# The page, compiled into the binary (served from memory, no files needed).
set(SIMCOV_DASHBOARD_WEB_FILES index.html style.css app.js charts.js)
set(SIMCOV_DASHBOARD_WEB_CC ${CMAKE_CURRENT_BINARY_DIR}/web_embedded.cc)
list(TRANSFORM SIMCOV_DASHBOARD_WEB_FILES PREPEND
     ${CMAKE_CURRENT_SOURCE_DIR}/web/ OUTPUT_VARIABLE SIMCOV_DASHBOARD_WEB_PATHS)
add_custom_command(
  OUTPUT ${SIMCOV_DASHBOARD_WEB_CC}
  COMMAND ${CMAKE_COMMAND} -DOUT=${SIMCOV_DASHBOARD_WEB_CC}
          -DWEB_DIR=${CMAKE_CURRENT_SOURCE_DIR}/web
          "-DWEB_FILES=${SIMCOV_DASHBOARD_WEB_FILES}" -P
          ${CMAKE_CURRENT_SOURCE_DIR}/embed_web.cmake
  DEPENDS ${SIMCOV_DASHBOARD_WEB_PATHS}
          ${CMAKE_CURRENT_SOURCE_DIR}/embed_web.cmake
  COMMENT "Embedding the dashboard page"
  VERBATIM)

# HTTP-independent core: query parsing, JSON, the connection pool.
add_library(simcov_dashboard_core core/api.cc core/store_pool.cc
                                  core/options.cc core/scene.cc)
add_library(simcov::dashboard_core ALIAS simcov_dashboard_core)
target_link_libraries(
  simcov_dashboard_core
  PUBLIC simcov::storage simcov::scenario absl::status absl::statusor
         nlohmann_json::nlohmann_json
  PRIVATE absl::strings)

# Debian's cpp-httplib comes compiled (libcpp-httplib.so) with its header.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SIMCOV_HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)

# The server (the one translation unit that includes httplib.h).
add_library(simcov_dashboard server.cc ${SIMCOV_DASHBOARD_WEB_CC})
add_library(simcov::dashboard ALIAS simcov_dashboard)
target_link_libraries(
  simcov_dashboard
  PUBLIC simcov::dashboard_core
  PRIVATE simcov::storage absl::strings spdlog::spdlog Threads::Threads
          PkgConfig::SIMCOV_HTTPLIB)

add_executable(simcov-dashboard main.cc)
target_link_libraries(simcov-dashboard PRIVATE simcov::dashboard CLI11::CLI11)

simcov_add_test(dashboard_api_test SOURCES core/api_test.cc
                core/store_pool_test.cc core/options_test.cc
                LIBS simcov::dashboard_core simcov::storage_testing)
simcov_add_test(dashboard_server_test SOURCES server_test.cc
                LIBS simcov::dashboard simcov::storage simcov::storage_testing
                     PkgConfig::SIMCOV_HTTPLIB LABELS postgres)

# Stored sample missions with real scenario scenes (browser test, bench).
add_library(simcov_dashboard_testing testing/sample_data.cc)
add_library(simcov::dashboard_testing ALIAS simcov_dashboard_testing)
target_link_libraries(
  simcov_dashboard_testing
  PUBLIC simcov::storage
  PRIVATE simcov::dashboard_core simcov::storage_testing simcov::scenario
          nlohmann_json::nlohmann_json absl::strings)
