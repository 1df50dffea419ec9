# Repository-wide checks: every reference resolves inside the repository, and the
# interface's parameter ranges have one source (common/math/ranges.h).
dtgrasp_add_test(NAME docs_references_test SOURCES references_test.cpp)
dtgrasp_add_test(NAME docs_ranges_test SOURCES ranges_test.cpp
  LIBS dtgrasp::planner dtgrasp::objects dtgrasp::quality dtgrasp::idl)
