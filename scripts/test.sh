#!/usr/bin/env bash
# Builds what is out of date (configuring build/ first if it has never been configured) and runs
# the whole test suite. Exits non-zero if anything fails to build, any test fails, or no test
# was found at all.
#
# Tests labelled "large" (compiling every real OctoMap file of ../shared/maps/octomap/, about five
# minutes together) are included; EODM_LARGE_TESTS=0 leaves them out for a quick run, configuring
# build/ with -DEODM_LARGE_TESTS=OFF (and a later run without it, ON again).
set -euo pipefail
cd "$(dirname "$0")/.."

large=ON
if [ "${EODM_LARGE_TESTS:-1}" = 0 ]; then large=OFF; fi
if [ ! -f build/CMakeCache.txt ] || ! grep -q "^EODM_LARGE_TESTS:BOOL=$large\$" build/CMakeCache.txt; then
  cmake -S . -B build -G Ninja -DEODM_LARGE_TESTS=$large
fi
cmake --build build
ctest --test-dir build --output-on-failure --no-tests=error -j2
