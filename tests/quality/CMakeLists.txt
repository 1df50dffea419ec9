dtgrasp_add_test(NAME quality_wrench_test SOURCES wrench_test.cpp LIBS dtgrasp::quality dtgrasp::math)
dtgrasp_add_test(NAME quality_epsilon_test SOURCES epsilon_test.cpp LIBS dtgrasp::quality dtgrasp::math)
dtgrasp_add_test(NAME quality_agreement_test SOURCES agreement_test.cpp LIBS dtgrasp::quality dtgrasp::math)
dtgrasp_add_test(NAME quality_contacts_file_test SOURCES contacts_file_test.cpp LIBS dtgrasp::quality)
