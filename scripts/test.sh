#!/usr/bin/env bash
# Builds what is out of date (configuring build/ first if it has never been configured) and runs
# the whole test suite. Exits non-zero if anything fails to build, any test fails, or no test
# was found at all.
set -euo pipefail
cd "$(dirname "$0")/.."

if [ ! -f build/CMakeCache.txt ]; then
  cmake -S . -B build -G Ninja
fi
cmake --build build
ctest --test-dir build --output-on-failure --no-tests=error
