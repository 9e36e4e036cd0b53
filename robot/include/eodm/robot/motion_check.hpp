// A certified check of a robot's straight joint-space motion q0 -> q1 against an eodm::Map: it
// never misses a contact of any sphere anywhere along the motion (docs/robot.md, "Motions").
//
//   eodm::robot::MotionScratch scratch;                 // keep it: checking again never allocates
//   const eodm::robot::MotionCheck m = eodm::robot::checkMotion(map, panda, placement, q0, q1, scratch);
//   if (m.status != eodm::Status::Free) ...             // m.t: where, in [0, 1]
//
// Conservative advancement per sphere (Schwarzer, Saha and Latombe, T-RO 2005): each sphere's
// centre moves at most speed_i per unit of t (RobotModel::sphereSpeeds, from the kinematics), so
// from a pose where sphere i has clearance c_i (its centre's Euclidean distance minus its
// radius) it is free for a step of c_i / speed_i. A sphere whose ball grown by its travel over
// the step tried one Euclidean check proves free is free for that step. Each sphere keeps the
// interval it is known free on; a pose is taken where the first one ends, and only the spheres
// due there are asked again. A sphere within `tolerance` of an obstacle (map units) counts as
// touching it, so every time a sphere is asked its interval grows by at least
// tolerance / speed_i: at most n (max_i speed_i / tolerance + 1) + 1 poses, whatever the motion.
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
  RobotPose pose;
  std::vector<double> q, speeds, grown, freeUntil, attempt;
  std::vector<size_t> due;
};

// Throws std::invalid_argument unless the map is 3D, q0 and q1 are finite (dof() values each)
// and the tolerance is positive and finite. Default tolerance: 1e-4 m (0.1 mm) in map units.
MotionCheck checkMotion(const Map& map, const RobotModel& model, const RobotPlacement& placement, const double* q0,
                        const double* q1, MotionScratch& scratch, double tolerance = -1.0);

// The same for vectors, which must have dof() values (std::invalid_argument otherwise).
MotionCheck checkMotion(const Map& map, const RobotModel& model, const RobotPlacement& placement,
                        const std::vector<double>& q0, const std::vector<double>& q1, double tolerance = -1.0);

}  // namespace eodm::robot
