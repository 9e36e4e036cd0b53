// The certified motion check of motion_check.hpp: conservative advancement over a straight
// joint-space motion.
#include "eodm/robot/motion_check.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "eodm/robot/sphere_check.hpp"

namespace eodm::robot {

MotionCheck checkMotion(const Map& map, const RobotModel& model, const RobotPlacement& placement, const double* q0,
                        const double* q1, MotionScratch& scratch, double tolerance) {
  if (map.dimension() != 3) throw std::invalid_argument("checkMotion: the map is 2D; a robot needs a 3D map");
  if (tolerance < 0) tolerance = 1e-4 * placement.unitsPerMetre;
  if (!(tolerance > 0) || !std::isfinite(tolerance))
    throw std::invalid_argument("checkMotion: the tolerance must be positive and finite");
  const size_t dof = model.dof(), n = model.sphereCount();
  for (size_t j = 0; j < dof; ++j)
    if (!std::isfinite(q0[j]) || !std::isfinite(q1[j]))
      throw std::invalid_argument("checkMotion: joint " + std::to_string(j) + " is not finite");
  scratch.q.resize(dof);
  scratch.speeds.resize(n);
  scratch.grown.resize(n);
  model.sphereSpeeds(q0, q1, placement, scratch.speeds.data());
  // Each sphere is known free on [0, freeUntil[i]]: the motion is free up to the least of them.
  // A pose is taken there, and only the spheres whose interval ends by then, or soon after, are
  // asked again: a sphere far from obstacles is not checked at every pose (conservative
  // advancement per sphere, Schwarzer, Saha and Latombe, T-RO 2005).
  scratch.freeUntil.assign(n, 0.0);
  scratch.attempt.assign(n, 1.0);
  MotionCheck out;
  double t = 0, previous = 0;
  for (;;) {
    for (size_t j = 0; j < dof; ++j) scratch.q[j] = q0[j] + t * (q1[j] - q0[j]);
    model.pose(scratch.q.data(), placement, scratch.pose);
    ++out.steps;
    // The spheres due: their interval ends within twice the last advance (at the start, all),
    // so that the next poses are not taken for one sphere each.
    const double horizon = t + 2 * (t - previous);
    scratch.due.clear();
    for (size_t i = 0; i < n; ++i) {
      if (scratch.freeUntil[i] > horizon && scratch.freeUntil[i] > t) continue;
      scratch.due.push_back(i);
      // The step tried: the rest of the motion at first, then twice the sphere's last one. A
      // sphere whose ball grown by its travel over it a Euclidean check proves free is free for
      // that step; the others' Euclidean distances say for how long.
      const double tried = std::min(scratch.attempt[i], 1.0 - t);
      scratch.grown[i] = scratch.pose.radii[i] + scratch.speeds[i] * tried + tolerance;
    }
    for (const size_t i : scratch.due) {
      const double* centre = scratch.pose.centres[i].data();
      const double r = scratch.pose.radii[i];
      const double tried = std::min(scratch.attempt[i], 1.0 - t);
      const Status status = map.check(centre, scratch.grown[i], Metric::Euclidean);
      if (status == Status::Outside) return out.status = Status::Outside, out.t = t, out;
      double step = tried;  // d_L2 > r + travel + tolerance: free for the step tried
      if (status != Status::Free) {
        ++out.distanceCalls;
        const double clearance = map.distance(centre, Metric::Euclidean) - r;
        if (clearance <= tolerance) return out.status = Status::Collision, out.t = t, out;
        if (scratch.speeds[i] > 0) step = std::min(step, clearance / scratch.speeds[i]);
      }
      if (scratch.speeds[i] <= 0) step = 1.0;  // a sphere that does not move stays free
      scratch.freeUntil[i] = std::min(1.0, t + step);
      scratch.attempt[i] = 2 * step;
    }
    if (t >= 1.0) break;
    // Every sphere asked here has a clearance above the tolerance, so its interval grows by at
    // least tolerance / its speed: the poses are bounded as before (motion_check.hpp).
    const double next = *std::min_element(scratch.freeUntil.begin(), scratch.freeUntil.end());
    previous = t;
    t = next;
  }
  out.status = Status::Free;
  out.t = std::numeric_limits<double>::quiet_NaN();
  return out;
}

MotionCheck checkMotion(const Map& map, const RobotModel& model, const RobotPlacement& placement,
                        const std::vector<double>& q0, const std::vector<double>& q1, double tolerance) {
  if (q0.size() != model.dof() || q1.size() != model.dof())
    throw std::invalid_argument("checkMotion: robot '" + model.name() + "' has " + std::to_string(model.dof()) +
                                " joints, got " + std::to_string(q0.size()) + " and " + std::to_string(q1.size()) +
                                " joint values");
  MotionScratch scratch;
  return checkMotion(map, model, placement, q0.data(), q1.data(), scratch, tolerance);
}

}  // namespace eodm::robot
