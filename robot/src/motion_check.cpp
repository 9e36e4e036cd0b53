// The certified motion check of motion_check.hpp: conservative advancement over a straight
// joint-space motion, each step proven by balls around the midpoints of the spheres' paths
// (docs/robot.md, "Motions").
#include "eodm/robot/motion_check.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace eodm::robot {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
// The first step: as long as moves the fastest sphere this far (metres), and each proven step
// is followed by one this much longer. Measured on the shared scans (docs/robot.md): longer
// steps need larger balls, which the map proves free less often and at a higher cost.
constexpr double kFirstTravel = 0.5;
constexpr double kGrowth = 1.1;
// A step as long as a clearance allows, a rounding short of it, so that every ball it is proven
// by is strictly free.
constexpr double kShort = 1 - 1e-9;

// Whether every centre of the pose lies in the box [lo, hi] (branch-free: it almost always does).
bool allInside(const RobotPose& pose, const double* lo, const double* hi) {
  bool in = true;
  for (const Eigen::Vector3d& x : pose.centres)
    in &= (x[0] >= lo[0]) & (x[0] <= hi[0]) & (x[1] >= lo[1]) & (x[1] <= hi[1]) & (x[2] >= lo[2]) & (x[2] <= hi[2]);
  return in;
}

// Whether the ball (centre, reach) is free of obstacles: by the map's lower bound there, else by
// the exact Euclidean distance, which is kept as `distance` (NaN outside the map). A proven
// ball's free radius, usually far larger than reach, becomes the sphere's known free ball, so
// that its next steps may need no query.
bool proveBall(const Map& map, const Eigen::Vector3d& centre, double reach, double& distance, size_t& calls) {
  distance = map.distanceLowerBound(centre.data(), Metric::Euclidean);
  if (distance > reach) return true;
  ++calls;
  distance = map.distance(centre.data(), Metric::Euclidean);
  return distance > reach;
}

// A free ball (centre, radius) for sphere i, at the pose s.pose of time t: it holds the sphere
// until its centre may have moved the room between them, `freeUntil`, checked with no
// arithmetic beyond one comparison.
void keepBall(MotionScratch& s, size_t i, double t, const Eigen::Vector3d& centre, double radius, double tolerance) {
  s.ballCentres[i] = centre, s.ballRadii[i] = radius;
  const double room = radius - s.pose.radii[i] - tolerance - (s.pose.centres[i] - centre).norm();
  s.freeUntil[i] = s.speeds[i] > 0 ? t + kShort * room / s.speeds[i] : room > 0 ? kInfinity : -kInfinity;
}

// Proves the spheres byBody[first, last) of one body free over the step of length h, or adds
// them to `failed`: each by the free ball it knows, else all of them by one ball around their
// balls (a body's spheres move together), else each by its own ball.
void proveBody(const Map& map, MotionScratch& s, double t, double h, double tolerance, size_t first, size_t last,
               size_t& calls) {
  size_t open = 0;
  Eigen::Vector3d sum(0, 0, 0);
  for (size_t k = first; k < last; ++k) {
    const size_t i = s.byBody[k];
    s.proven[i] = t + h <= s.freeUntil[i];
    if (s.proven[i]) continue;
    s.mids[i] = 0.5 * (s.pose.centres[i] + s.next.centres[i]);
    s.reaches[i] = s.pose.radii[i] + tolerance + 0.5 * s.speeds[i] * h;
    s.midDistances[i] = -kInfinity;
    const double room = s.ballRadii[i] - s.reaches[i];
    s.proven[i] = room > 0 && (s.mids[i] - s.ballCentres[i]).squaredNorm() < room * room;
    if (!s.proven[i]) ++open, sum += s.mids[i];
  }
  if (open == 0) return;
  if (open > 1) {
    const Eigen::Vector3d centre = sum / static_cast<double>(open);
    double radius = 0, free;
    for (size_t k = first; k < last; ++k) {
      const size_t i = s.byBody[k];
      if (!s.proven[i]) radius = std::max(radius, (s.mids[i] - centre).norm() + s.reaches[i]);
    }
    if (proveBall(map, centre, radius, free, calls)) {
      for (size_t k = first; k < last; ++k) {
        const size_t i = s.byBody[k];
        if (!s.proven[i]) keepBall(s, i, t, centre, free, tolerance);
      }
      return;
    }
  }
  for (size_t k = first; k < last; ++k) {
    const size_t i = s.byBody[k];
    if (s.proven[i]) continue;
    double free;
    if (proveBall(map, s.mids[i], s.reaches[i], free, calls)) {
      keepBall(s, i, t, s.mids[i], free, tolerance);
    } else {
      s.midDistances[i] = free;
      s.failed.push_back(i);
    }
  }
}

// How long sphere i at the pose s.pose stays within `clearance` of where it is: the longer of
// the step its speed bound gives and the one its bound near this pose gives, whose travel over a
// step u is at most a u + b u^2 / 2.
double stepWithin(const RobotModel& model, const MotionScratch& s, size_t i, const double* q0, const double* q1,
                  const RobotPlacement& placement, double clearance) {
  double a, b;
  model.sphereSpeedNear(i, s.pose, q0, q1, placement, a, b);
  const double near = a > 0 || b > 0 ? 2 * clearance / (a + std::sqrt(a * a + 2 * b * clearance)) : kInfinity;
  return std::max(clearance / s.speeds[i], near);
}

// The spheres in the order of their bodies, and where each body's begin (a counting sort).
void groupByBody(const RobotModel& model, MotionScratch& s) {
  const size_t n = model.sphereCount();
  s.bodyStart.assign(model.bodyCount() + 1, 0);
  for (size_t i = 0; i < n; ++i) ++s.bodyStart[model.sphereBody(i) + 1];
  for (size_t b = 1; b < s.bodyStart.size(); ++b) s.bodyStart[b] += s.bodyStart[b - 1];
  s.byBody.resize(n);
  s.failed.assign(s.bodyStart.begin(), s.bodyStart.end() - 1);  // each body's next slot
  for (size_t i = 0; i < n; ++i) s.byBody[s.failed[model.sphereBody(i)]++] = i;
  s.failed.clear();
}

}  // namespace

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
  double lo[3], hi[3];
  map.extent(lo, hi);
  MotionScratch& s = scratch;
  s.q.resize(dof);
  s.speeds.resize(n);
  s.mids.resize(n);
  s.reaches.resize(n);
  s.midDistances.resize(n);
  s.ballCentres.resize(n);
  s.ballRadii.assign(n, -1.0);  // no free ball known yet
  s.freeUntil.assign(n, -kInfinity);
  s.proven.resize(n);
  model.sphereSpeeds(q0, q1, placement, s.speeds.data());
  groupByBody(model, s);
  const auto poseAt = [&](double t, RobotPose& pose) {
    for (size_t j = 0; j < dof; ++j) s.q[j] = q0[j] + t * (q1[j] - q0[j]);
    model.pose(s.q.data(), placement, pose);
  };
  MotionCheck out;
  double fastest = 0;
  for (size_t i = 0; i < n; ++i) fastest = std::max(fastest, s.speeds[i]);
  // The motion is free on [0, t] and `pose` is the pose at t; h is the step tried next.
  double t = 0, h = fastest > 0 ? std::min(1.0, kFirstTravel * placement.unitsPerMetre / fastest) : 1.0;
  poseAt(0, s.pose);
  ++out.steps;
  for (;;) {
    if (!allInside(s.pose, lo, hi))
      for (size_t i = 0; i < n; ++i)
        if (map.check(s.pose.centres[i].data(), 0) == Status::Outside) return out.status = Status::Outside, out.t = t, out;
    if (t >= 1.0) break;
    h = std::min(h, 1.0 - t);
    const double end = t + h;
    poseAt(end, s.next);
    ++out.steps;
    // Sphere i's centre moves at most speed_i per unit of t, so on [t, end] it stays within
    // speed_i h / 2 of the midpoint of its two ends: the step is free for it if the ball of
    // radius r_i + tolerance + speed_i h / 2 there is (within the tolerance counts as touching).
    s.failed.clear();
    for (size_t b = 0; b + 1 < s.bodyStart.size(); ++b)
      proveBody(map, s, t, h, tolerance, s.bodyStart[b], s.bodyStart[b + 1], out.distanceCalls);
    if (s.failed.empty()) {
      t = end;
      std::swap(s.pose, s.next);
      h *= kGrowth;
      continue;
    }
    // A sphere whose ball is not free: its clearance at t, bounded below by the distance at the
    // midpoint less the way there, or else exact, is the step it is free for (conservative
    // advancement, Schwarzer, Saha and Latombe, T-RO 2005); the other spheres are free on
    // [t, end], so on a shorter step too. A clearance within the tolerance is a collision, so
    // every step is at least tolerance / the fastest speed: the poses are bounded.
    double step = h;
    for (const size_t i : s.failed) {
      const Eigen::Vector3d& centre = s.pose.centres[i];
      double clearance = s.midDistances[i] - (s.mids[i] - centre).norm() - s.pose.radii[i];
      if (!(clearance > tolerance)) {
        ++out.distanceCalls;
        const double distance = map.distance(centre.data(), Metric::Euclidean);
        if (std::isnan(distance)) return out.status = Status::Outside, out.t = t, out;
        clearance = distance - s.pose.radii[i];
        if (clearance <= tolerance) return out.status = Status::Collision, out.t = t, out;
        keepBall(s, i, t, centre, distance, tolerance);
      } else {
        keepBall(s, i, t, s.mids[i], s.midDistances[i], tolerance);
      }
      if (s.speeds[i] > 0) step = std::min(step, kShort * stepWithin(model, s, i, q0, q1, placement, clearance));
    }
    t = std::min(1.0, t + step);
    poseAt(t, s.pose);
    ++out.steps;
    h = step * kGrowth;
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
