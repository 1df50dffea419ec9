dtgrasp_add_test(NAME archive_test SOURCES archive_test.cpp LIBS dtgrasp::archive)
dtgrasp_add_test(NAME tree_test SOURCES tree_test.cpp LIBS dtgrasp::archive dtgrasp::objects)
dtgrasp_add_test(NAME plan_test SOURCES plan_test.cpp LIBS dtgrasp::archive)
