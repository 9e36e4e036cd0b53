#!/usr/bin/env bash
# Builds what is out of date (configuring build/ first if it has never been configured) and runs
# the whole test suite. Exits non-zero if anything fails to build, any test fails, or no test
# was found at all.
#
# Tests labelled "large" (compiling the big real OctoMap files of ../shared/maps/octomap/, from a
# minute to tens of minutes each) are left out unless EODM_LARGE_TESTS=1, which configures
# build/ with -DEODM_LARGE_TESTS=ON (and a later run without it, OFF again).
set -euo pipefail
cd "$(dirname "$0")/.."

large=OFF
if [ "${EODM_LARGE_TESTS:-0}" = 1 ]; then large=ON; fi
if [ ! -f build/CMakeCache.txt ] || ! grep -q "^EODM_LARGE_TESTS:BOOL=$large\$" build/CMakeCache.txt; then
  cmake -S . -B build -G Ninja -DEODM_LARGE_TESTS=$large
fi
cmake --build build
ctest --test-dir build --output-on-failure --no-tests=error
