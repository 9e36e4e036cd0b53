// Where a robot stands in a map, and the world-frame spheres of one of its configurations.
#pragma once

#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace eodm::robot {

// The robot's root link in the map's world frame, and the map's scale.
//
// A URDF is in metres; a map is in its own world units (metres for maps compiled from OctoMap
// files, voxels for .lin maps). Robot-side lengths (joint offsets, prismatic travel, sphere
// centres and radii) are multiplied by unitsPerMetre; `base` is then applied as is, so its
// translation is in map units. Example: a voxel map at 2 cm voxels has unitsPerMetre = 50, and a
// robot standing on voxel (32, 32, 0) has base.translation() = (32, 32, 0).
struct RobotPlacement {
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  double unitsPerMetre = 1.0;  // > 0 and finite
};

// A base pose as a URDF origin writes one: the translation (x, y, z), map units, and the rotation
// R = Rz(yaw) Ry(pitch) Rx(roll), radians. `eodmc query --base` and `eodmc view --base` both read
// x,y,z[,roll,pitch,yaw] this way.
inline Eigen::Isometry3d baseFromXyzRpy(const double xyzRpy[6]) {
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  base.translation() = Eigen::Vector3d(xyzRpy[0], xyzRpy[1], xyzRpy[2]);
  base.linear() = (Eigen::AngleAxisd(xyzRpy[5], Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(xyzRpy[4], Eigen::Vector3d::UnitY()) *
                   Eigen::AngleAxisd(xyzRpy[3], Eigen::Vector3d::UnitX()))
                      .toRotationMatrix();
  return base;
}

// One configuration's collision spheres in the map's world frame and units, in the model's
// sphere order (RobotModel::spheres()). Filled by RobotModel::pose(), which sizes the vectors
// on first use only: a caller that keeps one RobotPose poses it again without allocating.
struct RobotPose {
  std::vector<Eigen::Vector3d> centres;  // map units; centres[i].data() is a point for eodm::Map
  std::vector<double> radii;             // Euclidean radii, map units
  // The rigid body each sphere moves with (RobotModel::sphereBody): spheres of one body in a row
  // are checked first by one ball around them all (sphere_check.hpp).
  std::vector<uint32_t> bodies;
  // The world frame (map units) of every rigid body: the root link's, then the child link's of
  // each movable joint, in the model's internal topological order. Scratch for the forward
  // kinematics, kept here so that posing never allocates.
  std::vector<Eigen::Isometry3d> frames;

  size_t size() const { return radii.size(); }
};

}  // namespace eodm::robot
