add_library(dtgrasp_geometry
  triangle_mesh.cpp
  topology.cpp
  mass_properties.cpp
  mesh_io.cpp
  sampling.cpp
  summary.cpp
  orientation.cpp
  ring_stack.cpp
)
add_library(dtgrasp::geometry ALIAS dtgrasp_geometry)
target_include_directories(dtgrasp_geometry PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(dtgrasp_geometry
  PUBLIC dtgrasp::math Eigen3::Eigen
  PRIVATE assimp::assimp)
