# A planner team's project using EODM, as docs/embedding.md tells them to: either the installed
# package (find_package) or the source tree (add_subdirectory, EODM_SOURCE_DIR set).
cmake_minimum_required(VERSION 3.16)
project(eodm_consumer LANGUAGES C CXX)

if(EODM_SOURCE_DIR)
  add_subdirectory(${EODM_SOURCE_DIR} eodm)
else()
  find_package(eodm 0.1 CONFIG REQUIRED OPTIONAL_COMPONENTS robot compiler)
endif()

add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE eodm::runtime)
add_executable(consumer_c consumer_c.c)
target_link_libraries(consumer_c PRIVATE eodm::runtime)

# The robot component, when the package has it (the installed tree of this project does).
if(TARGET eodm::robot)
  add_executable(consumer_robot consumer_robot.cpp)
  target_link_libraries(consumer_robot PRIVATE eodm::robot)
endif()

# The compiler component, when the package has it: a mapping node compiling its own OcTree.
if(TARGET eodm::compiler)
  find_package(octomap REQUIRED)
  add_executable(consumer_compiler consumer_compiler.cpp)
  target_include_directories(consumer_compiler SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
  target_link_libraries(consumer_compiler PRIVATE eodm::compiler eodm::runtime ${OCTOMAP_LIBRARIES})
endif()
