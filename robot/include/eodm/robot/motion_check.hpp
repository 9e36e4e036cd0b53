// A certified check of a robot's straight joint-space motion q0 -> q1 against an eodm::Map: it
// never misses a contact of any sphere anywhere along the motion (docs/robot.md, "Motions").
//
//   eodm::robot::MotionScratch scratch;                 // keep it: checking again never allocates
//   const eodm::robot::MotionCheck m = eodm::robot::checkMotion(map, panda, placement, q0, q1, scratch);
//   if (m.status != eodm::Status::Free) ...             // m.t: where, in [0, 1]
//
// Conservative advancement (Schwarzer, Saha and Latombe, T-RO 2005) with steps proven by balls:
// each sphere's centre moves at most speed_i per unit of t (RobotModel::sphereSpeeds, from the
// kinematics), so over a step [t, t + h] it stays within speed_i h / 2 of the midpoint of its
// two ends; its velocity changes at most at change_i (RobotModel::sphereSpeeds), so it also
// stays within pathReach of that midpoint, about half the distance between the two ends. The
// step is free if, for every sphere, the ball of radius r_i + tolerance + the smaller around
// that midpoint is free and the centre cannot leave the extent. Each rigid body is proven first
// by one ball that holds all its spheres (BodyBalls): by a free ball the body already knows (no
// query), else from the map's lower bound or its exact Euclidean distance there. Only a body
// near obstacles or the extent's faces is proven sphere by sphere, the same way. A step that
// passes is followed by a longer one; one that fails is cut to the clearance of the spheres that
// failed, over their speed near that pose (RobotModel::sphereTravelNear). A clearance within
// `tolerance` (map units) of an obstacle counts as touching, and of the extent's faces as
// leaving the map, so no step but the last is shorter than about tolerance / max_i speed_i: at
// most 2 (max_i speed_i / min(tolerance, 0.3 m) + 2) + 1 poses, whatever the motion
// (docs/robot.md, "Motions").
#pragma once

#include <cstddef>
#include <vector>

#include "eodm/eodm.hpp"
#include "eodm/robot/robot_model.hpp"
#include "eodm/robot/robot_pose.hpp"

namespace eodm::robot {

struct MotionCheck {
  // Collision: a sphere touches (or comes within the tolerance) at t. Outside: the motion is
  // free and in the map up to t, and a sphere's centre leaves the map after it (or comes within
  // the tolerance of its faces at t); t = 0 when the start pose has a centre outside. Free:
  // neither anywhere on [0, 1]. Either way the motion is valid on [0, t).
  Status status = Status::Outside;
  double t = 0.0;
  size_t steps = 0;          // poses checked
  size_t distanceCalls = 0;  // Map::distance calls, L1 and Euclidean (beside one check per sphere and pose)
};

// Per rigid body: one ball, fixed in the body's frame, holding every sphere of it, so that one
// check proves all of them far from obstacles (docs/robot.md, "Motions").
struct BodyBalls {
  std::vector<Eigen::Vector3d> local;     // its centre in the body's frame, map units
  std::vector<double> radii, speeds;      // its radius; how fast its centre moves at most
  std::vector<double> changes;            // and how fast its velocity changes at most
  std::vector<double> inner;              // how far inside it every sphere's centre lies
  std::vector<Eigen::Vector3d> at, next;  // its centre at the step's start and end
  std::vector<Eigen::Vector3d> ballCentres;  // a ball the body knows is free
  std::vector<double> ballRadii, freeUntil;  // and until when it holds the body
  // Whether the body's spheres are placed in the pose at the step's start and end: only bodies
  // that their ball does not prove need them (RobotModel::place).
  std::vector<uint32_t> placedAt, placedNext;  // not a char type, which would alias every pointer
};

// What checkMotion() keeps between calls, sized on first use.
struct MotionScratch {
  RobotPose pose, next;  // at the start and the end of the step tried
  std::vector<double> q, speeds, changes;  // each sphere's RobotModel::sphereSpeeds
  std::vector<Eigen::Vector3d> mids;          // each sphere's path's midpoint over the step
  std::vector<double> reaches, midDistances;  // the ball there that holds it, and its distance
  std::vector<Eigen::Vector3d> ballCentres;   // a ball each sphere knows is free
  std::vector<double> ballRadii, freeUntil;  // and until when it holds the sphere
  BodyBalls bodies;
  std::vector<size_t> failed, byBody, bodyStart;
};

// How far from the midpoint of its two ends a point strays over a step of length h whose ends
// are `chord` apart, when its velocity changes at most at rate `change` (for a sphere's centre,
// RobotModel::sphereSpeeds): at most chord / 2 where chord >= change h^2 / 2, else
// change h^2 / 8 + chord^2 / (2 change h^2) (docs/robot.md, "Motions").
double pathReach(double chord, double change, double h);

// Throws std::invalid_argument unless the map is 3D, q0 and q1 are finite (dof() values each)
// and the tolerance is positive and finite. Default tolerance: 1e-4 m (0.1 mm) in map units.
MotionCheck checkMotion(const Map& map, const RobotModel& model, const RobotPlacement& placement, const double* q0,
                        const double* q1, MotionScratch& scratch, double tolerance = -1.0);

// The same for vectors, which must have dof() values (std::invalid_argument otherwise).
MotionCheck checkMotion(const Map& map, const RobotModel& model, const RobotPlacement& placement,
                        const std::vector<double>& q0, const std::vector<double>& q1, double tolerance = -1.0);

}  // namespace eodm::robot
