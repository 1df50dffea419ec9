# Superquadric model, fit and decomposition tree (paper §II, docs/method.md §3-4).
add_library(dtgrasp_superquadric
  superquadric.cpp
  fit.cpp
  decomposition.cpp
)
add_library(dtgrasp::superquadric ALIAS dtgrasp_superquadric)
target_include_directories(dtgrasp_superquadric PUBLIC ${PROJECT_SOURCE_DIR}/common)
# nanoflann (header-only, libnanoflann-dev) finds the distances between parts. The surface
# mesh (for pictures and as the sampling domain) is built here, on geometry's ring stack.
target_link_libraries(dtgrasp_superquadric
  PUBLIC dtgrasp::geometry Eigen3::Eigen)
