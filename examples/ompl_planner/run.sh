#!/usr/bin/env bash
# The planner example from one command on a fresh Debian machine: installs and builds everything
# (scripts/setup.sh), compiles a real OctoMap scan and plans with RRTConnect for a sphere of
# radius 0.1 m across it, with the same seed three ways: EODM with clearance-stepping motions,
# EODM with OMPL's discrete motion checking, and FCL's OcTree checker (as MoveIt) with the same
# discrete checking; then the bundled spherized Panda (maps/samples/) mounted in the scan, with
# eodm::robot and with FCL. The scan is fr_078_tidyup.bt of the shared maps (../shared, beside
# the repository: docs/embedding.md's figures) when they are there, else the bundled sample
# maps/samples/geb079.bt, and the script says which.
#   bash examples/ompl_planner/run.sh [seed]
set -euo pipefail
cd "$(dirname "$0")/../.."
seed=${1:-1}
bash scripts/setup.sh > /dev/null
cmake --build build --target ompl_planner ompl_arm_planner
planner=build/examples/ompl_planner/ompl_planner
panda=maps/samples/vamp_panda_spherized.urdf
tidyup=${EODM_SHARED_DIR:-../shared}/maps/octomap/fr_078_tidyup.bt
if [ -f "$tidyup" ]; then
  scan=$tidyup map=build/fr_078_tidyup.eodm
  # The furnished part of the room, and the arm among the furniture.
  bounds=-10.5,-8.3,0.3,2.2,4.6,2.0 base=-5,1,1.0
else
  echo "$tidyup is absent (the shared maps): planning through the bundled scan maps/samples/geb079.bt instead"
  scan=maps/samples/geb079.bt map=build/geb079.eodm
  # The corridor between 0.3 m and 2 m, and the arm half a metre from its nearest obstacle.
  bounds=-8,-7.5,0.3,31,7.5,2.0 base=28.5,5.9,1.2
fi
[ -f "$map" ] || build/compiler/eodmc build "$scan" -o "$map" > /dev/null
for c in "--checker eodm --motion clearance" "--checker eodm --motion discrete" "--checker fcl"; do
  # shellcheck disable=SC2086
  "$planner" "$map" --octomap "$scan" --radius 0.1 --bounds="$bounds" $c --seed "$seed" 2>&1 | grep -v '^Reading binary octree'
  echo
done

if [ -x build/examples/ompl_planner/ompl_arm_planner ]; then
  for c in eodm fcl; do
    build/examples/ompl_planner/ompl_arm_planner "$map" "$panda" --base="$base" \
      --octomap "$scan" --checker $c --seed "$seed" 2>&1 | grep -v '^Reading binary octree'
    echo
  done
else
  echo "the arm is not planned: ompl_arm_planner is not built (eodm::robot needs liburdfdom-dev, libeigen3-dev)"
fi
