add_executable(dtgrasp-ranker main.cpp)
target_link_libraries(dtgrasp-ranker PRIVATE dtgrasp::service dtgrasp::messages dtgrasp::pipeline dtgrasp::archive
  dtgrasp::sim dtgrasp::hand CLI11::CLI11)
install(TARGETS dtgrasp-ranker RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
