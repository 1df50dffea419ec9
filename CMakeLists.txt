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
# ODE: by default the project's own build (scripts/build-ode, run by scripts/bootstrap):
# Debian's 0.16.2 with thread-local collision caches, static, in .deps/ode. With
# -DDTGRASP_SYSTEM_ODE=ON Debian's libode-dev instead, whose trimesh queries dtgrasp then
# serialises process-wide (correct, but threads do not speed the simulation up).
option(DTGRASP_SYSTEM_ODE "Link Debian's libode (mesh queries serialised) instead of .deps/ode" OFF)
set(DTGRASP_ODE_PREFIX "${PROJECT_SOURCE_DIR}/.deps/ode" CACHE PATH "Where scripts/build-ode installed ODE")
if(DTGRASP_SYSTEM_ODE)
  pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)   # ODE ships no CMake config on Debian
  add_library(dtgrasp_ode ALIAS PkgConfig::ODE)
else()
  if(NOT EXISTS "${DTGRASP_ODE_PREFIX}/lib/libode.a" OR NOT EXISTS "${DTGRASP_ODE_PREFIX}/include/ode/ode.h")
    message(FATAL_ERROR "ODE with thread-local collision caches not found in ${DTGRASP_ODE_PREFIX}: "
                        "run scripts/bootstrap (it runs scripts/build-ode), or configure with "
                        "-DDTGRASP_SYSTEM_ODE=ON to use Debian's libode-dev (apt-get install libode-dev)")
  endif()
  add_library(dtgrasp_ode STATIC IMPORTED)
  set_target_properties(dtgrasp_ode PROPERTIES
    IMPORTED_LOCATION "${DTGRASP_ODE_PREFIX}/lib/libode.a"
    INTERFACE_INCLUDE_DIRECTORIES "${DTGRASP_ODE_PREFIX}/include"
    INTERFACE_LINK_LIBRARIES "Threads::Threads;m")   # ode.pc's Libs.private: -lstdc++ -lm
endif()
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
