# Content hashes, the on-disk cache of protobuf messages, and the cached decomposition
# (a mesh's tree keyed by a hash of the mesh and the parameters).
add_library(dtgrasp_cache
  cache.cpp
  decomposition_cache.cpp
)
add_library(dtgrasp::cache ALIAS dtgrasp_cache)
target_include_directories(dtgrasp_cache PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(dtgrasp_cache PUBLIC dtgrasp::archive dtgrasp::geometry dtgrasp::superquadric)
