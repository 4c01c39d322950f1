# Decision engine of the drone agent: role machine, Algorithm 1, bidding,
# exploration, observation and covering behaviours. No transport.
add_library(simcov_agent_core
  agent.cc
  agent_context.cc
  allocation.cc
  auctioneer.cc
  auctioneer_book.cc
  config.cc
  explored_map.cc
  explorer.cc
  known_models.cc
  motion.cc
  observer.cc
  plan_refinement.cc
  role_machine.cc
  team_member.cc
)
add_library(simcov::agent_core ALIAS simcov_agent_core)
target_link_libraries(simcov_agent_core
  PUBLIC simcov::geometry simcov::agent_nav Eigen3::Eigen absl::status
         absl::statusor
  PRIVATE absl::strings)

simcov_add_test(agent_core_explorer_test SOURCES explorer_test.cc
                LIBS simcov::agent_core)
simcov_add_test(agent_core_explored_map_test SOURCES explored_map_test.cc
                LIBS simcov::agent_core)
simcov_add_test(agent_core_known_models_test SOURCES known_models_test.cc
                LIBS simcov::agent_core)
simcov_add_test(agent_core_plan_refinement_test
                SOURCES plan_refinement_test.cc LIBS simcov::agent_core)
simcov_add_test(agent_core_allocation_test SOURCES allocation_test.cc
                LIBS simcov::agent_core)
simcov_add_test(agent_core_protocol_test
                SOURCES protocol_test.cc fake_world_test_util.cc
                LIBS simcov::agent_core simcov::agent_nav_testing)
# Whole fake-world missions, every drone mapping its rendered frames: some
# 4 CPU-minutes.
simcov_add_test(agent_core_mission_test
                SOURCES mission_test.cc fake_world_test_util.cc
                LIBS simcov::agent_core simcov::agent_nav_testing
                TIMEOUT 900)
simcov_add_test(agent_core_agent_trace_test
                SOURCES agent_trace_test.cc fake_world_test_util.cc
                LIBS simcov::agent_core simcov::agent_nav_testing
                TIMEOUT 900)
simcov_add_test(agent_core_role_machine_test SOURCES role_machine_test.cc
                LIBS simcov::agent_core)
simcov_add_test(agent_core_motion_test SOURCES motion_test.cc
                LIBS simcov::agent_core simcov::agent_nav_testing)
simcov_add_test(agent_core_observer_test SOURCES observer_test.cc
                LIBS simcov::agent_core simcov::agent_nav_testing)
simcov_add_test(agent_core_team_member_test SOURCES team_member_test.cc
                LIBS simcov::agent_core)
simcov_add_test(agent_core_auctioneer_test SOURCES auctioneer_test.cc
                LIBS simcov::agent_core)

# The drone's own map and planner (nav/), built from its depth frames, and
# reciprocal avoidance of peers.
add_subdirectory(nav)
