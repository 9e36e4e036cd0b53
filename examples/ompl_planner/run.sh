#!/usr/bin/env bash
# The planner example from one command on a fresh Debian machine: installs and builds everything
# (scripts/setup.sh), compiles fr_078_tidyup.bt from ../shared (or the bundled rooms-64 map when
# ../shared is absent) and plans with RRTConnect for a sphere of radius 0.1 m across the room,
# with the same seed three ways: EODM with clearance-stepping motions, EODM with OMPL's discrete
# motion checking, and FCL's OcTree checker (as MoveIt) with the same discrete checking; then
# the spherized Panda mounted in the room, with eodm::robot and with FCL.
#   bash examples/ompl_planner/run.sh [seed]
set -euo pipefail
cd "$(dirname "$0")/../.."
seed=${1:-1}
bash scripts/setup.sh > /dev/null
cmake --build build --target ompl_planner ompl_arm_planner
planner=build/examples/ompl_planner/ompl_planner
tidyup=../shared/maps/octomap/fr_078_tidyup.bt
if [ -f "$tidyup" ]; then
  [ -f build/fr_078_tidyup.eodm ] || build/compiler/eodmc build "$tidyup" -o build/fr_078_tidyup.eodm
  args=(build/fr_078_tidyup.eodm --octomap "$tidyup" --radius 0.1 --bounds=-10.5,-8.3,0.3,2.2,4.6,2.0)
  checkers=("--checker eodm --motion clearance" "--checker eodm --motion discrete" "--checker fcl")
else
  echo "$tidyup is absent: planning through the bundled rooms-64 map instead (no FCL comparison)"
  build/compiler/eodmc build maps/rooms-64.lin -o build/rooms-64.eodm > /dev/null
  args=(build/rooms-64.eodm --radius 1 --bounds=0,0,2,64,64,22 --start 10,30,6 --goal 45,52,6)
  checkers=("--checker eodm --motion clearance" "--checker eodm --motion discrete")
fi
for c in "${checkers[@]}"; do
  # shellcheck disable=SC2086
  "$planner" "${args[@]}" $c --seed "$seed" 2>&1 | grep -v '^Reading binary octree'
  echo
done

# The spherized Panda mounted at (-5, 1, 1) m among the furniture, the same two ways.
panda=../shared/maps/robots/vamp_panda_spherized.urdf
if [ -f "$tidyup" ] && [ -f "$panda" ] && [ -x build/examples/ompl_planner/ompl_arm_planner ]; then
  for c in eodm fcl; do
    build/examples/ompl_planner/ompl_arm_planner build/fr_078_tidyup.eodm "$panda" --base=-5,1,1.0 \
      --octomap "$tidyup" --checker $c --seed "$seed" 2>&1 | grep -v '^Reading binary octree'
    echo
  done
fi
