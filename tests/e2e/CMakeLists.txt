# Whole missions through every process (simcov run). One CTest entry per
# group of missions, so that `ctest -j` runs them side by side.
add_executable(mission_e2e_test mission_e2e_test.cc)
target_link_libraries(
  mission_e2e_test PRIVATE simcov::rpc_client nlohmann_json::nlohmann_json
                           GTest::gtest GTest::gtest_main)
target_compile_definitions(mission_e2e_test
                           PRIVATE SIMCOV_SOURCE_DIR="${SIMCOV_SOURCE_DIR}")
add_dependencies(mission_e2e_test simcov simcov-agent simcov-world
                 simcov-perception simcov-constellation simcov-broker)

# NAME|FILTER pairs.
set(groups
    "a_ad_ob|ScenarioA/Mission.*AD_k2*:ScenarioA/Mission.*OB*"
    "a_sb_fp|ScenarioA/Mission.*SB*:ScenarioA/Mission.*FP*"
    "a_k1_k3|ScenarioA/Mission.*k1*:ScenarioA/Mission.*k3*"
    "b_ad_ob|ScenarioB/Mission.*AD_k2*:ScenarioB/Mission.*OB*"
    "b_sb_fp_k1|ScenarioB/Mission.*SB*:ScenarioB/Mission.*FP*:ScenarioB/Mission.*k1*"
    "b_k3|ScenarioB/Mission.*k3*"
    "loss_events|Loss/*:Events/*"
    "determinism_bad_input|MissionE2EDeterminism.*:MissionE2EBadInput.*"
    "navigation_safety|Scenes/NavigationSafety.*")
# The rest of the grid (every variant at k = 1-3 on both scenarios): `make
# e2e` runs these too (label e2e_full); `make test` leaves them out.
set(full_groups "a_full|FullGridA/*" "b_full_k1|FullGridB/Mission.*k1*"
                "b_full_k3|FullGridB/Mission.*k3*")
foreach(group IN LISTS groups full_groups)
  string(REPLACE "|" ";" parts "${group}")
  list(GET parts 0 suffix)
  list(GET parts 1 filter)
  add_test(NAME mission_e2e_${suffix} COMMAND mission_e2e_test
                                              --gtest_filter=${filter})
  if(group IN_LIST full_groups)
    set(labels "e2e;e2e_full")
  else()
    set(labels e2e)
  endif()
  set_tests_properties(mission_e2e_${suffix} PROPERTIES LABELS "${labels}"
                                                        TIMEOUT 1500)
endforeach()
