# sim_bench: evaluations per second per core, split approach / close / contacts / ε.
add_executable(sim_bench sim_bench.cpp)
target_link_libraries(sim_bench PRIVATE dtgrasp::sim dtgrasp::objects dtgrasp::quality Threads::Threads)
# graspit_agreement: dtgrasp's Barrett against GraspIt!'s autoGrasp on 320 start poses
# (the reader of that reference lives with the tests, tests/reference).
if(DTGRASP_BUILD_TESTS)
  add_executable(graspit_agreement graspit_agreement.cpp)
  target_link_libraries(graspit_agreement PRIVATE dtgrasp::graspit_reference)
endif()
