# The hand as data: URDF + grasp config (YAML) -> immutable HandModel, forward kinematics.
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)
find_package(yaml-cpp REQUIRED)

add_library(dtgrasp_hand
  hand_model.cpp
  hand_mesh.cpp
)
add_library(dtgrasp::hand ALIAS dtgrasp_hand)
target_include_directories(dtgrasp_hand PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(dtgrasp_hand
  PUBLIC Eigen3::Eigen dtgrasp::geometry
  PRIVATE PkgConfig::URDFDOM yaml-cpp dtgrasp::objects)
# Hands are found through $DTGRASP_HANDS_DIR, else next to the executable where
# `cmake --install` puts them (bin/../share/dtgrasp/hands), else in the source tree.
include(GNUInstallDirs)
file(RELATIVE_PATH dtgrasp_hands_relative
  "${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}" "${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DATADIR}/dtgrasp/hands")
target_compile_definitions(dtgrasp_hand PRIVATE
  DTGRASP_HANDS_SOURCE_DIR="${PROJECT_SOURCE_DIR}/hands"
  DTGRASP_HANDS_RELATIVE_TO_EXECUTABLE="${dtgrasp_hands_relative}")
