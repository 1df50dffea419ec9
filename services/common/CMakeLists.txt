# What every service does the same way: stop on SIGINT/SIGTERM through a guard
# condition, one log line per event, a top-level catch.
add_library(dtgrasp_service STATIC service.cpp)
add_library(dtgrasp::service ALIAS dtgrasp_service)
target_include_directories(dtgrasp_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dtgrasp_service PUBLIC dtgrasp::transport Threads::Threads)
