# libFuzzer targets (docs/fuzzing.md). Configured only with -DEODM_FUZZ=ON and clang; the top
# level has already put ASan, UBSan and coverage instrumentation on every library, so here only
# the link with libFuzzer's driver is added.
add_executable(map_fuzzer map_fuzzer.cpp)
target_link_libraries(map_fuzzer PRIVATE eodm::runtime)
target_compile_options(map_fuzzer PRIVATE -fsanitize=fuzzer)
target_link_options(map_fuzzer PRIVATE -fsanitize=fuzzer)

if(TARGET eodm_compiler)
  add_executable(lin_fuzzer lin_fuzzer.cpp)
  target_link_libraries(lin_fuzzer PRIVATE eodm::compiler eodm::runtime)
  target_include_directories(lin_fuzzer PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # oracle.hpp
  target_compile_options(lin_fuzzer PRIVATE -fsanitize=fuzzer)
  target_link_options(lin_fuzzer PRIVATE -fsanitize=fuzzer)
endif()
