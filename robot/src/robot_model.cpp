// Forward kinematics of a RobotModel: world-frame spheres from joint values.
#include "eodm/robot/robot_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace eodm::robot {

std::vector<std::string> RobotModel::jointNames() const {
  std::vector<std::string> names;
  for (const Joint& j : joints_) names.push_back(j.name);
  return names;
}

std::vector<double> RobotModel::lowerLimits() const {
  std::vector<double> v;
  for (const Joint& j : joints_) v.push_back(j.lower);
  return v;
}

std::vector<double> RobotModel::upperLimits() const {
  std::vector<double> v;
  for (const Joint& j : joints_) v.push_back(j.upper);
  return v;
}

// The chain is walked in map units: scaling every robot-side length by s before the base
// transform is the same as scaling the whole robot frame (rotations do not change lengths), and
// keeps every frame an isometry.
void RobotModel::pose(const double* q, const RobotPlacement& placement, RobotPose& out) const {
  posed(q, placement, out);
  for (size_t i = 0; i < bodySpheres_.size(); ++i) place(i, placement, out);
}

void RobotModel::posed(const double* q, const RobotPlacement& placement, RobotPose& out) const {
  const double s = placement.unitsPerMetre;
  if (!(s > 0) || !std::isfinite(s))
    throw std::invalid_argument("RobotPlacement::unitsPerMetre must be positive and finite");
  // resize() of a vector already of that size neither allocates nor touches the elements.
  out.frames.resize(bodies_.size());
  out.centres.resize(bodySpheres_.size());
  out.radii.resize(bodySpheres_.size());
  out.bodies.resize(bodySpheres_.size());

  out.frames[0] = placement.base;
  for (size_t b = 1; b < bodies_.size(); ++b) {
    const Body& body = bodies_[b];
    Eigen::Isometry3d& frame = out.frames[b];
    frame = out.frames[body.parent];
    frame.translation() += frame.linear() * (s * body.fixed.translation());
    frame.linear() = frame.linear() * body.fixed.linear();
    const double value = body.multiplier * q[body.dof] + body.offset;
    if (body.type == JointType::Prismatic) {
      frame.translation() += frame.linear() * ((s * value) * body.axis);
    } else if (body.axisIndex >= 0) {
      // R * rotation(k, a): columns i, j (the other two axes, in cyclic order) turn by a.
      const double a = body.axisSign * value, c = std::cos(a), sn = std::sin(a);
      const int i = (body.axisIndex + 1) % 3, j = (body.axisIndex + 2) % 3;
      const Eigen::Vector3d ci = frame.linear().col(i), cj = frame.linear().col(j);
      frame.linear().col(i) = c * ci + sn * cj;
      frame.linear().col(j) = c * cj - sn * ci;
    } else {
      frame.linear() = frame.linear() * Eigen::AngleAxisd(value, body.axis).toRotationMatrix();
    }
  }
  for (size_t i = 0; i < bodySpheres_.size(); ++i) {
    out.radii[i] = s * bodySpheres_[i].radius;
    out.bodies[i] = static_cast<uint32_t>(bodySpheres_[i].body);
  }
}

RobotPose RobotModel::pose(const std::vector<double>& q, const RobotPlacement& placement) const {
  if (q.size() != dof())
    throw std::invalid_argument("robot '" + name_ + "' has " + std::to_string(dof()) + " joints, got " +
                                std::to_string(q.size()) + " joint values");
  RobotPose out;
  pose(q.data(), placement, out);
  return out;
}

namespace {

// |v| less its component along the unit vector `axis`: how far v is from the axis.
double offAxis(const Eigen::Vector3d& v, const Eigen::Vector3d& axis) { return (v - v.dot(axis) * axis).norm(); }

}  // namespace

void RobotModel::deriveAxisOffsets() {
  for (size_t b = 1; b < bodies_.size(); ++b) {
    Body& body = bodies_[b];
    body.length = body.fixed.translation().norm();
    if (body.parent <= 0) continue;  // below the root, whose frame does not turn
    const Body& parent = bodies_[body.parent];
    body.offParentAxis = offAxis(body.fixed.translation(), parent.axis);
    const Eigen::Vector3d axis = body.fixed.linear() * body.axis;
    body.offParallel = std::min((axis - parent.axis).norm(), (axis + parent.axis).norm());
  }
  for (BodySphere& sphere : bodySpheres_) {
    sphere.offAxis = offAxis(sphere.centre, bodies_[sphere.body].axis);
    sphere.reach = sphere.centre.norm();
  }
}

// Walks sphere i's chain from its body to the root, calling visit(body, reach, offAxisReach)
// for each joint: bounds, over the motion q0 -> q1 (map units), of the sphere's distance from
// the joint's origin and from its axis. The first is the lengths of the links between them (a
// prismatic joint below adds its travel, the larger of its two ends). The second is exact for
// the sphere's own body (the centre is fixed in its frame); above it, it is the child joint's
// offset off the axis plus, where the child turns about a parallel axis (the UR arms' three
// shoulder, elbow and wrist joints), the child's own off-axis bound, since turning about a
// parallel axis keeps a point's distance from it: otherwise the child's whole reach. A rounding
// off parallel is paid for in full (docs/robot.md, "Motions").
template <class Visit>
void RobotModel::walkChain(size_t i, const double* q0, const double* q1, double s, Visit visit) const {
  const BodySphere& sphere = bodySpheres_[i];
  double reach = s * sphere.reach;  // from the current body's joint to the centre
  const Body* child = nullptr;              // the body below the current one on the chain
  double childReach = 0, childOffAxis = 0;
  for (int b = sphere.body; b > 0; b = bodies_[b].parent) {
    const Body& body = bodies_[b];
    double offAxisReach;
    if (child == nullptr) {
      offAxisReach = std::min(reach, s * sphere.offAxis);
    } else {
      const double offset = s * child->offParentAxis;
      offAxisReach = std::min(reach, offset + childReach);
      if (child->type != JointType::Prismatic)
        offAxisReach = std::min(offAxisReach, offset + childOffAxis + 2 * child->offParallel * childReach);
    }
    visit(body, reach, offAxisReach);
    if (body.type == JointType::Prismatic) {
      const double travel = std::max(std::fabs(body.multiplier * q0[body.dof] + body.offset),
                                     std::fabs(body.multiplier * q1[body.dof] + body.offset));
      reach += s * travel;
    }
    child = &body, childReach = reach, childOffAxis = offAxisReach;
    reach += s * body.length;
  }
}

// Sphere i's speed bound (the sum over its joints of sphereSpeeds' terms) and how fast its
// velocity changes at most, anywhere on the motion (also the "vectors" bound of sphereTravelNear
// below): its velocity is the sum over the joints of rate_j a_j x (c - o_j) (a revolute joint's
// axis a_j through its origin o_j) or rate_j a_j (a prismatic one), the rates constant along a
// straight joint-space motion. A term's derivative is rate_j (a_j' x (c - o_j) + a_j x (c' -
// o_j')): a_j turns at most at U_j, the revolute rates above j; c - o_j turns with those joints
// too (at most U_j reach_j) and moves with the joints at and below j (D_j, their speed terms).
// So the change is at most the sum of rate_j (2 U_j reach_j + D_j), a prismatic term's rate_j
// U_j; every factor is a bound over the whole motion (walkChain).
RobotModel::ChainSums RobotModel::chainSums(size_t i, const double* q0, const double* q1, double s) const {
  double turning = 0;  // the revolute rates of the whole chain
  for (int k = bodySpheres_[i].body; k > 0; k = bodies_[k].parent)
    if (bodies_[k].type != JointType::Prismatic)
      turning += std::fabs(bodies_[k].multiplier * (q1[bodies_[k].dof] - q0[bodies_[k].dof]));
  ChainSums out;    // out.speed: the sum over the joints walked so far, those nearer the sphere
  double below = 0;  // their revolute rates
  walkChain(i, q0, q1, s, [&](const Body& body, double reach, double offAxisReach) {
    const double rate = std::fabs(body.multiplier * (q1[body.dof] - q0[body.dof]));
    if (body.type == JointType::Prismatic) {
      out.change += rate * s * (turning - below);
      out.speed += rate * s;
    } else {
      below += rate;
      out.speed += rate * offAxisReach;
      out.change += rate * (2 * (turning - below) * reach + out.speed);
    }
  });
  out.change *= 1 + 1e-9;  // the sums' rounding
  return out;
}

void RobotModel::sphereSpeeds(const double* q0, const double* q1, const RobotPlacement& placement, double* speeds,
                              double* changes) const {
  for (size_t i = 0; i < bodySpheres_.size(); ++i) {
    const ChainSums sums = chainSums(i, q0, q1, placement.unitsPerMetre);
    speeds[i] = sums.speed;
    if (changes != nullptr) changes[i] = sums.change;
  }
}

// Two bounds of sphere i's travel from the pose `at` (docs/robot.md, "Motions"):
// - Lengths: over [t, t + h] its distance from a revolute joint's axis is at most its distance
//   at t plus how far the joints between that joint and the sphere move it in the meantime,
//   which sphereSpeeds' sum over them bounds per unit of t: so speed <= a + b h. A prismatic
//   joint adds its rate, as in sphereSpeeds.
// - Vectors: its velocity at t, summed as vectors over the joints (each revolute joint turns it
//   about its axis, each prismatic one moves it along its own), is exact; over the motion it
//   changes at most at chainSums' rate.
RobotModel::NearTravel RobotModel::sphereTravelNear(size_t i, const RobotPose& at, const double* q0, const double* q1,
                                                    const RobotPlacement& placement) const {
  const double s = placement.unitsPerMetre;
  const Eigen::Vector3d& centre = at.centres[i];
  NearTravel out;
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  double beyond = 0;  // sphereSpeeds' sum over the joints walked so far, those nearer the sphere
  size_t k = static_cast<size_t>(bodySpheres_[i].body);
  walkChain(i, q0, q1, s, [&](const Body& body, double, double offAxisReach) {
    const double signedRate = body.multiplier * (q1[body.dof] - q0[body.dof]), rate = std::fabs(signedRate);
    const Eigen::Isometry3d& frame = at.frames[k];
    const Eigen::Vector3d axis = frame.linear() * body.axis;
    if (body.type == JointType::Prismatic) {
      velocity += (signedRate * s) * axis;
      out.a += rate * s;
      beyond += rate * s;
    } else {
      const Eigen::Vector3d turn = axis.cross(centre - frame.translation());
      velocity += signedRate * turn;
      out.a += rate * std::min(turn.norm(), offAxisReach);
      out.b += rate * beyond;
      beyond += rate * offAxisReach;
    }
    k = static_cast<size_t>(body.parent);
  });
  // The vector sum's rounding, and the frames' (a rounding of the pose itself), covered.
  out.velocity = velocity.norm() * (1 + 1e-9) + 1e-12 * s;
  out.change = chainSums(i, q0, q1, s).change;
  return out;
}

}  // namespace eodm::robot
