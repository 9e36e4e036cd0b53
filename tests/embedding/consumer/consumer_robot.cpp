// The robot component from an installed package: consumer_robot MAP.eodm URDF X Y Z UNITS_PER_METRE
// poses the robot (all joints 0) with its base at (X, Y, Z) and prints each sphere's status.
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "eodm/robot/robot_model.hpp"
#include "eodm/robot/sphere_check.hpp"

int main(int argc, char** argv) {
  if (argc != 7) return 2;
  const eodm::Map map = eodm::Map::open(argv[1]);
  const auto robot = eodm::robot::RobotModel::load(argv[2]);
  eodm::robot::RobotPlacement place;
  place.base.translation() << std::atof(argv[3]), std::atof(argv[4]), std::atof(argv[5]);
  place.unitsPerMetre = std::atof(argv[6]);
  const std::vector<double> q(robot.dof(), 0.0);
  const eodm::robot::RobotPose pose = robot.pose(q, place);
  std::vector<eodm::robot::SphereCheck> checks(pose.size());
  eodm::robot::checkSpheres(map, pose, checks.data());
  for (const auto& c : checks) std::printf("%s %.17g\n", eodm::robot::toString(c.status), c.distance);
  return 0;
}
