find_package(GTest REQUIRED)
find_package(Threads REQUIRED)
# The tests write binary_compressed point clouds with it (support/pcd_writer.hpp).
find_package(liblzf CONFIG REQUIRED)
include(GoogleTest)

# The helpers the tests share (the brute-force oracle, the eodmc runner, the malformed .lin
# cases) are in support/, which bench/ and fuzz/ include too: neither includes the other's
# sources. The thesis' baselines are bench/'s, and so is their test (bench/baseline_test.cpp).

add_executable(eodm_tests
  exactness_test.cpp
  format_layout_test.cpp
  fuzz_regression_test.cpp
  hostile_file_test.cpp
  lying_map_test.cpp
  map_file_test.cpp
  signed_distance_test.cpp
  motion_test.cpp
  verify_cost_test.cpp)
target_link_libraries(eodm_tests PRIVATE eodm::compiler_internals eodm::runtime GTest::gtest GTest::gtest_main Threads::Threads)
# runtime/src for Verify::Full's step budget as a parameter (map_verify.hpp), private to the runtime.
target_include_directories(eodm_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support ${PROJECT_SOURCE_DIR}/runtime/src)
target_compile_definitions(eodm_tests PRIVATE EODM_FORMAT_DOC="${PROJECT_SOURCE_DIR}/docs/format.md")
gtest_discover_tests(eodm_tests DISCOVERY_TIMEOUT 60)

# The compiler's stages one by one: the .lin reader, the canonical octree, the box index, the
# black-box merger, the region builder, the leaf index, the candidate lists, the parallel encoding.
add_executable(eodm_unit_tests
  compiler_stages_test.cpp
  lin_reader_test.cpp
  octree_test.cpp)
target_link_libraries(eodm_unit_tests PRIVATE eodm::compiler_internals eodm::runtime GTest::gtest GTest::gtest_main)
target_include_directories(eodm_unit_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
gtest_discover_tests(eodm_unit_tests DISCOVERY_TIMEOUT 60)

# The eodmc binary end to end; it runs the binary, so it must be built first.
if(TARGET eodmc)
  add_executable(eodm_cli_tests cli_test.cpp)
  find_package(PNG REQUIRED)
  target_link_libraries(eodm_cli_tests PRIVATE eodm::compiler_internals eodm::runtime PNG::PNG GTest::gtest GTest::gtest_main)
  target_include_directories(eodm_cli_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  target_compile_definitions(eodm_cli_tests PRIVATE
    EODMC_PATH="$<TARGET_FILE:eodmc>" EODM_MAPS_DIR="${PROJECT_SOURCE_DIR}/maps")
  add_dependencies(eodm_cli_tests eodmc)
  gtest_discover_tests(eodm_cli_tests DISCOVERY_TIMEOUT 60)
endif()

# `eodmc view`'s server: its request parser on bytes, and the binary on 127.0.0.1 (idle, slow
# and duplicate-Host clients; an atlas's files and nothing else of its directory; broken atlases).
if(TARGET eodmc)
  add_executable(eodm_view_server_tests http_request_test.cpp view_server_test.cpp
                 ${PROJECT_SOURCE_DIR}/compiler/tools/eodmc/http_request.cpp)
  target_include_directories(eodm_view_server_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support
                             ${PROJECT_SOURCE_DIR}/compiler/tools/eodmc)
  target_link_libraries(eodm_view_server_tests PRIVATE eodm::runtime GTest::gtest GTest::gtest_main)
  target_compile_definitions(eodm_view_server_tests PRIVATE EODMC_PATH="$<TARGET_FILE:eodmc>")
  add_dependencies(eodm_view_server_tests eodmc)
  gtest_discover_tests(eodm_view_server_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
endif()

# Hostile inputs to eodmc build, each class refused quickly, within a memory limit, with no output.
if(TARGET eodmc)
  add_executable(eodm_hostile_input_tests hostile_input_test.cpp)
  find_package(zstd CONFIG REQUIRED)
  target_link_libraries(eodm_hostile_input_tests PRIVATE zstd::libzstd_shared liblzf::liblzf GTest::gtest GTest::gtest_main)
  target_include_directories(eodm_hostile_input_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  target_compile_definitions(eodm_hostile_input_tests PRIVATE EODMC_PATH="$<TARGET_FILE:eodmc>")
  add_dependencies(eodm_hostile_input_tests eodmc)
  gtest_discover_tests(eodm_hostile_input_tests DISCOVERY_TIMEOUT 60)
endif()

# OctoMap input end to end (it runs the eodmc binary, and makes its trees with liboctomap). The
# real maps of ../shared/maps/octomap/ take 0.1 s to 1.5 minutes each (a few minutes together,
# factoryMapping.bt 1.4 GiB): labelled "large", registered unless -DEODM_LARGE_TESTS=OFF
# (`EODM_LARGE_TESTS=0 scripts/test.sh` leaves them out for a quick run).
if(TARGET eodmc)
  find_package(octomap REQUIRED)
  set(EODM_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH
      "The shared test data (maps/octomap/ ...); tests that need it skip when it is absent")
  # The .bt decoder against liboctomap's own tree (compiler/src/binary_octree.hpp).
  add_executable(eodm_binary_octree_tests binary_octree_test.cpp)
  target_include_directories(eodm_binary_octree_tests SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
  target_link_libraries(eodm_binary_octree_tests PRIVATE eodm::compiler_internals ${OCTOMAP_LIBRARIES} GTest::gtest GTest::gtest_main)
  target_compile_definitions(eodm_binary_octree_tests PRIVATE EODM_SHARED_DIR="${EODM_SHARED_DIR}"
                             EODM_SAMPLES_DIR="${PROJECT_SOURCE_DIR}/maps/samples")
  gtest_discover_tests(eodm_binary_octree_tests DISCOVERY_TIMEOUT 60)
  add_executable(eodm_octomap_tests octomap_test.cpp)
  target_include_directories(eodm_octomap_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  target_include_directories(eodm_octomap_tests SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
  target_link_libraries(eodm_octomap_tests PRIVATE eodm::compiler eodm::runtime ${OCTOMAP_LIBRARIES} GTest::gtest GTest::gtest_main)
  target_compile_definitions(eodm_octomap_tests PRIVATE
    EODMC_PATH="$<TARGET_FILE:eodmc>" EODM_SHARED_DIR="${EODM_SHARED_DIR}")
  add_dependencies(eodm_octomap_tests eodmc)
  gtest_discover_tests(eodm_octomap_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "-Files/LargeSharedOctomap.*")
  option(EODM_LARGE_TESTS "Also register the tests labelled large (the big real OctoMap files)" ON)
  if(EODM_LARGE_TESTS)
    gtest_discover_tests(eodm_octomap_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "Files/LargeSharedOctomap.*"
      PROPERTIES LABELS large TIMEOUT 3600)
  endif()
endif()

# The front door (eodmc/eodmc.hpp) and its option table.
add_executable(eodm_front_door_tests front_door_test.cpp)
target_link_libraries(eodm_front_door_tests PRIVATE eodm::compiler_internals eodm::runtime GTest::gtest GTest::gtest_main)
gtest_discover_tests(eodm_front_door_tests DISCOVERY_TIMEOUT 60)

# PCD point clouds written here in each encoding (through liblzf, as PCL writes them) and the real
# FAST-LIO map of ../shared/maps/pointclouds/ (skipped when absent), against an exact oracle.
add_executable(eodm_pcd_tests pcd_test.cpp)
target_link_libraries(eodm_pcd_tests PRIVATE eodm::compiler_internals eodm::runtime liblzf::liblzf GTest::gtest GTest::gtest_main)
target_include_directories(eodm_pcd_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(eodm_pcd_tests PRIVATE EODM_SHARED_DIR="${EODM_SHARED_DIR}")
gtest_discover_tests(eodm_pcd_tests DISCOVERY_TIMEOUT 60)

# 2D occupancy grids (MovingAI, ROS map_server) against an exact oracle.
find_package(PNG REQUIRED)
add_executable(eodm_grid_tests grid_test.cpp)
target_link_libraries(eodm_grid_tests PRIVATE eodm::compiler_internals eodm::runtime PNG::PNG GTest::gtest GTest::gtest_main)
target_include_directories(eodm_grid_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(eodm_grid_tests PRIVATE EODM_SHARED_DIR="${EODM_SHARED_DIR}")
gtest_discover_tests(eodm_grid_tests DISCOVERY_TIMEOUT 60)

# eodm::robot (when urdfdom and Eigen were found): URDF loading, forward kinematics, the sqrt(3)
# sphere rule against exact oracles, and `eodmc query --robot`: on the bundled Panda of
# maps/samples/, and the UR5 of ../shared's robot models (its tests skipped without them).
if(TARGET eodm_robot)
  set(EODM_ROBOT_TEST_SOURCES robot_test.cpp)
  if(TARGET eodmc)
    list(APPEND EODM_ROBOT_TEST_SOURCES robot_cli_test.cpp)
  endif()
  add_executable(eodm_robot_tests ${EODM_ROBOT_TEST_SOURCES})
  target_link_libraries(eodm_robot_tests PRIVATE eodm::robot eodm::compiler_internals GTest::gtest GTest::gtest_main)
  target_include_directories(eodm_robot_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  target_compile_definitions(eodm_robot_tests PRIVATE EODM_SHARED_DIR="${EODM_SHARED_DIR}"
                                                     EODM_MAPS_DIR="${PROJECT_SOURCE_DIR}/maps")
  if(TARGET eodmc)
    target_compile_definitions(eodm_robot_tests PRIVATE EODMC_PATH="$<TARGET_FILE:eodmc>")
    add_dependencies(eodm_robot_tests eodmc)
  endif()
  gtest_discover_tests(eodm_robot_tests DISCOVERY_TIMEOUT 60)
endif()

# Embedding: the C API, and a consumer project built against the installed package.
add_subdirectory(embedding)

# The docs run: every command docs/cli.md and docs/robot.md show prints what they show (timings
# masked), and the README's examples succeed (tests/docs_commands_test.py).
find_package(Python3 COMPONENTS Interpreter)
if(TARGET eodmc AND Python3_Interpreter_FOUND)
  set(EODM_DOCS_ROBOT 0)
  if(TARGET eodm_robot)
    set(EODM_DOCS_ROBOT 1)
  endif()
  add_test(NAME Docs.CommandsPrintWhatThePagesShow
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/docs_commands_test.py ${PROJECT_SOURCE_DIR}
            $<TARGET_FILE:eodmc> $<TARGET_FILE:eodm_runtime>)
  # The README's snippet links the runtime as built here: with the sanitizers when they are on.
  set(EODM_DOCS_CXXFLAGS "")
  if(EODM_SANITIZE)
    set(EODM_DOCS_CXXFLAGS "-fsanitize=address,undefined")
  endif()
  # docs/python.md and examples/python/ run too when the module is built (python/ comes after
  # tests/: the root CMakeLists.txt's condition for it, not the target, says whether it will be).
  set(EODM_DOCS_PYTHONPATH "")
  if(EODM_BUILD_PYTHON AND TARGET eodm_robot)
    set(EODM_DOCS_PYTHONPATH ${CMAKE_BINARY_DIR}/python)
  endif()
  set_tests_properties(Docs.CommandsPrintWhatThePagesShow PROPERTIES
    ENVIRONMENT "EODMC_WITH_ROBOT=${EODM_DOCS_ROBOT};CXX=${CMAKE_CXX_COMPILER};EODM_DOCS_CXXFLAGS=${EODM_DOCS_CXXFLAGS};EODM_DOCS_PYTHONPATH=${EODM_DOCS_PYTHONPATH};EODM_SHARED_DIR=${EODM_SHARED_DIR}"
    TIMEOUT 900)
endif()

# A ROS 2 (colcon) workspace builds and installs EODM from its package.xml beside a package that
# depends on it (tests/colcon/colcon_workspace_test.sh): the runtime and the compiler only, one
# job at a time, about three minutes. Labelled "colcon" (ctest -LE colcon leaves it out); skipped,
# with the reason, where colcon is not installed.
add_test(NAME Colcon.WorkspaceBuildsAndInstallsEodm
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/colcon/colcon_workspace_test.sh ${PROJECT_SOURCE_DIR}
          -DEODM_BUILD_TESTS=OFF -DEODM_BUILD_BENCH=OFF -DEODM_BUILD_EXAMPLES=OFF -DEODM_BUILD_PYTHON=OFF
          -DEODM_BUILD_ROBOT=OFF -DEODM_BUILD_WEB=OFF -DCMAKE_BUILD_TYPE=Release)
set_tests_properties(Colcon.WorkspaceBuildsAndInstallsEodm PROPERTIES LABELS colcon SKIP_RETURN_CODE 77 TIMEOUT 900)

# The viewer in headless Chromium (tests/viewer/viewer_test.py, docs/viewer.md): skipped, with
# the reason, without Chromium, python3-websocket or the WebAssembly module. The screenshots go
# to the build tree (docs/images/ holds copies).
if(TARGET eodmc AND EXISTS /usr/bin/python3)
  add_test(NAME Viewer.AnswersAsTheNativeRuntime
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/viewer/viewer_test.py $<TARGET_FILE:eodmc>
            ${CMAKE_BINARY_DIR}/web ${PROJECT_SOURCE_DIR}/maps ${CMAKE_BINARY_DIR}/viewer-screenshots)
  set_tests_properties(Viewer.AnswersAsTheNativeRuntime PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900
                       ENVIRONMENT "EODM_SHARED_DIR=${EODM_SHARED_DIR}")
endif()

# Atlases (docs/atlas.md): tiles plus a manifest against the single map of the same source.
# Updates, generations, sync and the cap on mapped bytes too; the eodmc binary is stopped at random
# moments of its updates when it is built.
add_executable(eodm_atlas_tests atlas_test.cpp atlas_signed_test.cpp atlas_update_test.cpp atlas_sync_test.cpp atlas_cap_test.cpp
               atlas_plan_test.cpp)
target_link_libraries(eodm_atlas_tests PRIVATE eodm::compiler_internals eodm::runtime liblzf::liblzf GTest::gtest GTest::gtest_main Threads::Threads)
target_include_directories(eodm_atlas_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(eodm_atlas_tests PRIVATE EODM_SHARED_DIR="${EODM_SHARED_DIR}")
if(TARGET eodmc)
  target_compile_definitions(eodm_atlas_tests PRIVATE EODMC_PATH="$<TARGET_FILE:eodmc>")
  add_dependencies(eodm_atlas_tests eodmc)
endif()
gtest_discover_tests(eodm_atlas_tests DISCOVERY_TIMEOUT 60)

# The synthetic city generator of maps/city/ end to end: its bytes by seed, its PCD header, and
# the map `eodmc build` makes of a small city (walls solid in every voxel, streets free), and its
# OctoMap tree (read with liboctomap) against its cloud.
if(TARGET eodmc AND TARGET eodm_city)
  find_package(octomap REQUIRED)
  add_executable(eodm_city_tests city_test.cpp)
  target_include_directories(eodm_city_tests SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
  target_link_libraries(eodm_city_tests PRIVATE eodm::compiler_internals eodm::runtime ${OCTOMAP_LIBRARIES}
                                                GTest::gtest GTest::gtest_main)
  target_include_directories(eodm_city_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  target_compile_definitions(eodm_city_tests PRIVATE EODMC_PATH="$<TARGET_FILE:eodmc>"
                                                     EODM_CITY_PATH="$<TARGET_FILE:eodm_city>")
  add_dependencies(eodm_city_tests eodmc eodm_city)
  gtest_discover_tests(eodm_city_tests DISCOVERY_TIMEOUT 60)
endif()
