dtgrasp_add_test(NAME superquadric_model_test SOURCES superquadric_test.cpp
  LIBS dtgrasp::superquadric dtgrasp::objects dtgrasp::geometry)
dtgrasp_add_test(NAME superquadric_fit_test SOURCES fit_test.cpp LIBS dtgrasp::superquadric)
dtgrasp_add_test(NAME superquadric_decomposition_test SOURCES decomposition_test.cpp
  LIBS dtgrasp::superquadric dtgrasp::objects dtgrasp::geometry)
