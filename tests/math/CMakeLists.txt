dtgrasp_add_test(NAME math_statistics_test SOURCES statistics_test.cpp LIBS dtgrasp::math)
