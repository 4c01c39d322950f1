# Cross-component tests; unit tests sit next to the code they test.
foreach(dir integration e2e)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
