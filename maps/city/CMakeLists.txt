# eodm_city: the synthetic city generator (maps/README.md, "A synthetic city"). Plain C++17, no
# dependency: it writes the PCD itself.
add_executable(eodm_city city_generator.cpp city_layout.cpp surface_sampler.cpp pcd_stream.cpp)
