# `cmake --install` into a temporary prefix, moved elsewhere: the binary still finds its
# hands (next to the executable) without DTGRASP_HANDS_DIR.
add_test(NAME install_test
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_test ${PROJECT_BINARY_DIR})
set_tests_properties(install_test PROPERTIES LABELS install)
