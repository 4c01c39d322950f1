# Benchmarks: one subfolder per component; `make bench` runs every binary
# registered with simcov_add_bench().
foreach(dir world constellation perception storage dashboard agents mission)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
