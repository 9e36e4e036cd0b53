#!/usr/bin/env bash
# The consumer-project test of docs/embedding.md: installs this build into a scratch prefix and
# builds tests/embedding/consumer against it three ways — find_package(eodm CONFIG), pkg-config,
# and add_subdirectory of the source tree — then runs each against a map compiled by the
# installed eodmc, and checks they all print the same distance.
#   consumer_test.sh CMAKE BUILD_DIR SOURCE_DIR GENERATOR WORK_DIR
set -euo pipefail
cmake=$1 build=$2 src=$3 generator=$4 work=$5
rm -rf "$work" && mkdir -p "$work"
prefix=$work/prefix
consumer=$src/tests/embedding/consumer

"$cmake" --install "$build" --prefix "$prefix" > "$work/install.log"
"$prefix/bin/eodmc" build "$src/maps/rooms-64.lin" -o "$work/rooms-64.eodm" > /dev/null
point=(10.25 20.5 4)

# 1. find_package(eodm CONFIG)
"$cmake" -S "$consumer" -B "$work/package" -G "$generator" -DCMAKE_PREFIX_PATH="$prefix" > "$work/package.log"
"$cmake" --build "$work/package" >> "$work/package.log"
expect=$("$work/package/consumer" "$work/rooms-64.eodm" "${point[@]}")
test "$("$work/package/consumer_c" "$work/rooms-64.eodm" "${point[@]}")" = "$expect"
# The robot component: a one-sphere arm at (10.25 - 3, 20.5, 4) in voxels, 10 voxels per metre,
# puts its sphere at the point above; its distance must be the same.
if [ -f "$prefix/include/eodm/robot/robot_model.hpp" ]; then
  robot=$("$work/package/consumer_robot" "$work/rooms-64.eodm" "$consumer/one_sphere.urdf" 7.25 20.5 4 10)
  test "${robot#* }" = "${expect#distance }"
fi

# The compiler component: a program compiles an OcTree it made itself, in memory and to a file.
test -x "$work/package/consumer_compiler"
"$work/package/consumer_compiler" "$work/own-tree.eodm" > "$work/compiler.log"
"$prefix/bin/eodmc" verify "$work/own-tree.eodm" > /dev/null

# 2. pkg-config (C++ and C; the C program links the C++ runtime through Libs.private)
pc=$(dirname "$(find "$prefix" -name eodm.pc | head -1)")
export PKG_CONFIG_PATH=$pc
test "$(pkg-config --modversion eodm)" = "$(sed -n 's/^project(eodm VERSION \([0-9.]*\).*/\1/p' "$src/CMakeLists.txt")"
c++ -std=c++17 "$consumer/consumer.cpp" $(pkg-config --cflags --libs eodm) -o "$work/pc_consumer"
cc "$consumer/consumer_c.c" $(pkg-config --cflags --libs --static eodm) -o "$work/pc_consumer_c"
test "$("$work/pc_consumer" "$work/rooms-64.eodm" "${point[@]}")" = "$expect"
test "$("$work/pc_consumer_c" "$work/rooms-64.eodm" "${point[@]}")" = "$expect"

# 3. add_subdirectory of the source tree: only the runtime is built
"$cmake" -S "$consumer" -B "$work/subdir" -G "$generator" -DEODM_SOURCE_DIR="$src" > "$work/subdir.log"
"$cmake" --build "$work/subdir" >> "$work/subdir.log"
if [ -e "$work/subdir/eodm/compiler" ]; then echo "add_subdirectory built the compiler too" >&2; exit 1; fi
test "$("$work/subdir/consumer" "$work/rooms-64.eodm" "${point[@]}")" = "$expect"

echo "consumer: find_package, pkg-config and add_subdirectory all give '$expect'"
