#!/usr/bin/env bash
# Builds the runtime for the browser: the runtime's sources and eodm::robot's kinematics, unchanged
# (Eigen from Debian's libeigen3-dev, header-only), and web/src/eodm_wasm.cpp,
# with emscripten (Debian: emscripten), into OUT_DIR/eodm_wasm.js and eodm_wasm.wasm, and copies
# the viewer page (web/page/) beside them: everything `eodmc view` serves (docs/viewer.md). The
# module keeps emscripten's in-memory file system (FS), where the page puts an atlas's files.
#   bash web/build.sh [OUT_DIR]        (default: build/web)
# Exits 0 with a message, building nothing, when em++ is absent.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-build/web}
if ! command -v em++ > /dev/null; then
  echo "web/build.sh: em++ not found (Debian: emscripten): the viewer's module is not built" >&2
  exit 0
fi
# Debian's emscripten runs its JavaScript tools with the system node; their modules (acorn) live
# in Debian's node path, which a node from elsewhere does not search.
export NODE_PATH=${NODE_PATH:-/usr/share/nodejs}
mkdir -p "$out"
# The runtime's C++ sources, from the list runtime/CMakeLists.txt builds (the C API stays out:
# eodm_wasm.cpp is the module's own C surface).
runtime_sources=()
while read -r line; do
  case $line in '#'* | '') ;; *) runtime_sources+=("runtime/$line") ;; esac
done < runtime/sources.txt
exports=_eodm_buffer,_eodm_open,_eodm_error,_eodm_dimension,_eodm_levels,_eodm_voxel_size,_eodm_origin,_eodm_extent
exports=$exports,_eodm_leaf_count,_eodm_node_count,_eodm_byte_size,_eodm_distance_batch,_eodm_check_batch
exports=$exports,_eodm_node_batch,_eodm_probe,_eodm_probe_code,_eodm_robot_load,_eodm_robot_dof
exports=$exports,_eodm_robot_sphere_count,_eodm_robot_limit,_eodm_robot_joint_name,_eodm_robot_sphere_link
exports=$exports,_eodm_robot_check,_eodm_box_count,_eodm_boxes,_eodm_rows_down,_eodm_signed_distance_batch
exports=$exports,_eodm_first_contact,_eodm_atlas_open,_eodm_missing_tile,_eodm_tile_file,_eodm_tile_mapped
exports=$exports,_eodm_mapped_bytes,_eodm_held_changes,_eodm_tile_bytes,_eodm_tiles_meeting,_eodm_tile_count,_eodm_tile_edge,_eodm_tile_halo
exports=$exports,_eodm_tile_batch,_malloc,_free
em++ -std=c++17 -O3 -Wall -Wextra -fexceptions \
  -Iformat/include -Iruntime/include -Iruntime/src -Irobot/include -isystem /usr/include/eigen3 \
  "${runtime_sources[@]}" \
  robot/src/robot_model.cpp robot/src/robot_model_bytes.cpp robot/src/sphere_check.cpp web/src/eodm_wasm.cpp \
  -sEXPORTED_FUNCTIONS="[$exports]" \
  -sEXPORTED_RUNTIME_METHODS='["UTF8ToString","stringToUTF8","lengthBytesUTF8","HEAPU8","HEAPF64","FS"]' -sFORCE_FILESYSTEM=1 \
  -sALLOW_MEMORY_GROWTH=1 -sMODULARIZE=1 -sEXPORT_NAME=createEodmModule -sENVIRONMENT=web \
  -o "$out/eodm_wasm.js"
cp web/page/* "$out/"
echo "web/build.sh: $out/eodm_wasm.js, $out/eodm_wasm.wasm ($(stat -c %s "$out/eodm_wasm.wasm") bytes) and the page"
