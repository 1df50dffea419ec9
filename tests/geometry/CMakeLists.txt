dtgrasp_add_test(NAME triangle_mesh_test SOURCES triangle_mesh_test.cpp LIBS dtgrasp::geometry)
dtgrasp_add_test(NAME mass_properties_test SOURCES mass_properties_test.cpp LIBS dtgrasp::geometry)
dtgrasp_add_test(NAME sampling_test SOURCES sampling_test.cpp LIBS dtgrasp::geometry)
dtgrasp_add_test(NAME mesh_io_test SOURCES mesh_io_test.cpp LIBS dtgrasp::geometry dtgrasp::objects)
