// The sqrt(3) rule of sphere_check.hpp, applied through the runtime's exact queries.
#include "eodm/robot/sphere_check.hpp"

#include <stdexcept>

namespace eodm::robot {

namespace {

void requireThreeDimensions(const Map& map) {
  if (map.dimension() != 3) throw std::invalid_argument("eodm::robot: robot spheres need a 3D map");
}

SphereCheck checkOne(const Map& map, const double* centre, double radius) {
  SphereCheck c;
  c.distance = map.distance(centre);
  c.status = classify(c.distance, radius);
  return c;
}

// Map::collides(p, R) is R >= distance(p), and true outside the map: not Free exactly when
// classify() says Near, Collision or Outside.
bool sphereNotFree(const Map& map, const Eigen::Vector3d& centre, double radius) {
  return map.collides(centre.data(), kL1PerEuclidean * radius);
}

}  // namespace

const char* toString(SphereStatus s) {
  switch (s) {
    case SphereStatus::Free: return "free";
    case SphereStatus::Near: return "near";
    case SphereStatus::Collision: return "collision";
    case SphereStatus::Outside: return "outside";
  }
  return "?";
}

SphereCheck checkSphere(const Map& map, const double* centre, double radius) {
  requireThreeDimensions(map);
  return checkOne(map, centre, radius);
}

size_t checkSpheres(const Map& map, const RobotPose& pose, SphereCheck* out) {
  requireThreeDimensions(map);
  size_t notFree = 0;
  for (size_t i = 0; i < pose.size(); ++i) {
    out[i] = checkOne(map, pose.centres[i].data(), pose.radii[i]);
    notFree += out[i].status != SphereStatus::Free;
  }
  return notFree;
}

bool collides(const Map& map, const RobotPose& pose) {
  requireThreeDimensions(map);
  for (size_t i = 0; i < pose.size(); ++i)
    if (sphereNotFree(map, pose.centres[i], pose.radii[i])) return true;
  return false;
}

size_t countNotFree(const Map& map, const RobotPose& pose) {
  requireThreeDimensions(map);
  size_t notFree = 0;
  for (size_t i = 0; i < pose.size(); ++i) notFree += sphereNotFree(map, pose.centres[i], pose.radii[i]);
  return notFree;
}

}  // namespace eodm::robot
