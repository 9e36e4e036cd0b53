// An OMPL validity checker for a robot arm covered by spheres (eodm::robot): a joint-space state
// is valid when no sphere of the posed arm touches an obstacle (docs/robot.md: each Euclidean
// sphere tested exactly, robot::collides with SphereRule::Exact). Motions are checked either by
// OMPL's DiscreteMotionValidator in joint space, which samples, or by ArmMotionValidator, the
// certified check of eodm::robot (motion_check.hpp), which bounds how fast each sphere moves
// from the kinematics and steps by the clearance: it misses no contact between samples.
#pragma once

#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>

#include <memory>
#include <vector>

#ifdef EODM_EXAMPLE_HAVE_FCL
#include <fcl/geometry/octree/octree.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>
#endif

#include "check_stats.hpp"
#include "eodm/eodm.hpp"
#include "eodm/robot/motion_check.hpp"
#include "eodm/robot/robot_model.hpp"
#include "eodm/robot/sphere_check.hpp"

namespace eodm::examples {

class ArmStateValidityChecker : public ompl::base::StateValidityChecker {
 public:
  ArmStateValidityChecker(const ompl::base::SpaceInformationPtr& si, const Map& map, const robot::RobotModel& arm,
                          const robot::RobotPlacement& placement, CheckStats& stats)
      : StateValidityChecker(si), map_(map), arm_(arm), placement_(placement), stats_(stats) {}

  bool isValid(const ompl::base::State* state) const override {
    CheckTimer timer(stats_);
    ++stats_.stateChecks;
    // One pose per thread, sized on first use: posing again never allocates.
    thread_local robot::RobotPose pose;
    arm_.pose(state->as<ompl::base::RealVectorStateSpace::StateType>()->values, placement_, pose);
    const bool hit = robot::collides(map_, pose);
    stats_.queries += pose.size();  // at most: collides() stops at the first sphere not free
    return !hit;
  }

 private:
  const Map& map_;
  const robot::RobotModel& arm_;
  robot::RobotPlacement placement_;
  CheckStats& stats_;
};

class ArmMotionValidator : public ompl::base::MotionValidator {
 public:
  ArmMotionValidator(const ompl::base::SpaceInformationPtr& si, const Map& map, const robot::RobotModel& arm,
                     const robot::RobotPlacement& placement, CheckStats& stats)
      : MotionValidator(si), map_(map), arm_(arm), placement_(placement), stats_(stats) {}

  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2) const override {
    return record(check(s1, s2).status == Status::Free);
  }

  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2,
                   std::pair<ompl::base::State*, double>& lastValid) const override {
    const robot::MotionCheck m = check(s1, s2);
    if (record(m.status == Status::Free)) return true;
    lastValid.second = std::max(0.0, m.t - 1e-9);
    if (lastValid.first) si_->getStateSpace()->interpolate(s1, s2, lastValid.second, lastValid.first);
    return false;
  }

 private:
  robot::MotionCheck check(const ompl::base::State* s1, const ompl::base::State* s2) const {
    CheckTimer timer(stats_);
    ++stats_.motionChecks;
    thread_local robot::MotionScratch scratch;  // checking again never allocates
    const auto values = [](const ompl::base::State* s) { return s->as<ompl::base::RealVectorStateSpace::StateType>()->values; };
    const robot::MotionCheck m = robot::checkMotion(map_, arm_, placement_, values(s1), values(s2), scratch);
    stats_.queries += m.distanceCalls;
    return m;
  }

  bool record(bool valid) const {
    if (valid) ++valid_;
    else ++invalid_;
    return valid;
  }

  const Map& map_;
  const robot::RobotModel& arm_;
  robot::RobotPlacement placement_;
  CheckStats& stats_;
};

#ifdef EODM_EXAMPLE_HAVE_FCL
// The baseline as MoveIt checks a robot against an OctoMap: every sphere an fcl::Sphere against
// one fcl::OcTree (Euclidean, exact up to the tree's leaves), stopping at the first contact.
class FclArmValidityChecker : public ompl::base::StateValidityChecker {
 public:
  FclArmValidityChecker(const ompl::base::SpaceInformationPtr& si, std::shared_ptr<const octomap::OcTree> tree,
                        const robot::RobotModel& arm, const robot::RobotPlacement& placement, CheckStats& stats)
      : StateValidityChecker(si),
        treeObject_(std::make_shared<fcl::OcTree<double>>(std::move(tree))),
        arm_(arm),
        placement_(placement),
        stats_(stats) {
    const robot::RobotPose pose = arm.pose(std::vector<double>(arm.dof(), 0.0), placement);
    for (double r : pose.radii) spheres_.push_back(std::make_shared<fcl::Sphere<double>>(r));
  }

  bool isValid(const ompl::base::State* state) const override {
    CheckTimer timer(stats_);
    ++stats_.stateChecks;
    thread_local robot::RobotPose pose;
    arm_.pose(state->as<ompl::base::RealVectorStateSpace::StateType>()->values, placement_, pose);
    for (size_t i = 0; i < pose.size(); ++i) {
      ++stats_.queries;
      fcl::CollisionObject<double> sphere(spheres_[i]);
      sphere.setTranslation(pose.centres[i]);
      sphere.computeAABB();
      fcl::CollisionRequest<double> request;
      fcl::CollisionResult<double> result;
      fcl::collide(&sphere, &treeObject_, request, result);
      if (result.isCollision()) return false;
    }
    return true;
  }

 private:
  fcl::CollisionObject<double> treeObject_;
  std::vector<std::shared_ptr<fcl::Sphere<double>>> spheres_;
  const robot::RobotModel& arm_;
  robot::RobotPlacement placement_;
  CheckStats& stats_;
};
#endif

}  // namespace eodm::examples
