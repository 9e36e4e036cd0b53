# eodm::robot: a robot's collision spheres and kinematics from a URDF, posed from joint values
# and checked against an eodm::Map (docs/robot.md). Beside the runtime, which stays
# dependency-free: only this library needs urdfdom (private: URDF reading) and Eigen (public:
# the poses are Eigen::Isometry3d).
find_package(urdfdom QUIET)
find_package(Eigen3 QUIET NO_MODULE)
if(NOT urdfdom_FOUND OR NOT TARGET Eigen3::Eigen)
  message(STATUS "urdfdom or Eigen3 not found (Debian: liburdfdom-dev, libeigen3-dev): eodm::robot skipped")
  return()
endif()

add_library(eodm_robot
  src/robot_model.cpp
  src/robot_model_bytes.cpp
  src/motion_check.cpp
  src/urdf_reader.cpp
  src/sphere_check.cpp)
target_include_directories(eodm_robot PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(eodm_robot PUBLIC eodm::runtime Eigen3::Eigen)
# urdfdom_model's link interface brings TinyXML (its parser, which urdf_parser.h exposes) and
# console_bridge (its logging); urdf_reader.cpp uses both.
target_link_libraries(eodm_robot PRIVATE urdfdom::urdfdom_model)
set_target_properties(eodm_robot PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME robot)
add_library(eodm::robot ALIAS eodm_robot)
