# Shared geometry and camera model (no physics engine, no transport).
add_library(simcov_geometry geometry.cc)
add_library(simcov::geometry ALIAS simcov_geometry)
target_link_libraries(simcov_geometry PUBLIC Eigen3::Eigen absl::status
                                             absl::strings)

simcov_add_test(geometry_test SOURCES geometry_test.cc LIBS simcov::geometry)

# Scenario files on their own (yaml-cpp), usable without the simulation.
add_library(simcov_scenario scenario.cc scenario_generator.cc)
add_library(simcov::scenario ALIAS simcov_scenario)
target_link_libraries(
  simcov_scenario
  PUBLIC simcov::geometry absl::status absl::statusor absl::strings
  PRIVATE yaml-cpp)

# The world's domain: scene, motion, depth camera, capture checks, engine.
# Bullet is private to collision_scene.cc.
add_library(
  simcov_world
  config.cc
  decompose.cc
  scene_model.cc
  ray_caster.cc
  depth_camera.cc
  motion.cc
  coverage.cc
  capture.cc
  collision_scene.cc
  simulation.cc
  mission_host.cc)
add_library(simcov::world ALIAS simcov_world)
target_link_libraries(
  simcov_world
  PUBLIC simcov::scenario simcov::geometry absl::status absl::statusor
         absl::strings absl::str_format
  PRIVATE ${BULLET_LIBRARIES} spdlog::spdlog)
target_include_directories(simcov_world PRIVATE ${BULLET_INCLUDE_DIRS})

simcov_add_test(scenario_test SOURCES scenario_test.cc LIBS simcov::scenario)
target_compile_definitions(scenario_test PRIVATE SIMCOV_SOURCE_DIR="${SIMCOV_SOURCE_DIR}")
simcov_add_test(decompose_test SOURCES decompose_test.cc LIBS simcov::world)
simcov_add_test(ray_caster_test SOURCES ray_caster_test.cc LIBS simcov::world)
target_compile_definitions(ray_caster_test PRIVATE SIMCOV_SOURCE_DIR="${SIMCOV_SOURCE_DIR}")
simcov_add_test(motion_test SOURCES motion_test.cc LIBS simcov::world)
simcov_add_test(capture_test SOURCES capture_test.cc LIBS simcov::world)
simcov_add_test(simulation_test SOURCES simulation_test.cc LIBS simcov::world)
target_compile_definitions(simulation_test PRIVATE SIMCOV_SOURCE_DIR="${SIMCOV_SOURCE_DIR}")
