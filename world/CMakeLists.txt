# Shared geometry and camera model (no physics engine, no transport).
add_library(simcov_geometry geometry.cc)
add_library(simcov::geometry ALIAS simcov_geometry)
target_link_libraries(simcov_geometry PUBLIC Eigen3::Eigen absl::status
                                             absl::strings)

simcov_add_test(geometry_test SOURCES geometry_test.cc LIBS simcov::geometry)
