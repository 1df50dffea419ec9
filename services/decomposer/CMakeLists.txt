add_executable(dtgrasp-decomposer main.cpp)
target_link_libraries(dtgrasp-decomposer PRIVATE dtgrasp::service dtgrasp::messages dtgrasp::cache dtgrasp::hand
  CLI11::CLI11)
install(TARGETS dtgrasp-decomposer RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
