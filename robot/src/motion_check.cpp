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
  scratch.status.resize(n);
  model.sphereSpeeds(q0, q1, placement, scratch.speeds.data());
  MotionCheck out;
  double t = 0;
  // The step tried first at each pose: the rest of the motion at the start, then twice the last
  // step. A sphere whose ball grown by its travel over that step a cheap L1 check proves free
  // does not limit it; the others' distances do.
  double attempt = 1.0;
  for (;;) {
    for (size_t j = 0; j < dof; ++j) scratch.q[j] = q0[j] + t * (q1[j] - q0[j]);
    model.pose(scratch.q.data(), placement, scratch.pose);
    ++out.steps;
    const double tried = std::min(attempt, 1.0 - t);
    for (size_t i = 0; i < n; ++i)
      scratch.grown[i] = kL1PerEuclidean * (scratch.pose.radii[i] + scratch.speeds[i] * tried + tolerance);
    // Centres are contiguous doubles (Eigen::Vector3d has no padding): one batch, whose reads
    // overlap.
    static_assert(sizeof(Eigen::Vector3d) == 3 * sizeof(double));
    map.check(scratch.pose.centres[0].data(), scratch.grown.data(), n, scratch.status.data());
    double step = tried;
    for (size_t i = 0; i < n; ++i) {
      const double* centre = scratch.pose.centres[i].data();
      const double r = scratch.pose.radii[i];
      if (scratch.status[i] == Status::Outside) return out.status = Status::Outside, out.t = t, out;
      if (scratch.status[i] == Status::Free) continue;  // d_L2 >= d_L1 / sqrt(3) > r + travel + tolerance
      ++out.distanceCalls;
      double clearance = map.distance(centre) / kL1PerEuclidean - r;  // the Euclidean one is at least this
      if (clearance <= tolerance) {
        clearance = map.distance(centre, Metric::Euclidean) - r;
        ++out.distanceCalls;
        if (clearance <= tolerance) return out.status = Status::Collision, out.t = t, out;
      }
      if (scratch.speeds[i] > 0) step = std::min(step, clearance / scratch.speeds[i]);
    }
    if (t >= 1.0) break;
    // Every clearance exceeds the tolerance here, so the step is at least tolerance / (the
    // fastest sphere's speed).
    t = std::min(1.0, t + step);
    attempt = 2 * step;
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
