dtgrasp_add_test(NAME hand_model_test SOURCES hand_model_test.cpp LIBS dtgrasp::hand)
dtgrasp_add_test(NAME hand_hands_search_test SOURCES hands_search_test.cpp LIBS dtgrasp::hand)
