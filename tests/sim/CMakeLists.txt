dtgrasp_add_test(NAME sim_test SOURCES sim_test.cpp LIBS dtgrasp::sim dtgrasp::objects Threads::Threads)
dtgrasp_add_test(NAME sim_overlap_test SOURCES overlap_test.cpp LIBS dtgrasp::sim dtgrasp::objects)
dtgrasp_add_test(NAME sim_obstacles_test SOURCES obstacles_test.cpp LIBS dtgrasp::sim dtgrasp::objects)
