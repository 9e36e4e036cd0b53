add_executable(eodm_query_bench query_bench.cpp)
target_link_libraries(eodm_query_bench PRIVATE eodm::compiler eodm::runtime benchmark::benchmark)
add_executable(eodm_build_scaling build_scaling.cpp)
target_link_libraries(eodm_build_scaling PRIVATE eodm::compiler)
