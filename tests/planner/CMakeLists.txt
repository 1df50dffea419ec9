dtgrasp_add_test(NAME planner_candidates_test SOURCES candidates_test.cpp LIBS dtgrasp::planner)
dtgrasp_add_test(NAME planner_ranking_test SOURCES ranking_test.cpp LIBS dtgrasp::planner)
dtgrasp_add_test(NAME planner_test SOURCES planner_test.cpp LIBS dtgrasp::planner dtgrasp::objects)
dtgrasp_add_test(NAME planner_worker_pool_test SOURCES worker_pool_test.cpp LIBS dtgrasp::planner dtgrasp::objects)
