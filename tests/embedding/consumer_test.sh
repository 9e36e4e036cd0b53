#!/usr/bin/env bash
# The consumer-project test of docs/embedding.md: installs this build into a scratch prefix
# (checking that every file lands under it: the Python package, the viewer's page; and that a
# DESTDIR install stays in its stage), serves the viewer from a moved copy of the prefix, and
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
# Every installed file under the prefix (the Python package too), none anywhere else.
outside=$(grep -v "^$prefix/" "$build/install_manifest.txt" || true)
if [ -n "$outside" ]; then echo "installed outside the prefix $prefix:" >&2; echo "$outside" >&2; exit 1; fi
if [ -f "$build/python/eodm/__init__.py" ]; then
  package=$(dirname "$(grep '/eodm/__init__.py$' "$build/install_manifest.txt")")
  case $package in "$prefix"/lib/python3*/*-packages/eodm) ;; *) echo "the Python package went to $package" >&2; exit 1 ;; esac
  PYTHONPATH=$(dirname "$package") /usr/bin/python3 -c "import eodm, sys; sys.exit(0 if eodm.__file__.startswith('$package/') else 1)"
fi
# A staged install (DESTDIR): the manifest names the files under the prefix, every one of them
# in the stage; nothing under the prefix itself.
DESTDIR=$work/stage "$cmake" --install "$build" --prefix /opt/eodm-staged > "$work/stage.log"
outside=$(grep -v "^/opt/eodm-staged/" "$build/install_manifest.txt" || true)
while read -r file; do [ -f "$work/stage$file" ] || outside="$outside $file (not in the stage)"; done < "$build/install_manifest.txt"
if [ -n "$outside" ] || [ -e /opt/eodm-staged ]; then echo "a DESTDIR install left its stage:" >&2; echo "$outside" >&2; exit 1; fi
"$prefix/bin/eodmc" build "$src/maps/rooms-64.lin" -o "$work/rooms-64.eodm" > /dev/null

# The installed viewer: `eodmc view` from a copy of the prefix moved elsewhere serves the page and
# the module installed beside its binary (a marker added to the installed page proves it is
# that copy, not the build tree's), on 127.0.0.1, for at most 20 seconds.
if [ -f "$build/web/eodm_wasm.wasm" ]; then
  moved=$work/moved-prefix
  cp -a "$prefix" "$moved"
  test -f "$moved/share/eodm/web/eodm_wasm.wasm"
  echo "<!-- the installed copy -->" >> "$moved/share/eodm/web/index.html"
  timeout 20 "$moved/bin/eodmc" view "$work/rooms-64.eodm" --port 0 --points 1000 > "$work/view.log" 2>&1 &
  viewer=$!
  for _ in $(seq 100); do grep -q 'http://127.0.0.1:' "$work/view.log" && break; sleep 0.1; done
  url=$(grep -o 'http://127.0.0.1:[0-9]*/' "$work/view.log")
  served=$(/usr/bin/python3 -c "
import sys, urllib.request
page = urllib.request.urlopen(sys.argv[1], timeout=5).read()
wasm = urllib.request.urlopen(sys.argv[1] + 'eodm_wasm.wasm', timeout=5).read()
print('ok' if b'the installed copy' in page and wasm == open(sys.argv[2], 'rb').read() else 'not the installed page')
" "$url" "$moved/share/eodm/web/eodm_wasm.wasm")
  kill "$viewer" 2> /dev/null || true
  wait "$viewer" 2> /dev/null || true
  if [ "$served" != ok ]; then echo "eodmc view from the moved prefix: $served" >&2; cat "$work/view.log" >&2; exit 1; fi
fi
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
