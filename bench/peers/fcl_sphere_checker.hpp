// FCL (libfcl-dev 0.7) as MoveIt uses it against an OctoMap: an fcl::OcTree<double> wrapping the
// box world's OcTree (box_world_octree.hpp), queried with an fcl::Sphere<double> of radius r
// placed at p.
//   collides(p, r)  fcl::collide: one contact wanted, no contact points (a yes/no question).
//                   Octree nodes are tested as boxes against the sphere with FCL's exact
//                   sphere-box test; contact counts (FCL rejects only distance^2 > r^2).
//   clearance(p, r) fcl::distance, exact (rel_err = abs_err = 0): the distance from the sphere's
//                   surface to the nearest occupied leaf, d(p) - r when they are apart; FCL
//                   reports -1 (no penetration depth) once they meet, so clearance <= 0 is
//                   the collision test this query gives.
// The sphere is Euclidean; EODM's is L1 (eodm.hpp). FCL's header-heavy types stay in the .cpp.
#pragma once

#include <cstddef>
#include <memory>

namespace octomap {
class OcTree;
}

namespace eodm::bench {

class FclSphereChecker {
 public:
  explicit FclSphereChecker(std::shared_ptr<const octomap::OcTree> tree);
  ~FclSphereChecker();
  FclSphereChecker(FclSphereChecker&&) noexcept;
  FclSphereChecker& operator=(FclSphereChecker&&) noexcept;

  bool collides(const double* p, double r) const;
  double clearance(const double* p, double r) const;

  // What FCL adds to the OcTree it shares: the fcl::OcTree<double> wrapper and nothing else
  // (FCL traverses the OctoMap nodes at query time and builds no structure of its own). The
  // OcTree itself is OctomapSphereChecker::memoryBytes().
  size_t wrapperBytes() const;

 private:
  struct Geometry;
  std::unique_ptr<Geometry> geometry_;
};

}  // namespace eodm::bench
