# Procedural test objects (box, sphere, ..., mug): watertight meshes every later test uses.
add_library(dtgrasp_objects
  procedural.cpp
  primitives.cpp
  revolution.cpp
  mug.cpp
  mesh_builders.cpp
)
add_library(dtgrasp::objects ALIAS dtgrasp_objects)
target_include_directories(dtgrasp_objects PUBLIC ${PROJECT_SOURCE_DIR}/common)
# superquadric: MakeSuperquadric is the superquadric library's surface mesh.
target_link_libraries(dtgrasp_objects PUBLIC dtgrasp::geometry Eigen3::Eigen PRIVATE dtgrasp::superquadric)
