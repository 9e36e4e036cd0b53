#include "octomap_sphere_checker.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <utility>

namespace eodm::bench {

OctomapSphereChecker::OctomapSphereChecker(std::shared_ptr<const octomap::OcTree> tree) : tree_(std::move(tree)) {}

bool OctomapSphereChecker::occupied(const double* p) const {
  const octomap::OcTreeNode* node = tree_->search(p[0], p[1], p[2]);
  return node != nullptr && tree_->isNodeOccupied(node);
}

bool OctomapSphereChecker::collides(const double* p, double r) const {
  // The bounding box as keys computed in double (the point3d overload would round p +- r to
  // float first); coordToKey floors, so a ball that only touches a voxel face still reaches it.
  octomap::OcTreeKey lo, hi;
  for (int a = 0; a < 3; ++a) {
    lo[a] = tree_->coordToKey(p[a] - r);
    hi[a] = tree_->coordToKey(p[a] + r);
  }
  const double r2 = r * r;
  for (auto it = tree_->begin_leafs_bbx(lo, hi), end = tree_->end_leafs_bbx(); it != end; ++it) {
    if (!tree_->isNodeOccupied(*it)) continue;
    // Squared Euclidean distance from p to the leaf's closed box [centre - h, centre + h].
    const double h = it.getSize() / 2, c[3] = {it.getX(), it.getY(), it.getZ()};
    double s = 0;
    for (int a = 0; a < 3; ++a) {
      const double d = std::max(0.0, std::fabs(p[a] - c[a]) - h);
      s += d * d;
    }
    if (s <= r2) return true;
  }
  return false;
}

size_t OctomapSphereChecker::memoryBytes() const { return tree_->memoryUsage(); }

bool OctomapSphereChecker::writeBinary(const std::string& path) const { return tree_->writeBinaryConst(path); }

}  // namespace eodm::bench
