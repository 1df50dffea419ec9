# Serialisation only: protobuf helpers (JSON for the CLI, binary files on disk:
# archive/archive.h) and conversions of the libraries' types to and from the archive
# schema (convert, tree, grasp, plan). Hashing and caching are common/cache.
add_library(dtgrasp_archive
  archive.cpp
  convert.cpp
  tree.cpp
  grasp.cpp
  plan.cpp
)
add_library(dtgrasp::archive ALIAS dtgrasp_archive)
target_include_directories(dtgrasp_archive PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(dtgrasp_archive PUBLIC dtgrasp::archive_proto dtgrasp::geometry dtgrasp::superquadric dtgrasp::sim dtgrasp::planner)
