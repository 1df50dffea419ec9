# dtgrasp: the command-line front end (one binary, subcommands).
add_executable(dtgrasp
  main.cpp
  inspect.cpp
  make_object.cpp
)
target_link_libraries(dtgrasp PRIVATE dtgrasp::geometry dtgrasp::objects dtgrasp::archive CLI11::CLI11)
