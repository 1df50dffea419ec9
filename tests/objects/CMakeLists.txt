dtgrasp_add_test(NAME procedural_test SOURCES procedural_test.cpp LIBS dtgrasp::objects dtgrasp::geometry GTest::gmock)
