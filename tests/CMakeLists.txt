find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(eodm_tests
  exactness_test.cpp)
target_link_libraries(eodm_tests PRIVATE eodm::compiler eodm::runtime GTest::gtest GTest::gtest_main)
target_include_directories(eodm_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
gtest_discover_tests(eodm_tests DISCOVERY_TIMEOUT 60)
