# The runtime: C++17 standard library, POSIX mmap and the format header, nothing else. Its public
# headers are eodm/eodm.hpp (C++) and eodm/eodm.h (the C API, c_api.cpp); eodm/detail/ is private.
# The C++ sources are listed once, in sources.txt, which web/build.sh reads too.
file(STRINGS sources.txt eodm_runtime_sources REGEX "^[^#]")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS sources.txt)
add_library(eodm_runtime ${eodm_runtime_sources} src/c_api.cpp src/c_api_atlas.cpp)
target_include_directories(eodm_runtime PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(eodm_runtime PUBLIC eodm::format PRIVATE m)  # sqrt: Euclidean queries
target_compile_features(eodm_runtime PUBLIC cxx_std_17)
set_target_properties(eodm_runtime PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME runtime
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
add_library(eodm::runtime ALIAS eodm_runtime)
