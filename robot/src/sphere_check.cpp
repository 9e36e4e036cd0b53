// The exact Euclidean test and the sqrt(3) rule of sphere_check.hpp, through the runtime's exact
// queries.
#include "eodm/robot/sphere_check.hpp"

#include <stdexcept>

namespace eodm::robot {

namespace {

void requireThreeDimensions(const Map& map) {
  if (map.dimension() != 3) throw std::invalid_argument("eodm::robot: robot spheres need a 3D map");
}

SphereCheck checkOne(const Map& map, const double* centre, double radius, SphereRule rule) {
  SphereCheck c;
  if (rule == SphereRule::Conservative) {
    c.distance = map.distance(centre);
    c.status = classify(c.distance, radius);
    return c;
  }
  c.distance = map.distance(centre, Metric::Euclidean);
  c.status = std::isnan(c.distance)      ? SphereStatus::Outside
             : c.distance <= radius ? SphereStatus::Collision
                                    : SphereStatus::Free;
  return c;
}

// Map::collides(p, R) is R >= distance(p), and true outside the map: with the conservative rule
// not Free exactly when classify() says Near, Collision or Outside.
bool sphereNotFree(const Map& map, const Eigen::Vector3d& centre, double radius, SphereRule rule) {
  if (rule == SphereRule::Conservative) return map.collides(centre.data(), kL1PerEuclidean * radius);
  return map.collides(centre.data(), radius, Metric::Euclidean);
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

SphereCheck checkSphere(const Map& map, const double* centre, double radius, SphereRule rule) {
  requireThreeDimensions(map);
  return checkOne(map, centre, radius, rule);
}

size_t checkSpheres(const Map& map, const RobotPose& pose, SphereCheck* out, SphereRule rule) {
  requireThreeDimensions(map);
  size_t notFree = 0;
  for (size_t i = 0; i < pose.size(); ++i) {
    out[i] = checkOne(map, pose.centres[i].data(), pose.radii[i], rule);
    notFree += out[i].status != SphereStatus::Free;
  }
  return notFree;
}

bool collides(const Map& map, const RobotPose& pose, SphereRule rule) {
  requireThreeDimensions(map);
  for (size_t i = 0; i < pose.size(); ++i)
    if (sphereNotFree(map, pose.centres[i], pose.radii[i], rule)) return true;
  return false;
}

size_t countNotFree(const Map& map, const RobotPose& pose, SphereRule rule) {
  requireThreeDimensions(map);
  size_t notFree = 0;
  for (size_t i = 0; i < pose.size(); ++i) notFree += sphereNotFree(map, pose.centres[i], pose.radii[i], rule);
  return notFree;
}

}  // namespace eodm::robot
