# Stand-alone clang build of the constellation request fuzzer (libFuzzer +
# AddressSanitizer). Configured by scripts/fuzz.sh, not by the main build:
#   cmake -S services/constellation/fuzz -B <build>/fuzz \
#         -DCMAKE_CXX_COMPILER=clang++ -G Ninja
cmake_minimum_required(VERSION 3.25)
project(simcov_constellation_fuzz LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "the fuzzer needs clang (-DCMAKE_CXX_COMPILER=clang++)")
endif()

get_filename_component(SIMCOV_SOURCE_DIR ../../.. ABSOLUTE
                       BASE_DIR ${CMAKE_CURRENT_SOURCE_DIR})
find_package(absl CONFIG REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(Pagmo CONFIG REQUIRED)

set(SAN -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
add_executable(
  constellation_request_fuzzer
  request_fuzzer.cc
  ${SIMCOV_SOURCE_DIR}/world/geometry.cc
  ${SIMCOV_SOURCE_DIR}/services/constellation/core/options.cc
  ${SIMCOV_SOURCE_DIR}/services/constellation/core/delta.cc
  ${SIMCOV_SOURCE_DIR}/services/constellation/core/partitions.cc
  ${SIMCOV_SOURCE_DIR}/services/constellation/core/rig.cc
  ${SIMCOV_SOURCE_DIR}/services/constellation/core/nsga2.cc
  ${SIMCOV_SOURCE_DIR}/services/constellation/core/planner.cc)
target_include_directories(constellation_request_fuzzer
                           PRIVATE ${SIMCOV_SOURCE_DIR})
target_compile_options(constellation_request_fuzzer PRIVATE ${SAN} -Wall
                                                            -Wextra)
target_link_options(constellation_request_fuzzer PRIVATE ${SAN})
target_link_libraries(
  constellation_request_fuzzer
  PRIVATE Eigen3::Eigen absl::status absl::statusor absl::strings
          absl::str_format absl::inlined_vector Pagmo::pagmo)
