dtgrasp_add_test(NAME dispatch_test SOURCES dispatch_test.cpp LIBS dtgrasp::dispatch)
