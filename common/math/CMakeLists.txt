# Header-only: the notation table, the interface ranges, config errors, a clock, the
# seeded RNG and a median, shared by every other folder.
add_library(dtgrasp_math INTERFACE)
add_library(dtgrasp::math ALIAS dtgrasp_math)
target_include_directories(dtgrasp_math INTERFACE ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(dtgrasp_math INTERFACE Eigen3::Eigen)
