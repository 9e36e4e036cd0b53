# The compiler library: everything that reads maps and builds .eodm files. The runtime never
# links it.
add_library(eodm_compiler
  src/lin_reader.cpp
  src/octree.cpp
  src/black_box_merger.cpp
  src/region_builder.cpp
  src/eodm_builder.cpp
  src/map_image.cpp)
target_include_directories(eodm_compiler PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(eodm_compiler PUBLIC eodm::format)
add_library(eodm::compiler ALIAS eodm_compiler)

find_package(CLI11 CONFIG QUIET)
add_executable(eodmc tools/eodmc.cpp)
target_link_libraries(eodmc PRIVATE eodm::compiler eodm::runtime)
if(CLI11_FOUND)
  target_link_libraries(eodmc PRIVATE CLI11::CLI11)
endif()
