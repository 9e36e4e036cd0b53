#!/usr/bin/env bash
# Builds what is out of date (configuring build/ first if it has never been configured) and runs
# the whole test suite. Exits non-zero if anything fails to build, any test fails, or no test
# was found at all.
#
# Tests labelled "large" (compiling the big real OctoMap files of ../shared/maps/octomap/, from
# tens of seconds to several minutes each) are left out unless EODM_LARGE_TESTS=1.
set -euo pipefail
cd "$(dirname "$0")/.."

if [ ! -f build/CMakeCache.txt ]; then
  cmake -S . -B build -G Ninja
fi
cmake --build build
if [ "${EODM_LARGE_TESTS:-0}" = 1 ]; then
  ctest --test-dir build --output-on-failure --no-tests=error
else
  ctest --test-dir build --output-on-failure --no-tests=error --label-exclude large
fi
