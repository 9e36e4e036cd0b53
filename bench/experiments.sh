#!/usr/bin/env bash
# The thesis' chapter 4 rerun, from nothing to docs/benchmarks.md:
#   1. builds eodm_environments, eodm_thesis_bench, eodmc and, when eodm::robot is built,
#      eodm_robot_arm_bench (configures the build dir if needed);
#   2. writes the ten standard environments as .lin files (and the 3D ones as OctoMap .bt files,
#      the peers' map) and compiles each with eodmc, checking that a .bt gives its .lin's map;
#   3. runs the harness: every method (and on the 3D worlds today's peers, OctoMap, FCL and
#      DynamicEDT3D, those whose packages are installed) on every standard environment, then
#      the 3D scale series, CSV files into docs/benchmarks/data/ (with machine.txt: which
#      machine, when, how long);
#   4. checks that each .eodm file eodmc wrote has exactly the bytes the harness measured;
#   5. thesis Table 4.5: the bundled spherized Panda (maps/samples/) in 3d-3-many
#      (robot_arm.csv), skipped with a message when eodm::robot is absent;
#   6. draws the plots into docs/benchmarks/ and writes the tables into docs/benchmarks.md.
#
#   bash bench/experiments.sh [build-dir]      (default: build)
#   QUERIES=20000 REPETITIONS=3 bash bench/experiments.sh    (a quicker, noisier run)
#   JOBS=1 bash bench/experiments.sh                          (compile on one core)
#
# About 10 minutes from nothing on the project's 2-core machine, compiling on one core included
# (6 with the build up to date); the scale series (worlds up to 65536^3, the DM up to 1024^3 =
# 2 GiB of memory) and the peers (FCL: 2-8 us a query, DynamicEDT3D: seconds to build) take
# most of the run.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
queries=${QUERIES:-100000}
repetitions=${REPETITIONS:-5}
data=docs/benchmarks/data
maps="$build/thesis-maps"
python=/usr/bin/python3  # Debian's, which has python3-matplotlib
arm=maps/samples/vamp_panda_spherized.urdf  # bundled, with its licence
start=$(date +%s)
load=$(cut -d' ' -f1-3 /proc/loadavg)

if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
fi
targets="eodm_environments eodm_thesis_bench eodmc"
# (grep reads all of the list: with -q, cmake could die of SIGPIPE and pipefail say no)
if cmake --build "$build" --target help | grep '^eodm_robot_arm_bench:' >/dev/null; then
  targets="$targets eodm_robot_arm_bench"
fi
cmake --build "$build" -j "${JOBS:-$(nproc)}" --target $targets

mkdir -p "$data" "$maps"
"$build/bench/eodm_environments" "$maps" --bt
for lin in "$maps"/*.lin; do
  "$build/compiler/eodmc" build "$lin" -o "${lin%.lin}.eodm" >/dev/null
done
# The peers query the same worlds as OctoMap trees (written as .bt above): compiled by eodmc, each
# must give the .lin's map exactly, every section byte for byte (only the 384-byte header, which
# records the source's occupancy rule, differs).
for bt in "$maps"/*.bt; do
  [ -e "$bt" ] || continue
  "$build/compiler/eodmc" build "$bt" --bbox 0 0 0 256 256 256 -o "${bt%.bt}-from-bt.eodm" >/dev/null
  if ! cmp -s -i 384 "${bt%.bt}.eodm" "${bt%.bt}-from-bt.eodm"; then
    echo "error: $bt does not compile to the map of ${bt%.bt}.lin" >&2
    exit 1
  fi
done

"$build/bench/eodm_thesis_bench" "$data" --queries "$queries" --repetitions "$repetitions"

# The harness measures EODM's memory as the bytes of the serialised map; eodmc's files from the
# .lin files must be exactly that size.
tail -n +2 "$data/methods.csv" | while IFS=, read -r env method _metric _exact bytes _; do
  [ "$method" = EODM ] || continue
  file=$(stat -c %s "$maps/$env.eodm")
  if [ "$file" != "$bytes" ]; then
    echo "error: $maps/$env.eodm has $file bytes, the harness measured $bytes" >&2
    exit 1
  fi
done

# Thesis Table 4.5. The base at the world's centre, 1 cm voxels (robot_arm_bench.cpp).
rm -f "$data/robot_arm.csv"
if [[ " $targets " != *" eodm_robot_arm_bench "* ]]; then
  echo "robot arm (thesis Table 4.5) skipped: eodm::robot is not built (needs liburdfdom-dev, libeigen3-dev)" >&2
elif [ ! -f "$arm" ]; then
  echo "robot arm (thesis Table 4.5) skipped: $arm is absent" >&2
else
  "$build/bench/eodm_robot_arm_bench" "$arm" "$data/robot_arm.csv" --repetitions 7 \
    --environment 3d-3-many --base 128,128,128
fi

elapsed=$(( $(date +%s) - start ))
{
  echo "cpu: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
  echo "cores: $(nproc)"
  echo "date: $(date -u +%F)"
  echo "kernel: $(uname -sr)"
  echo "load: $load"
  echo "elapsed: $((elapsed / 60)) min $((elapsed % 60)) s"
  echo "queries: $queries per point set, $repetitions repetitions"
} > "$data/machine.txt"

"$python" bench/plots.py "$data" docs/benchmarks
"$python" bench/thesis_tables.py "$data" docs/benchmarks.md
echo "done in $((elapsed / 60)) min $((elapsed % 60)) s: docs/benchmarks.md, docs/benchmarks/*.png, $data/"
