add_executable(eodm_query_bench query_bench.cpp)
target_link_libraries(eodm_query_bench PRIVATE eodm::compiler_internals eodm::runtime benchmark::benchmark)
add_executable(eodm_batch_query_bench batch_query_bench.cpp)
target_link_libraries(eodm_batch_query_bench PRIVATE eodm::compiler_internals eodm::runtime benchmark::benchmark)
# Signed and Euclidean calls against L1, motion checks against discrete spheres, on one map.
add_executable(eodm_signed_motion_bench signed_motion_bench.cpp)
target_link_libraries(eodm_signed_motion_bench PRIVATE eodm::runtime)
# The atlas's cap on mapped bytes: queries with and without it (docs/atlas.md, "Threads").
find_package(Threads REQUIRED)
add_executable(eodm_atlas_cap_bench atlas_cap_bench.cpp)
target_link_libraries(eodm_atlas_cap_bench PRIVATE eodm::runtime Threads::Threads)
# The atlas against the single map: query ratios at uniform points and the first touch (docs/atlas.md, "Speed").
# A city atlas as a robot asks it: a street drive and uniform points (docs/atlas.md, "A synthetic city").
add_executable(eodm_atlas_city_bench atlas_city_bench.cpp)
target_link_libraries(eodm_atlas_city_bench PRIVATE eodm::runtime)

add_executable(eodm_atlas_ratio_bench atlas_ratio_bench.cpp)
target_link_libraries(eodm_atlas_ratio_bench PRIVATE eodm::runtime)
add_executable(eodm_build_scaling build_scaling.cpp)
target_link_libraries(eodm_build_scaling PRIVATE eodm::compiler_internals)
# Thesis chapter 4 rerun: the standard environments as .lin files, and the harness
# measuring DM, octree, ODM and EODM on them, and the peers below on the 3D ones
# (bench/experiments.sh runs both).
add_executable(eodm_environments eodm_environments.cpp)
target_link_libraries(eodm_environments PRIVATE eodm::compiler_internals eodm_bench_peers)  # --bt: peers/box_world_octree
add_executable(eodm_thesis_bench thesis_bench.cpp)
target_include_directories(eodm_thesis_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)  # oracle.hpp
target_link_libraries(eodm_thesis_bench PRIVATE eodm::compiler_internals eodm::runtime)
find_package(octomap QUIET)
if(octomap_FOUND)
  add_executable(eodm_open_bench open_bench.cpp)
  target_include_directories(eodm_open_bench SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
  target_link_libraries(eodm_open_bench PRIVATE eodm::runtime ${OCTOMAP_LIBRARIES})
endif()
if(octomap_FOUND)
  add_executable(eodm_octomap_query_bench octomap_query_bench.cpp)
  target_include_directories(eodm_octomap_query_bench SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
  target_link_libraries(eodm_octomap_query_bench PRIVATE eodm::runtime ${OCTOMAP_LIBRARIES})
endif()

# The thesis' baselines (dense map, octree, ODM) and its standard environments against the
# brute-force oracle, with the rest of the suite.
if(EODM_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_executable(eodm_baseline_tests baseline_test.cpp)
  target_link_libraries(eodm_baseline_tests PRIVATE eodm::compiler_internals GTest::gtest GTest::gtest_main)
  target_include_directories(eodm_baseline_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests/support)
  gtest_discover_tests(eodm_baseline_tests DISCOVERY_TIMEOUT 60)
endif()

# Today's peers (OctoMap, FCL, DynamicEDT3D), each built when its Debian package is present;
# the harness runs those built as methods (peer_methods.hpp, EODM_HAVE_* from eodm_bench_peers).
add_subdirectory(peers)
target_link_libraries(eodm_thesis_bench PRIVATE eodm_bench_peers)

# Thesis Table 4.5 rerun: the spherized Panda against the thesis' methods and today's peers
# (needs eodm::robot).
if(TARGET eodm_robot)
  # eodm::robot's certified motion check against OMPL's default discrete resolution.
  add_executable(eodm_robot_motion_bench robot_motion_bench.cpp)
  target_link_libraries(eodm_robot_motion_bench PRIVATE eodm::runtime eodm::robot)
  add_executable(eodm_robot_arm_bench robot_arm_bench.cpp)
  target_link_libraries(eodm_robot_arm_bench PRIVATE eodm::compiler_internals eodm::runtime eodm::robot eodm_bench_peers)
endif()

# A large point cloud for measuring an atlas build's memory (docs/atlas.md, "Planned builds").
add_executable(eodm_cloud_generator cloud_generator.cpp)
