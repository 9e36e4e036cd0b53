#!/usr/bin/env bash
# Builds what is out of date (configuring build/ first if it has never been configured) and runs
# the whole test suite. Exits non-zero if anything fails to build, any test fails, or no test
# was found at all.
#
# Tests labelled "large" (compiling every real OctoMap file of ../shared/maps/octomap/, about five
# minutes together) are included; EODM_LARGE_TESTS=0 leaves them out for a quick run, configuring
# build/ with -DEODM_LARGE_TESTS=OFF (and a later run without it, ON again).
#
# Then the tests of damaged and lying files and the fuzzers' regression inputs run again under
# AddressSanitizer and UndefinedBehaviorSanitizer (build-asan/, as scripts/sanitize.sh configures
# it): a read past a section that happens to land in mapped memory passes the plain build, and
# only a sanitizer sees it. EODM_SANITIZED_TESTS=0 leaves this stage out.
set -euo pipefail
cd "$(dirname "$0")/.."

large=ON
if [ "${EODM_LARGE_TESTS:-1}" = 0 ]; then large=OFF; fi
if [ ! -f build/CMakeCache.txt ] || ! grep -q "^EODM_LARGE_TESTS:BOOL=$large\$" build/CMakeCache.txt; then
  cmake -S . -B build -G Ninja -DEODM_LARGE_TESTS=$large
fi
cmake --build build
ctest --test-dir build --output-on-failure --no-tests=error -j2

if [ "${EODM_SANITIZED_TESTS:-1}" != 0 ]; then
  if [ ! -f build-asan/CMakeCache.txt ]; then
    cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DEODM_SANITIZE=ON -DEODM_BUILD_BENCH=OFF \
      -DEODM_LARGE_TESTS=OFF
  fi
  cmake --build build-asan --target eodm_tests
  ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 ./build-asan/tests/eodm_tests \
    --gtest_filter='FuzzRegression.*:Hostile*:Lying*'
fi
