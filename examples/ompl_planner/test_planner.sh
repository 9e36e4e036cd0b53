#!/usr/bin/env bash
# The planner example's test: plans through the bundled rooms-64 map and, when ../shared is
# present, through fr_078_tidyup.bt, with the EODM checker (and the FCL one when built), and
# checks every returned path with ompl_path_oracle's brute force.
# With ARM_PLANNER (built with eodm::robot), also plans for the spherized Panda mounted in the
# scan, and checks every sphere of every state of the path against the obstacles.
#   test_planner.sh EODMC PLANNER ORACLE SOURCE_DIR SHARED_DIR WORK_DIR HAVE_FCL [ARM_PLANNER]
set -euo pipefail
eodmc=$1 planner=$2 oracle=$3 src=$4 shared=$5 work=$6 fcl=$7 arm=${8:-}
rm -rf "$work" && mkdir -p "$work"

plan() {  # plan NAME SOURCE EODM RADIUS CHECKER METRIC [planner args...]
  local name=$1 source=$2 map=$3 radius=$4 checker=$5 metric=$6
  shift 6
  "$planner" "$map" --checker "$checker" --radius "$radius" --seed 1 --path-out "$work/$name.path" "$@" \
    > "$work/$name.log"
  tail -1 "$work/$name.log"
  "$oracle" "$source" "$work/$name.path" "$radius" "$metric"
}

"$eodmc" build "$src/maps/rooms-64.lin" -o "$work/rooms-64.eodm" > /dev/null
# From the south-west room to the north-east one below the wall tops: through two doors.
rooms=(--bounds=0,0,2,64,64,22 --start 10,30,6 --goal 45,52,6)
plan rooms-rrtconnect "$src/maps/rooms-64.lin" "$work/rooms-64.eodm" 1 eodm euclidean "${rooms[@]}"
plan rooms-discrete "$src/maps/rooms-64.lin" "$work/rooms-64.eodm" 1 eodm euclidean "${rooms[@]}" --motion discrete
plan rooms-prm "$src/maps/rooms-64.lin" "$work/rooms-64.eodm" 1 eodm euclidean "${rooms[@]}" --planner prm --time 2

tidyup=$shared/maps/octomap/fr_078_tidyup.bt
if [ ! -f "$tidyup" ]; then
  echo "SKIP: $tidyup is absent; planned on the bundled map only"
  exit 0
fi
"$eodmc" build "$tidyup" -o "$work/tidyup.eodm" > /dev/null
# Across the scanned room between 0.3 m and 2 m, where the furniture is (run.sh's problem).
tidy=(--octomap "$tidyup" --bounds=-10.5,-8.3,0.3,2.2,4.6,2.0)
plan tidyup-eodm "$tidyup" "$work/tidyup.eodm" 0.1 eodm euclidean "${tidy[@]}"
if [ "$fcl" = 1 ]; then
  plan tidyup-fcl "$tidyup" "$work/tidyup.eodm" 0.1 fcl euclidean "${tidy[@]}"
fi

panda=$shared/maps/robots/vamp_panda_spherized.urdf
if [ -n "$arm" ] && [ -f "$panda" ]; then
  for checker in eodm $([ "$fcl" = 1 ] && echo fcl); do
    "$arm" "$work/tidyup.eodm" "$panda" --base=-5,1,1.0 --octomap "$tidyup" --checker $checker --seed 1 \
      --path-out "$work/arm-$checker.path" > "$work/arm-$checker.log"
    tail -1 "$work/arm-$checker.log"
    "$oracle" "$tidyup" "$work/arm-$checker.path" --arm "$panda" -5,1,1.0 1
  done
fi
