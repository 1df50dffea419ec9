dtgrasp_add_test(NAME archive_test SOURCES archive_test.cpp LIBS dtgrasp::archive)
