cmake_minimum_required(VERSION 3.25)
# C is enabled because Cyclone's idlc generates C that cannot be compiled as C++.
project(dtgrasp VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
add_compile_options("$<$<COMPILE_LANGUAGE:CXX>:-Wall;-Wextra>")

option(DTGRASP_BUILD_TESTS "Build the GoogleTest suite" ON)

# --- dependencies: Debian 12 packages installed by scripts/bootstrap -------------------
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(assimp REQUIRED)
find_package(CycloneDDS REQUIRED)
find_package(Protobuf REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)   # ODE ships no CMake config on Debian
find_package(Qhull REQUIRED)
find_package(NLopt REQUIRED)
find_package(octomap REQUIRED)
find_package(CLI11 REQUIRED)

# --- the product ------------------------------------------------------------------------
add_subdirectory(idl)
add_subdirectory(common)
add_subdirectory(services)
add_subdirectory(examples)
add_subdirectory(bench)

# --- install: cmake --install build --prefix P ------------------------------------------
# P/bin/dtgrasp (services/cli), P/share/dtgrasp/hands (found relative to the executable,
# see hand::HandsSearchPath), P/share/dtgrasp/config, the docs in P/share/doc/dtgrasp.
include(GNUInstallDirs)
install(DIRECTORY hands/ DESTINATION ${CMAKE_INSTALL_DATADIR}/dtgrasp/hands)
install(DIRECTORY config/ DESTINATION ${CMAKE_INSTALL_DATADIR}/dtgrasp/config)
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs)

if(DTGRASP_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
