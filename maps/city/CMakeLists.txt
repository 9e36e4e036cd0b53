# eodm_city: the synthetic city generator (maps/README.md, "A synthetic city"). Plain C++17: it
# writes the PCD itself; liboctomap (as the compiler finds it) for --octomap's tree.
add_executable(eodm_city city_generator.cpp city_layout.cpp surface_sampler.cpp pcd_stream.cpp
                         temporary_file.cpp octomap_sink.cpp)
find_package(octomap REQUIRED)
target_include_directories(eodm_city SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
# One header of the compiler's, header-only (stderr_silence.hpp): the generator links nothing of it.
target_include_directories(eodm_city PRIVATE ${PROJECT_SOURCE_DIR}/compiler/src)
target_link_libraries(eodm_city PRIVATE ${OCTOMAP_LIBRARIES})
