# The environment's occupied space as an OctoMap octree: validated octree files and bytes,
# meshes and scans voxelised into it, scenes (table, bin, clutter), and culling: the hand's
# shapes at a candidate's start pose and swept along its approach against occupied space.
add_library(dtgrasp_environment
  octree_io.cpp
  voxelise.cpp
  scene.cpp
  culling.cpp
  point_cloud.cpp
)
add_library(dtgrasp::environment ALIAS dtgrasp_environment)
target_include_directories(dtgrasp_environment PUBLIC ${PROJECT_SOURCE_DIR}/common ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(dtgrasp_environment
  PUBLIC dtgrasp::geometry dtgrasp::hand dtgrasp::sim octomap octomath Eigen3::Eigen
  PRIVATE dtgrasp::objects)
