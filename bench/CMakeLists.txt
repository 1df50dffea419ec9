# Benchmarks: each prints ratios measured side by side in one run (bench/<area>/).
# They are built with the project but are not tests: run them by hand (see README).
foreach(area superquadric quality hand sim environment planner pipeline)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
