#!/usr/bin/env bash
# EODM in a ROS 2 workspace: a scratch colcon workspace holding the repository (a symlink, as a
# user would clone it into src/) and a downstream package that depends on it (package.xml
# <depend>eodm</depend>, find_package(eodm CONFIG)). colcon must order them, build and install
# EODM from its package.xml (build_type cmake), and the downstream program must link and run.
#
#   colcon_workspace_test.sh REPO [CMAKE_ARG ...]
#
# Extra arguments go to EODM's configure (the test passes the options that keep the build to
# the runtime and the compiler). Exit status 77, with the reason, when colcon is absent.
set -euo pipefail

repo=$(cd "$1" && pwd)
shift
if ! command -v colcon > /dev/null || ! colcon build --help 2> /dev/null | grep -q -- --cmake-args; then
  echo "skipped: colcon with its CMake support is not installed (Debian: python3-colcon-core python3-colcon-cmake)"
  exit 77
fi

work=$(mktemp -d /tmp/eodm_colcon_XXXXXX)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/src/eodm_consumer"
ln -s "$repo" "$work/src/eodm"

consumer=$work/src/eodm_consumer
cat > "$consumer/package.xml" <<'XML'
<?xml version="1.0"?>
<package format="3">
  <name>eodm_consumer</name>
  <version>0.0.1</version>
  <description>A downstream package of the EODM colcon test.</description>
  <maintainer email="test@example.invalid">test</maintainer>
  <license>none</license>
  <buildtool_depend>cmake</buildtool_depend>
  <depend>eodm</depend>
  <export><build_type>cmake</build_type></export>
</package>
XML
cat > "$consumer/CMakeLists.txt" <<'CMAKE'
cmake_minimum_required(VERSION 3.16)
project(eodm_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(eodm CONFIG REQUIRED)
add_executable(eodm_consumer main.cpp)
target_link_libraries(eodm_consumer PRIVATE eodm::runtime)
install(TARGETS eodm_consumer RUNTIME DESTINATION bin)
CMAKE
cat > "$consumer/main.cpp" <<'CPP'
// Opens a file that is not a map: the installed runtime links, runs and reports the error.
#include <cstdio>
#include "eodm/eodm.hpp"
int main() {
  try {
    eodm::Map::open("/nonexistent.eodm");
  } catch (const eodm::Error& e) {
    std::printf("eodm_consumer: %s\n", e.what());
    return 0;
  }
  return 1;
}
CPP

cd "$work"
# One job at a time, as every build on this project's shared machines.
export CMAKE_BUILD_PARALLEL_LEVEL=1
if ! colcon build --executor sequential --event-handlers console_cohesion+ --cmake-args "$@" > "$work/colcon.log" 2>&1; then
  tail -40 "$work/colcon.log"
  echo "FAILED: colcon build"
  exit 1
fi

fail() { echo "FAILED: $*"; exit 1; }
prefix=$work/install/eodm
for f in include/eodm/eodm.hpp lib/cmake/eodm/eodmConfig.cmake lib/pkgconfig/eodm.pc share/eodm/package.xml \
         share/ament_index/resource_index/packages/eodm; do
  [ -e "$prefix/$f" ] || fail "colcon installed no $f under install/eodm"
done
compgen -G "$prefix/lib/libeodm_runtime.*" > /dev/null || fail "colcon installed no libeodm_runtime under install/eodm/lib"
if grep -q -- "-DEODM_BUILD_COMPILER=OFF" <<< "$*"; then :; else
  [ -x "$prefix/bin/eodmc" ] || fail "no install/eodm/bin/eodmc"
  "$prefix/bin/eodmc" --version > /dev/null || fail "the installed eodmc does not run"
fi
out=$("$work/install/eodm_consumer/bin/eodm_consumer") || fail "the downstream package's program failed: $out"
grep -q "cannot open for reading" <<< "$out" || fail "unexpected output from the downstream program: $out"
echo "colcon: built and installed eodm and a package depending on it ($(grep -c 'Finished <<<' "$work/colcon.log") packages)"
