# dtgrasp: the command-line front end (one binary, subcommands).
add_executable(dtgrasp
  main.cpp
  inspect.cpp
  make_object.cpp
  decompose.cpp
  quality.cpp
  evaluate.cpp
  plan_options.cpp
  grasp_table.cpp
  plan.cpp
)
target_link_libraries(dtgrasp PRIVATE dtgrasp::geometry dtgrasp::objects dtgrasp::archive dtgrasp::cache dtgrasp::superquadric dtgrasp::quality dtgrasp::sim dtgrasp::planner dtgrasp::hand dtgrasp::messages CLI11::CLI11 Threads::Threads)

include(GNUInstallDirs)
install(TARGETS dtgrasp RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
