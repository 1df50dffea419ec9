add_executable(dtgrasp-sim-worker main.cpp)
target_link_libraries(dtgrasp-sim-worker PRIVATE dtgrasp::service dtgrasp::messages dtgrasp::planner dtgrasp::sim
  dtgrasp::hand CLI11::CLI11)
install(TARGETS dtgrasp-sim-worker RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
