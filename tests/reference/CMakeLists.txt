# GraspIt!'s results for the Barrett on the procedural objects (tests/data), read into
# structs and compared with dtgrasp's simulation; bench/sim/graspit_agreement.cpp reports it.
add_library(dtgrasp_graspit_reference STATIC graspit_reference.cpp)
add_library(dtgrasp::graspit_reference ALIAS dtgrasp_graspit_reference)
target_include_directories(dtgrasp_graspit_reference PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(dtgrasp_graspit_reference PUBLIC dtgrasp::sim Eigen3::Eigen PRIVATE dtgrasp::objects dtgrasp::math)
target_compile_definitions(dtgrasp_graspit_reference PRIVATE DTGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

dtgrasp_add_test(NAME graspit_reference_test SOURCES graspit_reference_test.cpp
  LIBS dtgrasp::graspit_reference dtgrasp::objects dtgrasp::quality)
