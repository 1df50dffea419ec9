# Repository-wide checks: the interface's parameter ranges have one source
# (common/math/ranges.h).
dtgrasp_add_test(NAME docs_ranges_test SOURCES ranges_test.cpp
  LIBS dtgrasp::planner dtgrasp::objects dtgrasp::quality dtgrasp::idl)
