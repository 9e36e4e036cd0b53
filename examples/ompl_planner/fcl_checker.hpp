// The baseline: the same spherical robot checked the way MoveIt does it, an fcl::Sphere against
// an fcl::OcTree over the OctoMap tree (Euclidean, exact up to the tree's leaves). Motions are
// checked by OMPL's DiscreteMotionValidator at the resolution set in plan.cpp.
#pragma once

#include <fcl/geometry/octree/octree.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>

#include <memory>

#include "check_stats.hpp"

namespace eodm::examples {

class FclStateValidityChecker : public ompl::base::StateValidityChecker {
 public:
  FclStateValidityChecker(const ompl::base::SpaceInformationPtr& si, std::shared_ptr<const octomap::OcTree> tree,
                          double radius, CheckStats& stats)
      : StateValidityChecker(si),
        treeObject_(std::make_shared<fcl::OcTree<double>>(std::move(tree))),
        sphere_(std::make_shared<fcl::Sphere<double>>(radius)),
        stats_(stats) {}

  bool isValid(const ompl::base::State* state) const override {
    CheckTimer timer(stats_);
    ++stats_.stateChecks;
    ++stats_.queries;
    const double* p = state->as<ompl::base::RealVectorStateSpace::StateType>()->values;
    // One object per call, as the checker may be called from several threads.
    fcl::CollisionObject<double> sphere(sphere_);
    sphere.setTranslation(fcl::Vector3<double>(p[0], p[1], p[2]));
    sphere.computeAABB();
    fcl::CollisionRequest<double> request;
    fcl::CollisionResult<double> result;
    fcl::collide(&sphere, &treeObject_, request, result);
    return !result.isCollision();
  }

 private:
  fcl::CollisionObject<double> treeObject_;
  std::shared_ptr<fcl::Sphere<double>> sphere_;
  CheckStats& stats_;
};

}  // namespace eodm::examples
