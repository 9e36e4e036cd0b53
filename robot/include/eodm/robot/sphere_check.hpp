// A posed robot's Euclidean spheres against an eodm::Map.
//
// By default each sphere is checked exactly (SphereRule::Exact): Map::check in the Euclidean
// metric (docs/math.md §8), Free or Collision, contact a collision. The conservative rule below
// (SphereRule::Conservative) uses the L1 distance alone; it is never wrong about Free, but calls
// spheres Near that may be free, and planners pay for that in paths they do not find.
//
// The conservative rule. For a vector v in 3D, |v|_2 <= |v|_1 <= sqrt(3) |v|_2 (Cauchy-Schwarz). So the L1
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
// collides() and countNotFree() ask first, for each run of spheres of one rigid body whose centres
// lie in the map's extent, one ball around them all, by the same rule: if it is Free, so is every
// sphere in it (the rule's test holds for a ball inside a free one), and one check settles the
// body far from obstacles. Their answers are those of the spheres one by one.
//
// The map's world units are the pose's (RobotPlacement::unitsPerMetre). The map must be 3D:
// the functions taking a map throw std::invalid_argument otherwise. Apart from that they are
// allocation-free and, like the map's queries, thread-safe.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "eodm/atlas.hpp"
#include "eodm/eodm.hpp"
#include "eodm/robot/robot_pose.hpp"

namespace eodm::robot {

enum class SphereStatus : uint8_t { Free, Near, Collision, Outside };

enum class SphereRule : uint8_t {
  Exact,         // Euclidean, exact: Free, Collision or Outside
  Conservative,  // the sqrt(3) rule on the L1 distance: Free, Near, Collision or Outside
};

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
  double distance = 0;  // the centre's exact distance, map units: Euclidean with the exact rule,
                        // L1 with the conservative one; NaN outside, +inf without obstacles
  SphereStatus status = SphereStatus::Outside;
};

// One sphere: its centre's exact distance and its class.
SphereCheck checkSphere(const Map& map, const double* centre, double radius, SphereRule rule = SphereRule::Exact);

// Every sphere of the pose: out[i] for sphere i (out holds pose.size() entries). Returns how
// many are not Free.
size_t checkSpheres(const Map& map, const RobotPose& pose, SphereCheck* out, SphereRule rule = SphereRule::Exact);

// The same against an atlas (docs/atlas.md), whose distances are the single map's: what the
// viewer's arm asks of an atlas (web/src/eodm_wasm.cpp). Throws std::invalid_argument unless 3D.
SphereCheck checkSphere(const Atlas& atlas, const double* centre, double radius, SphereRule rule = SphereRule::Exact);
size_t checkSpheres(const Atlas& atlas, const RobotPose& pose, SphereCheck* out, SphereRule rule = SphereRule::Exact);

// Whether any sphere is not Free, stopping at the first one that is not: each sphere is one
// Map::collides(centre, r, Euclidean) (conservative: Map::collides(centre, kL1PerEuclidean * r)),
// the runtime's cheapest exact test, which does not compute the distance when a bound settles
// it. The call a planner's validity checker makes.
bool collides(const Map& map, const RobotPose& pose, SphereRule rule = SphereRule::Exact);

// How many spheres are not Free, by the same test as collides() on every sphere (no stopping).
size_t countNotFree(const Map& map, const RobotPose& pose, SphereRule rule = SphereRule::Exact);

}  // namespace eodm::robot
