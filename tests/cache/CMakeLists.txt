dtgrasp_add_test(NAME cache_test SOURCES cache_test.cpp LIBS dtgrasp::cache dtgrasp::objects)
dtgrasp_add_test(NAME decomposition_cache_test SOURCES decomposition_cache_test.cpp LIBS dtgrasp::cache dtgrasp::objects)
