# A drone's own map from its depth frames, the planner on it, reciprocal
# collision avoidance between drones (ORCA), the navigator that flies with
# them, and the things the map shows around a place. Plain C++: no
# transport, no world library.
add_library(simcov_agent_nav height_map.cc navigator.cc navigator_control.cc
                             orca.cc planner.cc seen_obstacles.cc)
add_library(simcov::agent_nav ALIAS simcov_agent_nav)
target_link_libraries(simcov_agent_nav PUBLIC simcov::geometry Eigen3::Eigen
                                              absl::status absl::strings)

# Test-only: depth frames ray-cast into simple prism scenes.
add_library(simcov_agent_nav_testing testing/synthetic_frames.cc)
add_library(simcov::agent_nav_testing ALIAS simcov_agent_nav_testing)
target_link_libraries(simcov_agent_nav_testing PUBLIC simcov::agent_nav)

simcov_add_test(agent_nav_height_map_test SOURCES height_map_test.cc
                LIBS simcov::agent_nav simcov::agent_nav_testing)
simcov_add_test(agent_nav_planner_test SOURCES planner_test.cc
                LIBS simcov::agent_nav simcov::agent_nav_testing)
simcov_add_test(agent_nav_orca_test SOURCES orca_test.cc
                LIBS simcov::agent_nav)
simcov_add_test(agent_nav_seen_obstacles_test SOURCES seen_obstacles_test.cc
                LIBS simcov::agent_nav simcov::agent_nav_testing)
simcov_add_test(agent_nav_navigator_test SOURCES navigator_test.cc
                LIBS simcov::agent_nav simcov::agent_nav_testing)
