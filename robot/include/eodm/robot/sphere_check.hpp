// A posed robot's Euclidean spheres against an eodm::Map, whose metric is L1.
//
// The rule. For a vector v in 3D, |v|_2 <= |v|_1 <= sqrt(3) |v|_2 (Cauchy-Schwarz). So the L1
// ball of radius r lies inside the Euclidean ball of radius r, which lies inside the L1 ball of
// radius sqrt(3) r. With d the exact L1 distance from a sphere's centre to the nearest obstacle
// (Map::distance):
//   d <= r            Collision: an obstacle point at L1 distance d, hence at Euclidean
//                     distance <= d <= r, touches the sphere (contact counts, as in the runtime);
//   d >  sqrt(3) r    Free: every obstacle point is at Euclidean distance >= d / sqrt(3) > r;
//   in between        Near: the L1 distance cannot tell; the sphere may or may not touch;
//   centre outside    Outside the map's world box (d is NaN): not free, as for Map::collides.
// A pose collides when any sphere is not Free. That is conservative: a sphere that truly touches
// an obstacle has d <= sqrt(3) r, so it is never Free and a collision is never missed; the price
// is that Near spheres count as collisions although some are not.
//
// The map's world units are the pose's (RobotPlacement::unitsPerMetre). The map must be 3D:
// the functions taking a map throw std::invalid_argument otherwise. Apart from that they are
// allocation-free and, like the map's queries, thread-safe.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "eodm/eodm.hpp"
#include "eodm/robot/robot_pose.hpp"

namespace eodm::robot {

enum class SphereStatus : uint8_t { Free, Near, Collision, Outside };

// "free", "near", "collision", "outside".
const char* toString(SphereStatus s);

// sqrt(3) rounded up, and one double further: then kL1PerEuclidean * r, rounded to the nearest
// double, is still >= sqrt(3) * r, so a sphere found Free is Free in exact arithmetic too.
constexpr double kL1PerEuclidean = 0x1.bb67ae8584cacp+0;  // 1.7320508075688776

// The rule above, from the exact L1 distance d of the centre (NaN outside the map).
inline SphereStatus classify(double l1Distance, double radius) {
  if (std::isnan(l1Distance)) return SphereStatus::Outside;
  if (l1Distance <= radius) return SphereStatus::Collision;
  if (l1Distance <= kL1PerEuclidean * radius) return SphereStatus::Near;
  return SphereStatus::Free;
}

struct SphereCheck {
  double distance = 0;  // Map::distance of the centre: exact L1, map units; NaN outside, +inf
                        // when the map has no obstacle
  SphereStatus status = SphereStatus::Outside;
};

// One sphere: its centre's exact distance and its class.
SphereCheck checkSphere(const Map& map, const double* centre, double radius);

// Every sphere of the pose: out[i] for sphere i (out holds pose.size() entries). Returns how
// many are not Free.
size_t checkSpheres(const Map& map, const RobotPose& pose, SphereCheck* out);

// Whether any sphere is not Free, stopping at the first one that is not: each sphere is one
// Map::collides(centre, kL1PerEuclidean * r), the runtime's cheapest exact test, which does not
// compute the distance when a bound settles it. The call a planner's validity checker makes.
bool collides(const Map& map, const RobotPose& pose);

// How many spheres are not Free, by the same test as collides() on every sphere (no stopping).
size_t countNotFree(const Map& map, const RobotPose& pose);

}  // namespace eodm::robot
