// The exact Euclidean test and the sqrt(3) rule of sphere_check.hpp, through the runtime's exact
// queries.
#include "eodm/robot/sphere_check.hpp"

#include <algorithm>
#include <stdexcept>

namespace eodm::robot {

namespace {

// A Map or an Atlas: both answer distance() exactly.
template <class Source>
void requireThreeDimensions(const Source& map) {
  if (map.dimension() != 3) throw std::invalid_argument("eodm::robot: robot spheres need a 3D map");
}

template <class Source>
SphereCheck checkOne(const Source& map, const double* centre, double radius, SphereRule rule) {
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

// The spheres [first, last) of one body are free if their centres are in the map's extent
// [lo, hi] and one ball around them all is free: a single check settles the body far from
// obstacles. Otherwise each is asked. Returns how many are not free, stopping at the first when
// `stop`.
size_t notFreeInRun(const Map& map, const double* lo, const double* hi, const RobotPose& pose, size_t first, size_t last,
                    SphereRule rule, bool stop) {
  bool inside = last - first > 1;
  for (size_t i = first; i < last && inside; ++i)
    for (int a = 0; a < 3; ++a) inside &= pose.centres[i][a] >= lo[a] && pose.centres[i][a] <= hi[a];
  if (inside) {
    Eigen::Vector3d centre(0, 0, 0);
    for (size_t i = first; i < last; ++i) centre += pose.centres[i];
    centre /= static_cast<double>(last - first);
    double radius = 0;
    for (size_t i = first; i < last; ++i) radius = std::max(radius, (pose.centres[i] - centre).norm() + pose.radii[i]);
    if (!sphereNotFree(map, centre, radius, rule)) return 0;
  }
  size_t notFree = 0;
  for (size_t i = first; i < last && !(stop && notFree); ++i) notFree += sphereNotFree(map, pose.centres[i], pose.radii[i], rule);
  return notFree;
}

// Runs of spheres of one body (all of them one by one for a pose without bodies).
template <class Visit>
bool forEachRun(const RobotPose& pose, Visit&& visit) {
  const size_t n = pose.size();
  for (size_t first = 0; first < n;) {
    size_t last = first + 1;
    if (pose.bodies.size() == n)
      while (last < n && pose.bodies[last] == pose.bodies[first]) ++last;
    if (visit(first, last)) return true;
    first = last;
  }
  return false;
}

template <class Source>
size_t checkAll(const Source& map, const RobotPose& pose, SphereCheck* out, SphereRule rule) {
  requireThreeDimensions(map);
  size_t notFree = 0;
  for (size_t i = 0; i < pose.size(); ++i) {
    out[i] = checkOne(map, pose.centres[i].data(), pose.radii[i], rule);
    notFree += out[i].status != SphereStatus::Free;
  }
  return notFree;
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
  return checkAll(map, pose, out, rule);
}

SphereCheck checkSphere(const Atlas& atlas, const double* centre, double radius, SphereRule rule) {
  requireThreeDimensions(atlas);
  return checkOne(atlas, centre, radius, rule);
}

size_t checkSpheres(const Atlas& atlas, const RobotPose& pose, SphereCheck* out, SphereRule rule) {
  return checkAll(atlas, pose, out, rule);
}

bool collides(const Map& map, const RobotPose& pose, SphereRule rule) {
  requireThreeDimensions(map);
  double lo[3], hi[3];
  map.extent(lo, hi);
  return forEachRun(pose, [&](size_t first, size_t last) {
    return notFreeInRun(map, lo, hi, pose, first, last, rule, true) > 0;
  });
}

size_t countNotFree(const Map& map, const RobotPose& pose, SphereRule rule) {
  requireThreeDimensions(map);
  double lo[3], hi[3];
  map.extent(lo, hi);
  size_t notFree = 0;
  forEachRun(pose, [&](size_t first, size_t last) {
    notFree += notFreeInRun(map, lo, hi, pose, first, last, rule, false);
    return false;
  });
  return notFree;
}

}  // namespace eodm::robot
