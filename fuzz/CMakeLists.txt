# libFuzzer targets (docs/fuzzing.md). Configured only with -DEODM_FUZZ=ON and clang; the top
# level has already put ASan, UBSan and coverage instrumentation on every library, so here only
# the link with libFuzzer's driver is added.
add_executable(map_fuzzer map_fuzzer.cpp)
target_link_libraries(map_fuzzer PRIVATE eodm::runtime)
target_compile_options(map_fuzzer PRIVATE -fsanitize=fuzzer)
target_link_options(map_fuzzer PRIVATE -fsanitize=fuzzer)

if(TARGET eodm_compiler)
  add_executable(lin_fuzzer lin_fuzzer.cpp)
  target_link_libraries(lin_fuzzer PRIVATE eodm::compiler_internals eodm::runtime)
  target_include_directories(lin_fuzzer PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)  # oracle.hpp
  target_compile_options(lin_fuzzer PRIVATE -fsanitize=fuzzer)
  target_link_options(lin_fuzzer PRIVATE -fsanitize=fuzzer)
endif()

# One target per reader, from reader_fuzzer.cpp (its EODM_FUZZ_READER values).
if(TARGET eodm_compiler)
  set(reader_fuzzers octomap_bt 1 octomap_ot 2 movingai 3 pgm 4 png 5 yaml 6 zstd 7)
  while(reader_fuzzers)
    list(POP_FRONT reader_fuzzers name value)
    add_executable(${name}_fuzzer reader_fuzzer.cpp)
    target_compile_definitions(${name}_fuzzer PRIVATE EODM_FUZZ_READER=${value})
    target_link_libraries(${name}_fuzzer PRIVATE eodm::compiler_internals eodm::runtime)
    target_compile_options(${name}_fuzzer PRIVATE -fsanitize=fuzzer)
    target_link_options(${name}_fuzzer PRIVATE -fsanitize=fuzzer)
  endwhile()
endif()

# The atlas manifest, through the validation Atlas::open runs (runtime/src/atlas_manifest.hpp,
# private: included from runtime/src), then Atlas::open and the queries beside the seed
# atlases' tiles, which fuzz/make_corpus.sh writes.
add_executable(atlas_manifest_fuzzer atlas_manifest_fuzzer.cpp)
target_link_libraries(atlas_manifest_fuzzer PRIVATE eodm::runtime)
target_include_directories(atlas_manifest_fuzzer PRIVATE ${PROJECT_SOURCE_DIR}/runtime/src)
target_compile_definitions(atlas_manifest_fuzzer PRIVATE EODM_FUZZ_ATLAS_TILES="${PROJECT_SOURCE_DIR}/fuzz/corpus/atlas_tiles")
target_compile_options(atlas_manifest_fuzzer PRIVATE -fsanitize=fuzzer)
target_link_options(atlas_manifest_fuzzer PRIVATE -fsanitize=fuzzer)

# The request parser of `eodmc view` (compiler/tools/eodmc/http_request.cpp: a pure function, so
# its source is compiled in rather than the command line's).
add_executable(http_request_fuzzer http_request_fuzzer.cpp ${PROJECT_SOURCE_DIR}/compiler/tools/eodmc/http_request.cpp)
target_include_directories(http_request_fuzzer PRIVATE ${PROJECT_SOURCE_DIR}/compiler/tools/eodmc)
target_compile_options(http_request_fuzzer PRIVATE -fsanitize=fuzzer)
target_link_options(http_request_fuzzer PRIVATE -fsanitize=fuzzer)

# The PCD point-cloud reader (pcd_fuzzer.cpp).
if(TARGET eodm_compiler)
  add_executable(pcd_fuzzer pcd_fuzzer.cpp)
  target_link_libraries(pcd_fuzzer PRIVATE eodm::compiler_internals eodm::runtime)
  target_compile_options(pcd_fuzzer PRIVATE -fsanitize=fuzzer)
  target_link_options(pcd_fuzzer PRIVATE -fsanitize=fuzzer)
endif()
