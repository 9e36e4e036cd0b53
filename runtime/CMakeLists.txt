# The runtime: C++17 standard library, POSIX mmap and the format header, nothing else.
add_library(eodm_runtime
  src/map_open.cpp
  src/map_query.cpp
  src/map_verify.cpp)
target_include_directories(eodm_runtime PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(eodm_runtime PUBLIC eodm::format)
set_target_properties(eodm_runtime PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_library(eodm::runtime ALIAS eodm_runtime)
