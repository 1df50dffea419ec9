dtgrasp_add_test(NAME environment_test SOURCES environment_test.cpp LIBS dtgrasp::environment dtgrasp::objects)
dtgrasp_add_test(NAME culling_test SOURCES culling_test.cpp LIBS dtgrasp::environment dtgrasp::hand)
dtgrasp_add_test(NAME point_cloud_test SOURCES point_cloud_test.cpp LIBS dtgrasp::environment)
