#!/usr/bin/env bash
# Runs the libFuzzer targets (docs/fuzzing.md), one after the other, one process each:
#   bash fuzz/run.sh SECONDS [TARGET]     (default: all of them)
# TARGET: map_fuzzer, lin_fuzzer, a reader's: octomap_bt_fuzzer, octomap_ot_fuzzer,
# movingai_fuzzer, pgm_fuzzer, png_fuzzer, yaml_fuzzer, zstd_fuzzer; atlas_manifest_fuzzer,
# http_request_fuzzer (the request parser of eodmc view), or pcd_fuzzer.
# Configures and builds build-fuzz/ with clang if needed (CMAKE_BUILD_PARALLEL_LEVEL jobs,
# default 1), writes the seed corpora (fuzz/make_corpus.sh), runs each target for SECONDS on its
# corpus (which keeps what the run adds), and prints the executions, the speed, the corpus size
# and whether a crash, leak, timeout or out-of-memory input was found: those are saved under
# fuzz/artifacts/TARGET/, and the script then exits with status 1.
set -euo pipefail
cd "$(dirname "$0")/.."

all=(map_fuzzer lin_fuzzer octomap_bt_fuzzer octomap_ot_fuzzer movingai_fuzzer pgm_fuzzer png_fuzzer yaml_fuzzer
     zstd_fuzzer atlas_manifest_fuzzer http_request_fuzzer pcd_fuzzer)
if [ $# -lt 1 ] || [ $# -gt 2 ] || ! [[ $1 =~ ^[0-9]+$ ]]; then
  echo "usage: $0 SECONDS [${all[*]}]" >&2
  exit 2
fi
seconds=$1
targets=("${all[@]}")
if [ $# -eq 2 ]; then
  [[ " ${all[*]} " == *" $2 "* ]] || { echo "run.sh: unknown target '$2' (${all[*]})" >&2; exit 2; }
  targets=("$2")
fi
# The dictionary of each target that has one (fuzz/dict/).
dictOf() {
  case $1 in
    octomap_*) echo "-dict=fuzz/dict/octomap.dict" ;;
    movingai_fuzzer | pgm_fuzzer | yaml_fuzzer) echo "-dict=fuzz/dict/grid.dict" ;;
    http_request_fuzzer) echo "-dict=fuzz/dict/http.dict" ;;
    pcd_fuzzer) echo "-dict=fuzz/dict/pcd.dict" ;;
  esac
}

build=build-fuzz
if [ ! -f "$build/CMakeCache.txt" ]; then
  CC=clang CXX=clang++ cmake -S . -B "$build" -G Ninja -DEODM_FUZZ=ON -DEODM_BUILD_TESTS=OFF -DEODM_BUILD_BENCH=OFF
fi
cmake --build "$build" -j "${CMAKE_BUILD_PARALLEL_LEVEL:-1}"
bash fuzz/make_corpus.sh "$build"

# Sanitizer reports with a stack trace (the instrumented code already makes every UBSan report fatal).
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1}
found=0
for target in "${targets[@]}"; do
  corpus=fuzz/corpus/${target%_fuzzer}
  artifacts=fuzz/artifacts/$target
  log=$build/fuzz/$target.log
  mkdir -p "$artifacts"
  before=$(ls "$artifacts" | wc -l)
  echo "run.sh: $target for $seconds s on $corpus (log: $log)"
  status=0
  # shellcheck disable=SC2046
  "$build/fuzz/$target" "$corpus" -max_total_time="$seconds" -rss_limit_mb=4096 -timeout=10 $(dictOf "$target") \
    -print_final_stats=1 -artifact_prefix="$artifacts/" > "$log" 2>&1 || status=$?
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  speed=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  if [ -z "$runs" ]; then  # a crash ends the run before the final stats: the last status line
    runs=$(grep -o '^#[0-9]*' "$log" | tail -1 | tr -d '#')
    speed=$(grep -o 'exec/s: [0-9]*' "$log" | tail -1 | sed 's/exec.s: //')
  fi
  echo "  executions ${runs:-?}, ${speed:-?} exec/s, corpus $(ls "$corpus" | wc -l) files"
  new=$(($(ls "$artifacts" | wc -l) - before))
  if [ "$status" -ne 0 ] || [ "$new" -gt 0 ]; then
    found=1
    echo "  FOUND a problem (exit status $status):"
    grep -E '^==[0-9]+==ERROR|runtime error:|violated:|ALARM|out-of-memory|Test unit written' "$log" | head -5 | sed 's/^/    /'
    echo "  reproduce: $build/fuzz/$target $artifacts/<file>"
  else
    echo "  no crash"
  fi
done
exit "$found"
