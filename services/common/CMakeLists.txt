# What every service does the same way: stop on SIGINT/SIGTERM through a guard
# condition, one log line per event, a top-level catch.
add_library(dtgrasp_service STATIC service.cpp)
add_library(dtgrasp::service ALIAS dtgrasp_service)
target_include_directories(dtgrasp_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dtgrasp_service PUBLIC dtgrasp::transport Threads::Threads)
# The loopback configuration is found through $DTGRASP_CONFIG_DIR, else next to the
# executable where `cmake --install` puts it (bin/../share/dtgrasp/config), else in the
# source tree.
include(GNUInstallDirs)
file(RELATIVE_PATH dtgrasp_config_relative
  "${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}" "${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DATADIR}/dtgrasp/config")
target_compile_definitions(dtgrasp_service PRIVATE
  DTGRASP_CONFIG_SOURCE_DIR="${PROJECT_SOURCE_DIR}/config"
  DTGRASP_CONFIG_RELATIVE_TO_EXECUTABLE="${dtgrasp_config_relative}")
