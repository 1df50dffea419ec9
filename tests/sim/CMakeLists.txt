dtgrasp_add_test(NAME sim_test SOURCES sim_test.cpp LIBS dtgrasp::sim dtgrasp::objects Threads::Threads)
dtgrasp_add_test(NAME sim_overlap_test SOURCES overlap_test.cpp LIBS dtgrasp::sim dtgrasp::objects)
dtgrasp_add_test(NAME sim_obstacles_test SOURCES obstacles_test.cpp LIBS dtgrasp::sim dtgrasp::objects)
# sim_test checks that the ODE linked is the one with thread-local collision caches,
# unless the build chose Debian's (-DDTGRASP_SYSTEM_ODE=ON).
if(DTGRASP_SYSTEM_ODE)
  target_compile_definitions(sim_test PRIVATE DTGRASP_SYSTEM_ODE=1)
endif()
dtgrasp_add_test(NAME sim_closest_test SOURCES closest_test.cpp LIBS dtgrasp::sim)
