dtgrasp_add_test(NAME hand_model_test SOURCES hand_model_test.cpp LIBS dtgrasp::hand)
