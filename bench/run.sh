#!/usr/bin/env bash
# Runs the benchmarks of docs/benchmarks.md: query time against the dense distance map (medians of 9
# repetitions in random order, both measured in the same process on the same points) and build cost against
# world size (one process per configuration, for honest peak memory).
#   bash bench/run.sh [build-dir]        (default: build; configures and builds it if needed)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
if [ ! -x "$build/bench/eodm_query_bench" ]; then
  cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$build" --target eodm_query_bench eodm_build_scaling
fi
echo "# machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(date -u +%F)"
echo "## query time (median of 9, interleaved)"
# The repetitions of all the benchmarks run in random order, so that a slow spell of the shared
# machine falls on EODM and the dense map alike instead of on whichever ran then.
"$build/bench/eodm_query_bench" --benchmark_repetitions=9 --benchmark_enable_random_interleaving=true \
  --benchmark_report_aggregates_only=true --benchmark_min_time=0.2 2>&1 | grep -E "median|world|MiB|boxes"
echo "## build cost"
for config in 256-500 1024-4000 4096-20 65536-20; do
  "$build/bench/eodm_build_scaling" "$config"
done
