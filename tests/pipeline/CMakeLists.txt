dtgrasp_add_test(NAME pipeline_test SOURCES pipeline_test.cpp LIBS dtgrasp::pipeline dtgrasp::objects)
