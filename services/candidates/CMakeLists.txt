add_executable(dtgrasp-candidates main.cpp)
target_link_libraries(dtgrasp-candidates PRIVATE dtgrasp::service dtgrasp::messages dtgrasp::pipeline dtgrasp::hand
  CLI11::CLI11)
install(TARGETS dtgrasp-candidates RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
