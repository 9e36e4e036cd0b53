<?xml version="1.0"?>
<!-- EODM as a package of a ROS 2 (colcon) workspace: colcon builds it with plain CMake
     (build_type cmake), installs it beside the workspace's ROS packages, and orders it before any
     package that lists <depend>eodm</depend>, whose find_package(eodm CONFIG) then finds it.
     docs/embedding.md, "In a ROS 2 workspace". The dependencies are rosdep keys of what
     scripts/setup.sh installs for the default build; the CMake options say what is left out. -->
<package format="3">
  <name>eodm</name>
  <version>0.1.0</version>
  <description>
    Exact distance and sphere-collision queries against robot maps: eodmc compiles OctoMap, .lin,
    MovingAI and ROS map_server maps into .eodm files, and the dependency-free runtime eodm::Map
    answers from them.
  </description>
  <maintainer email="maintainers@users.noreply.eodm.example">EODM maintainers</maintainer>
  <!-- The project has not declared a licence yet: set it here when it does. -->
  <license>TBD</license>

  <buildtool_depend>cmake</buildtool_depend>
  <buildtool_depend>pkg-config</buildtool_depend>

  <!-- The compiler (EODM_BUILD_COMPILER) and eodm::robot (EODM_BUILD_ROBOT); the runtime needs none. -->
  <build_depend>eigen</build_depend>
  <build_depend>libpng-dev</build_depend>
  <build_depend>octomap</build_depend>
  <build_depend>urdfdom</build_depend>
  <depend>zstd</depend>

  <test_depend>gtest</test_depend>

  <export>
    <build_type>cmake</build_type>
  </export>
</package>
