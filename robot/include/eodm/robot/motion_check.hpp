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
// two ends. The step is free if, for every sphere, the ball of radius r_i + tolerance + speed_i h / 2 around
// that midpoint is: inside a free ball the sphere already knows (no query), or proven by one
// ball around all the spheres of its rigid body, or by its own, each from the map's lower bound
// or its exact Euclidean distance there. A step that passes is followed by a longer one; one
// that fails is cut to the clearance of the spheres that failed, over their speed near that
// pose (RobotModel::sphereSpeedNear). A clearance within `tolerance` of an obstacle (map units)
// counts as touching, so no step but the last is shorter than about tolerance / max_i speed_i:
// at most 2 (max_i speed_i / min(tolerance, 0.5 m) + 2) + 1 poses, whatever the motion
// (docs/robot.md, "Motions").
#pragma once

#include <cstddef>
#include <vector>

#include "eodm/eodm.hpp"
#include "eodm/robot/robot_model.hpp"
#include "eodm/robot/robot_pose.hpp"

namespace eodm::robot {

struct MotionCheck {
  // Collision: a sphere touches (or comes within the tolerance) at t; Outside: a sphere's
  // centre leaves the map at t; Free: neither anywhere on [0, 1].
  Status status = Status::Outside;
  double t = 0.0;
  size_t steps = 0;          // poses checked
  size_t distanceCalls = 0;  // Map::distance calls, L1 and Euclidean (beside one check per sphere and pose)
};

// What checkMotion() keeps between calls, sized on first use.
struct MotionScratch {
  RobotPose pose, next;  // at the start and the end of the step tried
  std::vector<double> q, speeds;
  std::vector<Eigen::Vector3d> mids;          // each sphere's path's midpoint over the step
  std::vector<double> reaches, midDistances;  // the ball there that holds it, and its distance
  std::vector<Eigen::Vector3d> ballCentres;   // a ball each sphere knows is free
  std::vector<double> ballRadii, freeUntil;  // and until when it holds the sphere
  std::vector<uint32_t> proven;  // not a char type, which would alias every vector's pointer
  std::vector<size_t> failed, byBody, bodyStart;
};

// Throws std::invalid_argument unless the map is 3D, q0 and q1 are finite (dof() values each)
// and the tolerance is positive and finite. Default tolerance: 1e-4 m (0.1 mm) in map units.
MotionCheck checkMotion(const Map& map, const RobotModel& model, const RobotPlacement& placement, const double* q0,
                        const double* q1, MotionScratch& scratch, double tolerance = -1.0);

// The same for vectors, which must have dof() values (std::invalid_argument otherwise).
MotionCheck checkMotion(const Map& map, const RobotModel& model, const RobotPlacement& placement,
                        const std::vector<double>& q0, const std::vector<double>& q1, double tolerance = -1.0);

}  // namespace eodm::robot
