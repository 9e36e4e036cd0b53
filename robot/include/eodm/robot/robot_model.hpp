// A robot as a tree of rigid bodies carrying collision spheres, read from a URDF whose
// collision geometry is spheres (a "spherized" URDF), and its forward kinematics.
//
//   const eodm::robot::RobotModel panda = eodm::robot::RobotModel::load("panda_spherized.urdf");
//   eodm::robot::RobotPose pose;                        // keep it: posing again never allocates
//   const double q[7] = {0, -0.785, 0, -2.356, 0, 1.571, 0.785};
//   panda.pose(q, eodm::robot::RobotPlacement{}, pose); // world-frame centres and radii
//   bool hit = eodm::robot::collides(map, pose);        // sphere_check.hpp
//
// Joints: the movable joints (revolute, continuous, prismatic) that mimic no other joint are the
// degrees of freedom, in the order they appear in the URDF file; q holds one value per joint in
// that order (radians, metres). Fixed joints are folded into the bodies they join. A mimic joint
// follows its leader: multiplier * q_leader + offset. Floating and planar joints are refused.
//
// Spheres: every <collision> of every link must be a sphere (a mesh or box would be a part of
// the robot that no check sees, so it is refused, not skipped). Spheres are ordered by their
// link's position in the file, then by their <collision> element's.
#pragma once

#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "eodm/robot/robot_pose.hpp"

namespace eodm::robot {

// Every failure to load a URDF. what() names the file and says what is wrong.
class LoadError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class JointType : uint8_t { Revolute, Continuous, Prismatic };

struct Joint {
  std::string name;
  JointType type = JointType::Revolute;
  // From the URDF's <limit>; a continuous joint has [-pi, pi], which reaches every angle.
  double lower = 0, upper = 0;
};

struct Sphere {
  std::string link;             // the URDF link it belongs to
  int indexInLink = 0;          // its position among the link's <collision> elements, from 0
  Eigen::Vector3d centre{0, 0, 0};  // in the link's frame, metres
  double radius = 0;            // metres (Euclidean)
};

class RobotModel {
 public:
  // Throws LoadError when the file cannot be read, is not a URDF urdfdom accepts, has a joint
  // type or a collision geometry eodm::robot cannot model, or has no sphere at all.
  static RobotModel load(const std::string& urdfPath);

  const std::string& name() const { return name_; }  // the <robot name="...">

  size_t dof() const { return joints_.size(); }
  const std::vector<Joint>& joints() const { return joints_; }
  std::vector<std::string> jointNames() const;
  std::vector<double> lowerLimits() const;
  std::vector<double> upperLimits() const;

  size_t sphereCount() const { return spheres_.size(); }
  const std::vector<Sphere>& spheres() const { return spheres_; }
  // The rigid body sphere i moves with (0: the root; spheres of one body keep their distances).
  int sphereBody(size_t i) const { return bodySpheres_[i].body; }
  size_t bodyCount() const { return bodies_.size(); }

  // Forward kinematics: the world-frame spheres at joint values q[0 .. dof()-1]. Sizes `out`
  // when its size differs from the model's, so a reused `out` is filled without allocating.
  // Limits are not enforced (a planner's business). Throws std::invalid_argument when
  // placement.unitsPerMetre is not positive and finite.
  void pose(const double* q, const RobotPlacement& placement, RobotPose& out) const;

  // pose() in two halves, for a caller that needs only some spheres (the motion check proves
  // most bodies by one ball each): posed() fills out.frames, out.radii and out.bodies, and
  // place(i) then sphere i's centre from those frames. Same sizing and errors as pose().
  void posed(const double* q, const RobotPlacement& placement, RobotPose& out) const;
  void place(size_t i, const RobotPlacement& placement, RobotPose& out) const {
    const BodySphere& sphere = bodySpheres_[i];
    const Eigen::Isometry3d& frame = out.frames[sphere.body];
    out.centres[i] = frame.linear() * (placement.unitsPerMetre * sphere.centre) + frame.translation();
  }

  // The same into a new pose; throws std::invalid_argument unless q.size() == dof().
  RobotPose pose(const std::vector<double>& q, const RobotPlacement& placement = {}) const;

  // Along the straight joint-space motion q(t) = q0 + t (q1 - q0), t in [0, 1]: for each sphere
  // an upper bound of how fast its centre moves, map units per unit of t, into speeds[0 ..
  // sphereCount()-1]. A revolute joint moves a point at most as fast as its distance from the
  // joint's axis, bounded from the links between them (walkChain); a prismatic joint moves it at
  // its own rate (docs/robot.md, "Motions"). With `changes`, also an upper bound of how fast its
  // velocity changes (map units per unit of t squared), at every t of the motion: NearTravel::
  // change below, which depends on the motion only, not on the pose. Bounding the path's bend,
  // it bounds how far the centre strays from the chord between two of its poses (pathReach in
  // motion_check.hpp). Allocation-free.
  void sphereSpeeds(const double* q0, const double* q1, const RobotPlacement& placement, double* speeds,
                    double* changes = nullptr) const;

  // Tighter bounds for sphere i near the pose `at` (this model's pose at some t of the same
  // motion): over [t, t + u] its centre moves at most a u + b u^2 / 2 from where it is at t,
  // and also at most velocity u + change u^2 / 2. The first pair is from its distances to the
  // joint axes at t (the joints' motions summed as lengths), the second from its velocity at t
  // itself (summed as vectors, better where they partly cancel) and how fast that can change.
  // Allocation-free.
  struct NearTravel {
    double a = 0, b = 0;
    double velocity = 0, change = 0;
  };
  NearTravel sphereTravelNear(size_t i, const RobotPose& at, const double* q0, const double* q1,
                              const RobotPlacement& placement) const;

  // The model as bytes (the kinematic chain and the spheres, no URDF), and back: for a process
  // without urdfdom, such as the viewer's WebAssembly build (robot_model_bytes.cpp). fromBytes
  // checks every count and index and throws LoadError for bytes that are not such a model.
  std::string toBytes() const;
  static RobotModel fromBytes(const std::string& bytes);

 private:
  struct Body;
  // Sphere i's chain to the root with its bounds per joint (robot_model.cpp).
  template <class Visit>
  void walkChain(size_t i, const double* q0, const double* q1, double s, Visit visit) const;
  // sphereSpeeds' two bounds for sphere i, from one walk up its chain (robot_model.cpp).
  struct ChainSums {
    double speed = 0, change = 0;
  };
  ChainSums chainSums(size_t i, const double* q0, const double* q1, double s) const;
  // Fills the bodies' and spheres' distances from the joint axes that walkChain reads (after
  // load() and fromBytes() have filled the tables).
  void deriveAxisOffsets();

  friend class UrdfLoader;  // urdf_reader.cpp: load()'s stages, filling the tables below

  // A rigid body: the root link, or the child link of a movable joint, with every link hung
  // below it by fixed joints. Its world frame is parent's * fixed * motion(value), with value
  // = multiplier * q[dof] + offset (1 and 0 unless the joint mimics another).
  struct Body {
    Eigen::Isometry3d fixed = Eigen::Isometry3d::Identity();  // parent body -> joint, metres
    Eigen::Vector3d axis{0, 0, 1};                             // unit, in the joint frame
    // When axis is +-x, +-y or +-z (as in most URDFs): which one (0, 1, 2; -1 otherwise) and its
    // sign. A turn about a frame axis mixes two columns only, cheaper than a rotation product.
    int axisIndex = -1;
    double axisSign = 1;
    int parent = -1;                                           // < own index; -1 for the root
    int dof = -1;
    JointType type = JointType::Revolute;
    double multiplier = 1, offset = 0;
    // Derived (deriveAxisOffsets): how far the joint's origin is from the parent's axis, and how
    // far the joint's axis, in the parent's frame, is from parallel to it (|a - a'| or |a + a'|).
    double offParentAxis = 0, offParallel = 2;
    double length = 0;  // derived: |fixed.translation()|, which walkChain adds up per sphere
  };
  struct BodySphere {
    Eigen::Vector3d centre{0, 0, 0};  // in the body's frame, metres
    double radius = 0;
    int body = 0;
    double offAxis = 0;  // derived: the centre's distance from its body's joint axis, metres
    double reach = 0;    // derived: its distance from the joint's origin, |centre|, metres
  };

  std::string name_;
  std::vector<Joint> joints_;
  std::vector<Sphere> spheres_;
  std::vector<Body> bodies_;  // parents before children; bodies_[0] is the root
  std::vector<BodySphere> bodySpheres_;  // parallel to spheres_
};

}  // namespace eodm::robot
