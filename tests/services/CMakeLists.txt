# The pipeline as real processes (services from the build tree) on the loopback
# configuration, in a private network namespace when root.
dtgrasp_add_test(NAME pipeline_processes_test SOURCES pipeline_processes_test.cpp
  LIBS dtgrasp::messages dtgrasp::service dtgrasp::planner dtgrasp::objects DDS)
add_dependencies(pipeline_processes_test dtgrasp-decomposer dtgrasp-candidates dtgrasp-sim-worker dtgrasp-ranker)
