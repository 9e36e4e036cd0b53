#!/usr/bin/env bash
# The planner table of docs/embedding.md, "Exact motions": RRTConnect for a sphere of radius
# 0.1 m through fr_078_tidyup (../shared), over SEEDS seeds: EODM states with EODM's exact
# motion check; EODM states with OMPL's DiscreteMotionValidator, at half a voxel (this example's
# default) and at OMPL's own default (0.01 of the space's extent, 0.18 m here); and FCL's OcTree
# with the same two discrete resolutions. Each returned path is then checked exactly, every
# segment as a swept sphere (eodmc query --segments --metric euclidean): a path with a segment
# in collision is one the discrete validator let through.
#   bash examples/ompl_planner/compare_motions.sh [SEEDS]     (default 20; needs ../shared)
set -euo pipefail
cd "$(dirname "$0")/../.."
seeds=${1:-20}
scan=../shared/maps/octomap/fr_078_tidyup.bt
if [ ! -f "$scan" ]; then
  echo "compare_motions.sh: $scan is absent; nothing to compare" >&2
  exit 0
fi
cmake --build build --target eodmc ompl_planner > /dev/null
map=build/fr_078_tidyup.eodm
[ -f "$map" ] || build/compiler/eodmc build "$scan" -o "$map" > /dev/null
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# OMPL's default resolution: 0.01 of the planning box's diagonal.
ompl=$(awk 'BEGIN {x = 2.2 + 10.5; y = 4.6 + 8.3; z = 2.0 - 0.3; print 0.01 * sqrt(x * x + y * y + z * z)}')
echo "| checker | motions | solved | median planning s | paths with a segment in collision |"
echo "|---|---|---:|---:|---:|"
for config in "eodm exact -" "eodm discrete 0.025" "eodm discrete $ompl" "fcl discrete 0.025" "fcl discrete $ompl"; do
  read -r checker motion resolution <<< "$config"
  times=() solved=0 colliding=0
  for seed in $(seq 1 "$seeds"); do
    args=("$map" --octomap "$scan" --radius 0.1 --bounds=-10.5,-8.3,0.3,2.2,4.6,2.0 --checker "$checker" --seed "$seed"
          --time 10 --path-out "$work/path")
    [ "$checker" = eodm ] && args+=(--motion "$motion")
    [ "$resolution" != - ] && args+=(--resolution "$resolution")
    rm -f "$work/path"
    out=$(build/examples/ompl_planner/ompl_planner "${args[@]}" 2>&1 || true)
    t=$(sed -n 's/^planning \([0-9.e-]*\) s;.*/\1/p' <<< "$out")
    [ -n "$t" ] && times+=("$t")
    [ -s "$work/path" ] || continue
    solved=$((solved + 1))
    # Consecutive states as segments swept by the robot's sphere.
    awk 'NR > 1 {print px, py, pz, $1, $2, $3, 0.1} {px = $1; py = $2; pz = $3}' "$work/path" > "$work/segments"
    if build/compiler/eodmc query "$map" --segments "$work/segments" --metric euclidean 2> /dev/null |
        grep -q ',collision,'; then
      colliding=$((colliding + 1))
    fi
  done
  median=$(printf '%s\n' "${times[@]}" | sort -g | awk '{v[NR] = $1} END {print v[int((NR + 1) / 2)]}')
  what="$checker, $motion motions"
  [ "$resolution" != - ] && what="$what every $resolution m"
  echo "| $what | $seeds seeds | $solved | $median | $colliding |"
done
