#!/usr/bin/env bash
# The test suite under the sanitizers, in build directories of their own:
#   build-asan  AddressSanitizer + UndefinedBehaviorSanitizer, the whole suite but the real scans
#   build-tsan  ThreadSanitizer, the multi-threaded and multi-process tests and the parallel build
# Not part of scripts/test.sh (it takes a few minutes on 2 cores). Exits non-zero on any report.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DEODM_SANITIZE=ON -DEODM_BUILD_BENCH=OFF \
  -DEODM_LARGE_TESTS=OFF
cmake --build build-asan
ctest --test-dir build-asan --output-on-failure --no-tests=error
cmake -S . -B build-tsan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DEODM_BUILD_BENCH=OFF \
  -DCMAKE_CXX_FLAGS=-fsanitize=thread -DCMAKE_EXE_LINKER_FLAGS=-fsanitize=thread
cmake --build build-tsan --target eodm_tests eodm_unit_tests eodm_atlas_tests
TSAN_OPTIONS=halt_on_error=1 ./build-tsan/tests/eodm_tests --gtest_filter='Hostile.EightThreads*:Hostile.FourProc*'
TSAN_OPTIONS=halt_on_error=1 ./build-tsan/tests/eodm_atlas_tests --gtest_filter='Atlas.EightThreads*:AtlasCap.EightThreads*:AtlasPull.AReader*'
TSAN_OPTIONS=halt_on_error=1 ./build-tsan/tests/eodm_unit_tests --gtest_filter='ParallelEncoding.*'
