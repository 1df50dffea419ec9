# What the pipeline commands show and decide, as pure functions (tables, the monitor's
# frame, JSON, the restart policy of `up`): tested without DDS or processes.
add_library(dtgrasp_cli_views STATIC
  views.cpp
  supervise.cpp
)
target_include_directories(dtgrasp_cli_views PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dtgrasp_cli_views PUBLIC dtgrasp::messages)

# dtgrasp: the command-line front end (one binary, subcommands).
add_executable(dtgrasp
  main.cpp
  inspect.cpp
  make_object.cpp
  decompose.cpp
  quality.cpp
  evaluate.cpp
  pose_option.cpp
  environment_options.cpp
  make_scene.cpp
  plan_options.cpp
  grasp_table.cpp
  plan.cpp
  pipeline_client.cpp
  pipeline_result.cpp
  submit.cpp
  jobs.cpp
  monitor.cpp
  up.cpp
)
target_link_libraries(dtgrasp PRIVATE dtgrasp_cli_views dtgrasp::geometry dtgrasp::objects dtgrasp::archive dtgrasp::cache dtgrasp::superquadric dtgrasp::quality dtgrasp::sim dtgrasp::planner dtgrasp::hand dtgrasp::messages dtgrasp::service dtgrasp::environment CLI11::CLI11 Threads::Threads)

include(GNUInstallDirs)
install(TARGETS dtgrasp RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
