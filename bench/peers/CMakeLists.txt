# Today's peers of EODM: OctoMap, FCL and DynamicEDT3D answering the same
# sphere query on the same map (peer_checkers.hpp). Each adapter is built only when its Debian
# package is found, and then defines EODM_HAVE_<PEER> for whoever links eodm_bench_peers. FCL
# and DynamicEDT3D both work on an OcTree, so both need OctoMap too.
set(peer_sources "")
set(peer_definitions "")
set(peer_libraries "")

find_package(octomap QUIET)
if(octomap_FOUND)
  list(APPEND peer_sources box_world_octree.cpp octomap_sphere_checker.cpp)
  list(APPEND peer_definitions EODM_HAVE_OCTOMAP)
  list(APPEND peer_libraries octomap)

  find_package(fcl 0.7 QUIET)
  if(fcl_FOUND)
    list(APPEND peer_sources fcl_sphere_checker.cpp)
    list(APPEND peer_definitions EODM_HAVE_FCL)
    list(APPEND peer_libraries fcl)
  else()
    message(STATUS "FCL 0.7 not found (Debian: libfcl-dev): FclSphereChecker skipped")
  endif()

  find_package(dynamicEDT3D QUIET)
  if(dynamicEDT3D_FOUND)
    list(APPEND peer_sources dynamic_edt_checker.cpp)
    list(APPEND peer_definitions EODM_HAVE_DYNAMICEDT3D)
    list(APPEND peer_libraries dynamicedt3d)
  else()
    message(STATUS "DynamicEDT3D not found (Debian: libdynamicedt3d-dev): DynamicEdtChecker skipped")
  endif()
else()
  message(STATUS "OctoMap not found (Debian: liboctomap-dev): every peer adapter skipped")
endif()

# The adapters, or with none found an interface that still gives peer_checkers.hpp (then only
# the oracle). random_box_world.hpp, one directory up, brings the VoxelBox and eodmc.
if(peer_sources)
  add_library(eodm_bench_peers STATIC ${peer_sources})
  set(peer_scope PUBLIC)
else()
  add_library(eodm_bench_peers INTERFACE)
  set(peer_scope INTERFACE)
endif()
target_include_directories(eodm_bench_peers ${peer_scope} ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_compile_definitions(eodm_bench_peers ${peer_scope} ${peer_definitions})
target_link_libraries(eodm_bench_peers ${peer_scope} eodm::compiler_internals)
if(peer_libraries)
  # Imported targets: their headers are SYSTEM includes, so -Wall -Wextra stays on our code.
  target_link_libraries(eodm_bench_peers PRIVATE ${peer_libraries})
endif()

add_executable(eodm_peer_query_bench peer_query_bench.cpp)
target_include_directories(eodm_peer_query_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)  # oracle.hpp (L1)
target_link_libraries(eodm_peer_query_bench PRIVATE eodm_bench_peers eodm::compiler_internals eodm::runtime benchmark::benchmark)

# The adapters against the oracle, with the rest of the suite.
if(EODM_BUILD_TESTS AND peer_sources)
  find_package(GTest QUIET)
  if(GTest_FOUND)
    include(GoogleTest)
    add_executable(eodm_peer_checkers_test peer_checkers_test.cpp)
    target_link_libraries(eodm_peer_checkers_test PRIVATE eodm_bench_peers octomap GTest::gtest GTest::gtest_main)
    gtest_discover_tests(eodm_peer_checkers_test DISCOVERY_TIMEOUT 60)
    # The same as methods of the thesis harness (../peer_methods.hpp).
    add_executable(eodm_peer_methods_test peer_methods_test.cpp)
    target_link_libraries(eodm_peer_methods_test PRIVATE eodm_bench_peers GTest::gtest GTest::gtest_main)
    gtest_discover_tests(eodm_peer_methods_test DISCOVERY_TIMEOUT 60)
  endif()
endif()
