#!/usr/bin/env bash
# The real-maps table of docs/benchmarks.md: every OctoMap scan of ../shared/maps/octomap compiled
# with eodmc (build time and peak memory as measured by /usr/bin/time), then
# eodm_octomap_query_bench on it: the .eodm against OctoMap's memoryUsage() of the same tree, and
# OcTree::search against collides(p, 2 x resolution), distance(p) (one point a call and 64 a call)
# and closest(p) at the same 200,000 uniform points in the scan's occupied bounding box, medians of
# 7 passes taken in turns, in one process.
#   bash bench/real_maps.sh [build-dir] [out-dir]     (defaults: build, build/real-maps)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
out=${2:-$build/real-maps}
maps=../shared/maps/octomap
if [ ! -d "$maps" ]; then
  echo "real_maps.sh: $maps is absent; nothing to measure" >&2
  exit 0
fi
cmake --build "$build" --target eodmc eodm_octomap_query_bench >/dev/null
mkdir -p "$out"
echo "# machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(date -u +%F)"
echo
echo "| scan | build | peak memory | nodes | bricks |"
echo "|---|---:|---:|---:|---:|"
for scan in "$maps"/*.bt "$maps"/*.ot; do
  name=$(basename "$scan")
  /usr/bin/time -f "%e %M" -o "$out/$name.time" "$build/compiler/eodmc" build "$scan" -o "$out/$name.eodm" \
    > "$out/$name.log"
  read -r secs kb < "$out/$name.time"
  nodes=$(sed -n 's/^  nodes *\([0-9]*\) (\([0-9]*\) bricks.*/\1 | \2/p' "$out/$name.log")
  printf '| %s | %.1f s | %.0f MiB | %s |\n' "$name" "$secs" "$((kb / 1024))" "$nodes"
done
echo
echo "| scan | .eodm | OctoMap memoryUsage() | ratio | search ns | collides(2 res) ns | / search | distance ns | / search | distance, 64 a call, ns | / search | closest ns | / distance | one dependent read ns |"
echo "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
for scan in "$maps"/*.bt "$maps"/*.ot; do
  name=$(basename "$scan")
  "$build/bench/eodm_octomap_query_bench" "$out/$name.eodm" "$scan" 2>/dev/null
done
