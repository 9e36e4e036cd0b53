#!/usr/bin/env bash
# The planner example's test: plans through the bundled rooms-64 map and through a real scan
# (fr_078_tidyup.bt of SHARED_DIR when present, else the bundled geb079.bt), with the EODM
# checker (and the FCL one when built), and checks every returned path with ompl_path_oracle's
# brute force; then plans again through atlases of both maps (small tiles, so that the paths cross
# many, with and without a halo) and checks that each gives the single map's path byte for byte:
# an atlas answers as its map, so RRT-Connect with the same seed makes the same plan. With ARM_PLANNER (built with eodm::robot), also plans for the bundled spherized
# Panda mounted in the scan, and checks every sphere of every state of the path against the
# obstacles.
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

same_plan_through_atlas() {  # same_plan_through_atlas NAME SOURCE ATLAS_ARGS PLAN_NAME RADIUS [planner args...]
  local name=$1 source=$2 atlas_args=$3 of=$4 radius=$5
  shift 5
  # shellcheck disable=SC2086  # the atlas options are words
  "$eodmc" atlas build "$source" -o "$work/$name.atlas" $atlas_args -q
  plan "$name" "$source" "$work/$name.atlas" "$radius" eodm euclidean "$@"
  cmp "$work/$of.path" "$work/$name.path" || { echo "$name: the atlas's plan is not its single map's ($of)"; exit 1; }
  echo "$name: the same path as $of"
}
same_plan_through_atlas rooms-atlas-halo "$src/maps/rooms-64.lin" "--tile-size 16 --halo 2" rooms-rrtconnect 1 "${rooms[@]}"
same_plan_through_atlas rooms-atlas-nohalo "$src/maps/rooms-64.lin" "--tile-size 8 --halo 0" rooms-discrete 1 "${rooms[@]}" --motion discrete

# A real scan: fr_078_tidyup.bt of the shared maps when they are there (run.sh's problem: across
# the scanned room between 0.3 m and 2 m, where the furniture is), else the bundled corridor
# geb079.bt (its length between 0.3 m and 2 m).
tidyup=$shared/maps/octomap/fr_078_tidyup.bt
if [ -f "$tidyup" ]; then
  scan=$tidyup bounds=-10.5,-8.3,0.3,2.2,4.6,2.0 base=-5,1,1.0
else
  echo "$tidyup is absent (the shared maps): planning through the bundled scan geb079.bt instead"
  scan=$src/maps/samples/geb079.bt bounds=-8,-7.5,0.3,31,7.5,2.0 base=28.5,5.9,1.2
fi
"$eodmc" build "$scan" -o "$work/scan.eodm" > /dev/null
real=(--octomap "$scan" --bounds="$bounds")
plan scan-eodm "$scan" "$work/scan.eodm" 0.1 eodm euclidean "${real[@]}"
same_plan_through_atlas scan-atlas "$scan" "--tile-size 2.56 --halo 0.4 --jobs 2" scan-eodm 0.1 "${real[@]}"
if [ "$fcl" = 1 ]; then
  plan scan-fcl "$scan" "$work/scan.eodm" 0.1 fcl euclidean "${real[@]}"
fi

panda=$src/maps/samples/vamp_panda_spherized.urdf  # bundled
if [ -n "$arm" ]; then
  for checker in eodm $([ "$fcl" = 1 ] && echo fcl); do
    "$arm" "$work/scan.eodm" "$panda" --base="$base" --octomap "$scan" --checker $checker --seed 1 \
      --path-out "$work/arm-$checker.path" > "$work/arm-$checker.log"
    tail -1 "$work/arm-$checker.log"
    "$oracle" "$scan" "$work/arm-$checker.path" --arm "$panda" "$base" 1
  done
fi
