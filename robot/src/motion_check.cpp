// The certified motion check of motion_check.hpp: conservative advancement over a straight
// joint-space motion, each step proven by balls around the midpoints of the bodies' and the
// spheres' paths (docs/robot.md, "Motions").
#include "eodm/robot/motion_check.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace eodm::robot {

// Over the step, with x(lambda) the point at t + lambda h and L(lambda) = x(0) + lambda (x(1) -
// x(0)) the chord: for any unit vector u, g = u . (x - L) is 0 at both ends and |g''| <= c =
// change h^2, so with p = c lambda (1 - lambda) / 2, g - p is convex and g + p concave, both 0
// at the ends: |g| <= p, and x strays at most p from the chord, whose point is
// |lambda - 1/2| chord from the midpoint. With mu = |lambda - 1/2| in [0, 1/2], mu chord + c (1/4 - mu^2) / 2 is largest at
// mu = chord / c where that is below 1/2, else at the ends (docs/robot.md, "Motions").
double pathReach(double chord, double change, double h) {
  const double c = change * h * h;
  const double reach = chord >= 0.5 * c ? 0.5 * chord : 0.125 * c + 0.5 * chord * chord / c;
  return reach * (1 + 1e-9);  // the rounding of the arithmetic
}

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
// The first step: as long as moves the fastest sphere this far (metres), and each proven step
// is followed by one this much longer. Measured on the shared scans (docs/robot.md): longer
// steps need larger balls, which the map proves free less often and at a higher cost.
constexpr double kFirstTravel = 0.3;
constexpr double kGrowth = 1.1;
// Or up to this much longer where every body's ball had room for it in the free ball that
// proved it (proveBody's `growth`): 2 took 6-12 % fewer poses than 1.1 alone on the shared scans
// for 0.5-0.7 more distance calls per motion, 2-4 % less time; 3 was no faster.
constexpr double kMaxGrowth = 2;
// A step as long as a clearance allows, a rounding short of it, so that every ball it is proven
// by is strictly free.
constexpr double kShort = 1 - 1e-9;

// What every step of one motion reads.
struct Motion {
  const Map& map;
  const RobotModel& model;
  const RobotPlacement& placement;
  const double* q0;
  const double* q1;
  double tolerance;
  double lo[3], hi[3];  // the map's extent
};

// The radius of the largest ball around p within the extent (negative outside it). A centre
// must not leave the map, so every proof treats the extent's faces as an obstacle of the
// centres: what a ball proves is at most this plus the sphere's radius.
double faceGap(const Motion& m, const Eigen::Vector3d& p) {
  double gap = kInfinity;
  for (int a = 0; a < 3; ++a) gap = std::min(gap, std::min(p[a] - m.lo[a], m.hi[a] - p[a]));
  return gap;
}

// Places the spheres of body b in `pose` (at the step's start or end: `placed` says which are),
// once per pose.
void placeBody(const Motion& m, const MotionScratch& s, size_t b, RobotPose& pose, std::vector<uint32_t>& placed) {
  if (placed[b]) return;
  for (size_t k = s.bodyStart[b]; k < s.bodyStart[b + 1]; ++k) m.model.place(s.byBody[k], m.placement, pose);
  placed[b] = 1;
}

// Whether a sphere's centre of `pose` (the step's start or end, with its bodies' centres and
// `placed`) lies outside the map: no body whose ball lies in the extent has one, and only the
// others are placed and checked.
bool anyOutside(const Motion& m, MotionScratch& s, RobotPose& pose, const std::vector<Eigen::Vector3d>& bodyCentres,
                std::vector<uint32_t>& placed) {
  for (size_t b = 0; b + 1 < s.bodyStart.size(); ++b) {
    if (faceGap(m, bodyCentres[b]) >= s.bodies.radii[b] - s.bodies.inner[b]) continue;
    placeBody(m, s, b, pose, placed);
    for (size_t k = s.bodyStart[b]; k < s.bodyStart[b + 1]; ++k) {
      const Eigen::Vector3d& centre = pose.centres[s.byBody[k]];
      if (!(faceGap(m, centre) >= 0) && m.map.check(centre.data(), 0) == Status::Outside) return true;
    }
  }
  return false;
}

// Whether the ball (centre, reach) is free of obstacles, and its centres `inner` short of it
// within the extent: by the map's lower bound there, else by the exact Euclidean distance.
// What is proven is kept as `free` (NaN outside the map): the radius of a ball there that is
// free, usually far larger than reach, so that the next steps may need no query.
bool proveBall(const Motion& m, const Eigen::Vector3d& centre, double reach, double inner, double& free,
               size_t& calls) {
  const double face = faceGap(m, centre) + inner;
  free = std::min(m.map.distanceLowerBound(centre.data(), Metric::Euclidean), face);
  if (free > reach) return true;
  if (!(free < face)) return false;  // the extent decides: no distance would prove more
  ++calls;
  free = std::min(m.map.distance(centre.data(), Metric::Euclidean), face);
  return free > reach;
}

// A free ball (centre, radius) for sphere i, at the pose s.pose of time t: it holds the sphere
// until its centre may have moved the room between them, `freeUntil`, checked with no
// arithmetic beyond one comparison. Each such time is a fact about the motion, so a later,
// smaller one does not make an earlier one false.
void keepBall(const Motion& m, MotionScratch& s, size_t i, double t, const Eigen::Vector3d& centre, double radius) {
  s.ballCentres[i] = centre, s.ballRadii[i] = radius;
  const double room = radius - s.pose.radii[i] - m.tolerance - (s.pose.centres[i] - centre).norm();
  s.freeUntil[i] = s.speeds[i] > 0 ? t + kShort * room / s.speeds[i] : room > 0 ? kInfinity : -kInfinity;
}

// The same for a whole body, by its bounding ball (BodyBalls): until then every sphere of it is
// free, with one comparison for all of them.
void keepBodyBall(const Motion& m, MotionScratch& s, size_t b, double t, const Eigen::Vector3d& centre,
                  double radius) {
  BodyBalls& body = s.bodies;
  body.ballCentres[b] = centre, body.ballRadii[b] = radius;
  const double room = radius - body.radii[b] - m.tolerance - (body.at[b] - centre).norm();
  body.freeUntil[b] = body.speeds[b] > 0 ? t + kShort * room / body.speeds[b] : room > 0 ? kInfinity : -kInfinity;
}

// How far a centre moving from `from` to `to` over a step of length h strays from their
// midpoint: at most speed h / 2 (from either end at most at its speed bound), and at most
// pathReach (its velocity changes at most at `change`): the smaller.
double stray(double speed, double change, const Eigen::Vector3d& from, const Eigen::Vector3d& to, double h) {
  return std::min(0.5 * speed * h, pathReach((to - from).norm(), change, h));
}

// How many times longer the next step may be for a ball that strays `stray` from its centre
// over this step and has `room` beyond its sphere's radius and the tolerance in a free ball:
// the next midpoint is at most stray + k stray away and its stray k stray, if the stray grows in
// proportion to the step (a guess for choosing the step, not a proof).
double roomFor(double room, double stray) { return stray > 0 ? (room / stray - 1) / 2 : kInfinity; }

// Proves the spheres byBody[first, last) of body b free over the step of length h, or adds
// them to `failed`: all of them by the body's bounding ball (by the free ball the body knows,
// else by the map), else each by the free ball it knows, else each by its own ball. Lowers
// `growth` to how many times longer the next step may be for the body's ball to fit the free
// ball that proved it (no more than kGrowth if its spheres had to be proven one by one).
void proveBody(const Motion& m, MotionScratch& s, double t, double h, size_t b, size_t& calls, double& growth) {
  BodyBalls& body = s.bodies;
  if (t + h <= body.freeUntil[b]) {
    growth = std::min(growth, (body.freeUntil[b] - t) / h - 1);
    return;
  }
  // The body's centre moves no faster than its fastest sphere, and its ball, rigid, holds every
  // sphere of it: the midpoint argument of the spheres' balls below, once for all of them. Its
  // sphere centres lie `inner` inside the ball, which is how far it may reach past the extent.
  const Eigen::Vector3d mid = 0.5 * (body.at[b] + body.next[b]);
  const double bodyStray = stray(body.speeds[b], body.changes[b], body.at[b], body.next[b], h);
  const double reach = body.radii[b] + m.tolerance + bodyStray;
  const double bodyRoom = body.ballRadii[b] - reach;
  if (bodyRoom > 0 && (mid - body.ballCentres[b]).squaredNorm() < bodyRoom * bodyRoom) {
    growth = std::min(growth, roomFor(bodyRoom + bodyStray - (mid - body.ballCentres[b]).norm(), bodyStray));
    return;
  }
  double bodyFree;
  if (proveBall(m, mid, reach, body.inner[b], bodyFree, calls)) {
    growth = std::min(growth, roomFor(bodyFree - reach + bodyStray, bodyStray));
    return keepBodyBall(m, s, b, t, mid, bodyFree);
  }
  growth = std::min(growth, kGrowth);
  placeBody(m, s, b, s.pose, s.bodies.placedAt);
  placeBody(m, s, b, s.next, s.bodies.placedNext);
  const double midFace = faceGap(m, mid);
  double until = kInfinity;  // every sphere of the body is free until then, once all are proven
  for (size_t k = s.bodyStart[b]; k < s.bodyStart[b + 1]; ++k) {
    const size_t i = s.byBody[k];
    if (t + h <= s.freeUntil[i]) {
      until = std::min(until, s.freeUntil[i]);
      continue;
    }
    s.mids[i] = 0.5 * (s.pose.centres[i] + s.next.centres[i]);
    s.reaches[i] =
        s.pose.radii[i] + m.tolerance + stray(s.speeds[i], s.changes[i], s.pose.centres[i], s.next.centres[i], h);
    s.midDistances[i] = -kInfinity;
    // The part of the body's ball that is proven free, as a ball of this sphere: its centre
    // may reach only to the faces (the body's own `inner` may be more than this radius).
    const double viaBody = std::min(bodyFree, midFace + s.pose.radii[i]);
    const double room = s.ballRadii[i] - s.reaches[i], inBody = viaBody - s.reaches[i];
    if (inBody > 0 && (s.mids[i] - mid).squaredNorm() < inBody * inBody) {
      keepBall(m, s, i, t, mid, viaBody);
    } else if (!(room > 0 && (s.mids[i] - s.ballCentres[i]).squaredNorm() < room * room)) {
      double free;
      if (proveBall(m, s.mids[i], s.reaches[i], s.pose.radii[i], free, calls)) {
        keepBall(m, s, i, t, s.mids[i], free);
      } else {
        s.midDistances[i] = free;
        s.failed.push_back(i);
        until = -kInfinity;
        continue;
      }
    }
    until = std::min(until, s.freeUntil[i]);
  }
  body.freeUntil[b] = std::max(body.freeUntil[b], until);
}

// How long sphere i at the pose s.pose stays within `clearance` of where it is: the longest of
// the step its speed bound gives and those its two bounds near this pose give, whose travel over
// a step u is at most a u + b u^2 / 2.
double stepWithin(const Motion& m, const MotionScratch& s, size_t i, double clearance) {
  auto within = [clearance](double a, double b) {
    return a > 0 || b > 0 ? 2 * clearance / (a + std::sqrt(a * a + 2 * b * clearance)) : kInfinity;
  };
  const RobotModel::NearTravel near = m.model.sphereTravelNear(i, s.pose, m.q0, m.q1, m.placement);
  return std::max({clearance / s.speeds[i], within(near.a, near.b), within(near.velocity, near.change)});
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

// Each body's bounding ball, from the pose at t = 0: centred on the mean of its spheres'
// centres, which moves no faster than the fastest of them (its velocity, the mean of theirs,
// changes no faster than the fastest of theirs either), and reaching the farthest sphere,
// with a margin for the rounding of the frames at later poses. A body without spheres has
// nothing to prove.
void boundBodies(const RobotModel& model, MotionScratch& s) {
  BodyBalls& body = s.bodies;
  const size_t count = model.bodyCount();
  body.local.assign(count, Eigen::Vector3d::Zero());
  body.at.assign(count, Eigen::Vector3d::Zero()), body.next.assign(count, Eigen::Vector3d::Zero());
  body.ballCentres.resize(count);
  body.radii.assign(count, 0), body.inner.assign(count, 0), body.speeds.assign(count, 0), body.changes.assign(count, 0);
  body.ballRadii.assign(count, -1.0);
  body.freeUntil.assign(count, -kInfinity);
  body.placedAt.assign(count, 1), body.placedNext.assign(count, 0);
  for (size_t b = 0; b < count; ++b) {
    const size_t first = s.bodyStart[b], last = s.bodyStart[b + 1];
    if (first == last) {
      body.freeUntil[b] = kInfinity;
      continue;
    }
    Eigen::Vector3d centre(0, 0, 0);
    for (size_t k = first; k < last; ++k) centre += s.pose.centres[s.byBody[k]];
    centre /= static_cast<double>(last - first);
    double radius = 0, centres = 0, speed = 0, change = 0;
    for (size_t k = first; k < last; ++k) {
      const size_t i = s.byBody[k];
      const double away = (s.pose.centres[i] - centre).norm();
      radius = std::max(radius, away + s.pose.radii[i]);
      centres = std::max(centres, away);
      speed = std::max(speed, s.speeds[i]);
      change = std::max(change, s.changes[i]);
    }
    const Eigen::Isometry3d& frame = s.pose.frames[b];
    const double margin = 1e-9 * (radius + centre.norm());
    body.local[b] = frame.linear().transpose() * (centre - frame.translation());
    body.at[b] = frame * body.local[b];
    body.radii[b] = radius + margin;
    body.inner[b] = radius - centres;  // the sphere centres lie this far inside the ball
    body.speeds[b] = speed;
    body.changes[b] = change;
  }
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
  Motion m{map, model, placement, q0, q1, tolerance, {}, {}};
  map.extent(m.lo, m.hi);
  MotionScratch& s = scratch;
  s.q.resize(dof);
  s.speeds.resize(n);
  s.changes.resize(n);
  s.mids.resize(n);
  s.reaches.resize(n);
  s.midDistances.resize(n);
  s.ballCentres.resize(n);
  s.ballRadii.assign(n, -1.0);  // no free ball known yet
  s.freeUntil.assign(n, -kInfinity);
  model.sphereSpeeds(q0, q1, placement, s.speeds.data(), s.changes.data());
  groupByBody(model, s);
  const size_t bodies = model.bodyCount();
  // The frames and the bodies' balls of the pose at t; its spheres are placed when needed.
  const auto poseAt = [&](double t, RobotPose& pose, std::vector<Eigen::Vector3d>& bodyCentres,
                          std::vector<uint32_t>& placed) {
    for (size_t j = 0; j < dof; ++j) s.q[j] = q0[j] + t * (q1[j] - q0[j]);
    model.posed(s.q.data(), placement, pose);
    for (size_t b = 0; b < bodies; ++b) bodyCentres[b] = pose.frames[b] * s.bodies.local[b];
    std::fill(placed.begin(), placed.end(), 0);
  };
  MotionCheck out;
  double fastest = 0;
  for (size_t i = 0; i < n; ++i) fastest = std::max(fastest, s.speeds[i]);
  // The motion is free on [0, t] and `pose` is the pose at t; h is the step tried next.
  double t = 0, h = fastest > 0 ? std::min(1.0, kFirstTravel * placement.unitsPerMetre / fastest) : 1.0;
  model.pose(q0, placement, s.pose);
  boundBodies(model, s);
  ++out.steps;
  if (anyOutside(m, s, s.pose, s.bodies.at, s.bodies.placedAt)) return out.status = Status::Outside, out.t = 0, out;
  while (t < 1.0) {
    h = std::min(h, 1.0 - t);
    const double end = t + h;
    poseAt(end, s.next, s.bodies.next, s.bodies.placedNext);
    ++out.steps;
    // The motion is free and in the map on [0, t], and a centre is outside at `end`: it leaves
    // the map after t. Found here, it costs no steps that approach the faces.
    if (anyOutside(m, s, s.next, s.bodies.next, s.bodies.placedNext))
      return out.status = Status::Outside, out.t = t, out;
    // Sphere i's centre moves at most speed_i per unit of t, so on [t, end] it stays within
    // speed_i h / 2 of the midpoint of its two ends, and its path bends at most at change_i, so
    // within pathReach of it too: the step is free for it if the ball of radius r_i + tolerance
    // + the smaller there is (within the tolerance counts as touching).
    s.failed.clear();
    double growth = kMaxGrowth;
    for (size_t b = 0; b < bodies; ++b) proveBody(m, s, t, h, b, out.distanceCalls, growth);
    if (s.failed.empty()) {
      t = end;
      std::swap(s.pose, s.next);
      std::swap(s.bodies.at, s.bodies.next);
      std::swap(s.bodies.placedAt, s.bodies.placedNext);
      h *= std::max(kGrowth, growth);
      continue;
    }
    // A sphere whose ball is not free: its clearance at t, bounded below by what was proven at
    // the midpoint less the way there, or else exact, is the step it is free for (conservative
    // advancement, Schwarzer, Saha and Latombe, T-RO 2005); the other spheres are free on
    // [t, end], so on a shorter step too. A clearance within the tolerance of an obstacle is a
    // collision, and of the extent's faces a centre leaving the map, so every step is at least
    // tolerance / the fastest speed: the poses are bounded.
    double step = h;
    for (const size_t i : s.failed) {
      const Eigen::Vector3d& centre = s.pose.centres[i];
      const double r = s.pose.radii[i];
      double clearance = s.midDistances[i] - (s.mids[i] - centre).norm() - r;
      if (!(clearance > tolerance)) {
        ++out.distanceCalls;
        const double distance = map.distance(centre.data(), Metric::Euclidean), face = faceGap(m, centre);
        if (std::isnan(distance)) return out.status = Status::Outside, out.t = t, out;
        if (distance - r <= tolerance) return out.status = Status::Collision, out.t = t, out;
        if (!(face > tolerance)) return out.status = Status::Outside, out.t = t, out;
        clearance = std::min(distance - r, face);
        keepBall(m, s, i, t, centre, clearance + r);
      } else {
        keepBall(m, s, i, t, s.mids[i], s.midDistances[i]);
      }
      if (s.speeds[i] > 0) step = std::min(step, kShort * stepWithin(m, s, i, clearance));
    }
    t = std::min(1.0, t + step);
    poseAt(t, s.pose, s.bodies.at, s.bodies.placedAt);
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
