# The decomposition-tree grasp planner: candidates on the tree's superquadrics, the
# greedy / full / single-level planner on a thread pool, ranking and distinct grasps, and
# local refinement of the best grasps (NLopt).
add_library(dtgrasp_planner
  candidates.cpp
  ranking.cpp
  planner.cpp
  worker_pool.cpp
  scale.cpp
  refine.cpp
)
add_library(dtgrasp::planner ALIAS dtgrasp_planner)
target_include_directories(dtgrasp_planner PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(dtgrasp_planner
  PUBLIC dtgrasp::superquadric dtgrasp::sim dtgrasp::hand dtgrasp::environment Eigen3::Eigen
  PRIVATE dtgrasp::quality NLopt::nlopt Threads::Threads)
