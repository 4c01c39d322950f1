# The simcov command.
add_subdirectory(study)

add_library(
  simcov_cli
  mission.cc
  run_cmd.cc
  missions_cmd.cc
  db_cmd.cc
  scenario_cmd.cc
  constellation_cmd.cc
  sweep_cmd.cc
  report_cmd.cc
  compare_cmd.cc
  dashboard_cmd.cc)
add_library(simcov::cli ALIAS simcov_cli)
target_link_libraries(
  simcov_cli
  PUBLIC simcov::rpc_client simcov::storage simcov::scenario simcov::geometry
         simcov::study simcov::dashboard CLI11::CLI11
         nlohmann_json::nlohmann_json absl::str_format absl::time)
target_compile_definitions(simcov_cli PRIVATE SIMCOV_VERSION="${PROJECT_VERSION}")

add_executable(simcov main.cc)
target_link_libraries(simcov PRIVATE simcov::cli)

# `missions list` / `missions show` output, without a database.
simcov_add_test(
  cli_missions_test
  SOURCES missions_cmd_test.cc missions_cmd.cc
  LIBS simcov::storage simcov::storage_testing CLI11::CLI11
       nlohmann_json::nlohmann_json absl::str_format absl::time)
