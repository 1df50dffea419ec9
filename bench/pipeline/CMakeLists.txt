# pipeline_bench: simulations per second in process and with 1 and 2 sim workers, mesh
# shipping, end-to-end latency. Run through scripts/with-loopback-dds.
add_executable(pipeline_bench pipeline_bench.cpp)
target_include_directories(pipeline_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests ${PROJECT_SOURCE_DIR}/tests/services)
target_compile_definitions(pipeline_bench PRIVATE DTGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  DTGRASP_BINARY_DIR="${PROJECT_BINARY_DIR}")
target_link_libraries(pipeline_bench PRIVATE dtgrasp::messages dtgrasp::service dtgrasp::planner dtgrasp::objects
  dtgrasp::sim dtgrasp::math Eigen3::Eigen)
add_dependencies(pipeline_bench dtgrasp-decomposer dtgrasp-candidates dtgrasp-sim-worker dtgrasp-ranker)
