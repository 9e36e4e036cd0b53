# examples/ompl_planner: OMPL's RRTConnect/PRM for a spherical robot with an EODM-backed state
# validity checker and a clearance-stepping motion validator (docs/embedding.md). Built when OMPL
# is installed; the FCL baseline checker when FCL is too.
find_package(ompl QUIET)
find_package(octomap QUIET)
if(NOT ompl_FOUND OR NOT octomap_FOUND)
  message(STATUS "OMPL or liboctomap not found: examples/ompl_planner skipped (apt-get install libompl-dev)")
  return()
endif()
find_package(CLI11 CONFIG REQUIRED)
find_package(fcl QUIET)

add_executable(ompl_planner plan.cpp)
target_include_directories(ompl_planner SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS} ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(ompl_planner PRIVATE eodm::runtime ${OMPL_LIBRARIES} ${OCTOMAP_LIBRARIES} CLI11::CLI11)
if(fcl_FOUND)
  target_link_libraries(ompl_planner PRIVATE fcl)
  target_compile_definitions(ompl_planner PRIVATE EODM_EXAMPLE_HAVE_FCL)
else()
  message(STATUS "FCL not found: ompl_planner without its --checker fcl baseline")
endif()

# The arm: the same with a spherized URDF, when eodm::robot is built.
if(TARGET eodm_robot)
  add_executable(ompl_arm_planner arm_plan.cpp)
  target_include_directories(ompl_arm_planner SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
  target_include_directories(ompl_arm_planner SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
  target_link_libraries(ompl_arm_planner PRIVATE eodm::robot ${OMPL_LIBRARIES} ${OCTOMAP_LIBRARIES} CLI11::CLI11)
  if(fcl_FOUND)
    target_link_libraries(ompl_arm_planner PRIVATE fcl)
    target_compile_definitions(ompl_arm_planner PRIVATE EODM_EXAMPLE_HAVE_FCL)
  endif()
endif()

# The oracle the test runs over a returned path.
add_executable(ompl_path_oracle path_oracle.cpp)
target_include_directories(ompl_path_oracle SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(ompl_path_oracle PRIVATE eodm::compiler ${OCTOMAP_LIBRARIES})
if(TARGET eodm_robot)
  target_link_libraries(ompl_path_oracle PRIVATE eodm::robot)
  target_compile_definitions(ompl_path_oracle PRIVATE EODM_ORACLE_HAVE_ROBOT)
endif()

if(EODM_BUILD_TESTS AND TARGET eodmc)
  set(EODM_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "The shared test data")
  add_test(NAME OmplPlanner.PathIsCollisionFree
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_planner.sh $<TARGET_FILE:eodmc> $<TARGET_FILE:ompl_planner>
            $<TARGET_FILE:ompl_path_oracle> ${PROJECT_SOURCE_DIR} ${EODM_SHARED_DIR} ${CMAKE_CURRENT_BINARY_DIR}/test_work
            ${fcl_FOUND} $<$<TARGET_EXISTS:ompl_arm_planner>:$<TARGET_FILE:ompl_arm_planner>>)
  set_tests_properties(OmplPlanner.PathIsCollisionFree PROPERTIES TIMEOUT 900)
endif()
