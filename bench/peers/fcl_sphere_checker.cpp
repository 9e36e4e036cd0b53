#include "fcl_sphere_checker.hpp"

#include <fcl/geometry/octree/octree.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>

#include <utility>

namespace eodm::bench {

struct FclSphereChecker::Geometry {
  explicit Geometry(std::shared_ptr<const octomap::OcTree> tree) : octree(std::move(tree)) {
    octree.computeLocalAABB();  // what fcl::CollisionObject does on construction (MoveIt's path)
  }
  fcl::OcTree<double> octree;
  const fcl::Transform3<double> identity = fcl::Transform3<double>::Identity();

  static fcl::Transform3<double> at(const double* p) {
    fcl::Transform3<double> tf = fcl::Transform3<double>::Identity();
    tf.translation() << p[0], p[1], p[2];
    return tf;
  }
};

FclSphereChecker::FclSphereChecker(std::shared_ptr<const octomap::OcTree> tree)
    : geometry_(std::make_unique<Geometry>(std::move(tree))) {}
FclSphereChecker::~FclSphereChecker() = default;
FclSphereChecker::FclSphereChecker(FclSphereChecker&&) noexcept = default;
FclSphereChecker& FclSphereChecker::operator=(FclSphereChecker&&) noexcept = default;

// A fresh sphere, request and result per query, as a caller checking one pose does; none of
// them allocates unless a contact is recorded.
bool FclSphereChecker::collides(const double* p, double r) const {
  const fcl::Sphere<double> sphere(r);
  const fcl::CollisionRequest<double> request;  // num_max_contacts 1, no contact points
  fcl::CollisionResult<double> result;
  fcl::collide(&geometry_->octree, geometry_->identity, &sphere, Geometry::at(p), request, result);
  return result.isCollision();
}

double FclSphereChecker::clearance(const double* p, double r) const {
  const fcl::Sphere<double> sphere(r);
  const fcl::DistanceRequest<double> request;  // exact: rel_err = abs_err = 0
  fcl::DistanceResult<double> result;
  return fcl::distance(&geometry_->octree, geometry_->identity, &sphere, Geometry::at(p), request, result);
}

size_t FclSphereChecker::wrapperBytes() const { return sizeof(fcl::OcTree<double>); }

}  // namespace eodm::bench
