#!/usr/bin/env bash
# One command from a fresh Debian (12 or later) machine to a working eodmc: installs the build
# dependencies, configures and builds everything, compiles the bundled 3D sample map and runs
# ten random robot queries on it.
#
# Safe to run again: packages already installed are not fetched again (no apt-get update then),
# the build is incremental and the sample map is simply rebuilt. Runs as root or as a user with
# sudo. Set CMAKE_BUILD_PARALLEL_LEVEL to limit the build's parallelism.
set -euo pipefail
cd "$(dirname "$0")/.."

# The runtime needs none of these. The compiler: Eigen, CLI11, zstd, PNG, liboctomap, and liblzf for
# binary_compressed PCD point clouds (LZF, as PCL writes them; not PCL itself, ~459 packages); robot models:
# urdfdom; the planner example: OMPL and FCL; the benchmarks' peers: FCL, DynamicEDT3D; the plots:
# matplotlib; the Python module: pybind11, numpy (its tests: pytest; its benchmark: scipy; eodm.atlas.build,
# an atlas's tiles as tasks on a Dask cluster, and its test: python3-distributed); the viewer:
# emscripten, and its test: chromium, python3-websocket; tests:
# GoogleTest; benchmarks: Google Benchmark; the C test and pkg-config check: gcc, pkg-config; the
# ROS 2 workspace test: colcon (core, cmake, and ros for package.xml).
packages=(cmake g++ gcc ninja-build pkg-config libeigen3-dev libcli11-dev libzstd-dev libpng-dev liblzf-dev libgtest-dev
          libgmock-dev libbenchmark-dev liboctomap-dev liburdfdom-dev libompl-dev libfcl-dev
          libdynamicedt3d-dev python3-matplotlib pybind11-dev python3-dev python3-numpy python3-pytest python3-scipy
          python3-distributed emscripten chromium python3-websocket python3-colcon-core python3-colcon-cmake python3-colcon-ros
          libboost-serialization-dev libboost-filesystem-dev libboost-system-dev libode-dev)
# (the last four: libraries that OMPL's CMake package links by name but libompl-dev does not pull in)

sudo=()
if [ "$(id -u)" -ne 0 ]; then sudo=(sudo); fi

installed() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q 'install ok installed'; }

missing=()
for p in "${packages[@]}"; do
  installed "$p" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  "${sudo[@]}" apt-get update
  "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y "${packages[@]}"
fi

cmake -S . -B build -G Ninja
cmake --build build
./build/compiler/eodmc build maps/rooms-64.lin -o build/rooms-64.eodm
./build/compiler/eodmc query build/rooms-64.eodm --random 10 --seed 1 --radius 1:2
