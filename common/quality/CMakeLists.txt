# Ferrari–Canny ε and hull volume: contact wrenches, the fast exact ε, qhull reference,
# the plain-text contacts file. qhull stays private (internal.h carries no qhull types).
add_library(dtgrasp_quality
  quality.cpp
  fast_epsilon.cpp
  qhull_hull.cpp
  contacts_file.cpp
)
add_library(dtgrasp::quality ALIAS dtgrasp_quality)
target_include_directories(dtgrasp_quality PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(dtgrasp_quality
  PUBLIC Eigen3::Eigen
  PRIVATE dtgrasp::math Qhull::qhull_r)
