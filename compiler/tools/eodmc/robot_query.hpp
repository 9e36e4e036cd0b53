// eodmc query --robot: a robot's collision spheres at one configuration, checked against the map
// exactly in the Euclidean metric, or with --conservative by eodm::robot's sqrt(3) rule
// (docs/robot.md), as CSV.
//
// robot_query.cpp is compiled only when eodm::robot is built (urdfdom and Eigen found); then
// EODMC_WITH_ROBOT is defined and query_command.cpp calls runRobotQuery.
#pragma once

#include <string>

#include "eodm/atlas.hpp"
#include "eodm/eodm.hpp"

namespace eodmc::cli {

struct RobotQueryArgs {
  std::string urdf;                 // --robot
  std::string joints;               // --joints q1,...,qn: radians (metres for prismatic joints)
  std::string base;                 // --base x,y,z[,roll,pitch,yaw]: map units, radians
  std::string unitsPerMetre = "1";  // --units-per-metre
  bool conservative = false;        // --conservative: the sqrt(3) rule on L1 distances
};

// Loads the URDF and checks every argument before writing anything; then writes one row per
// sphere to `out` ("-" for stdout) and the summary to stderr. With firstHit, stops after the
// first sphere that is not free. Returns the exit status; throws on any error.
int runRobotQuery(const eodm::Map& map, const std::string& mapName, const RobotQueryArgs& args,
                  const std::string& out, bool firstHit);
// The same against an atlas directory, whose answers are the single map's (docs/atlas.md).
int runRobotQuery(const eodm::Atlas& atlas, const std::string& atlasName, const RobotQueryArgs& args,
                  const std::string& out, bool firstHit);

}  // namespace eodmc::cli
