# protobuf helpers: JSON for the CLI, binary files on disk (archive/archive.h), and
# conversions from the libraries' types (archive/convert.h).
add_library(dtgrasp_archive
  archive.cpp
  convert.cpp
  cache.cpp
  tree.cpp
  grasp.cpp
  plan.cpp
)
add_library(dtgrasp::archive ALIAS dtgrasp_archive)
target_include_directories(dtgrasp_archive PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(dtgrasp_archive PUBLIC dtgrasp::archive_proto dtgrasp::geometry dtgrasp::superquadric dtgrasp::sim dtgrasp::planner)
