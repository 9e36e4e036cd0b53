// OctoMap as its users query it, on the box world's OcTree (box_world_octree.hpp):
//   occupied(p)    OcTree::search, the point lookup: is p's voxel occupied? (a sphere of r = 0)
//   collides(p, r) the sphere test a planner has to write over OctoMap: every leaf in the
//                  sphere's bounding box (begin_leafs_bbx), a collision as soon as an occupied
//                  leaf's box meets the closed ball.
// The ball is Euclidean (what OctoMap users mean by a sphere); EODM's is L1 (eodm.hpp), so the
// two answer different questions whenever p's L1 distance lies in (r, sqrt(3) r].
// Unknown space (no node: outside the world, or free space of a FreeSpace::Unknown tree) is free.
#pragma once

#include <cstddef>
#include <memory>
#include <string>

namespace octomap {
class OcTree;
}

namespace eodm::bench {

class OctomapSphereChecker {
 public:
  explicit OctomapSphereChecker(std::shared_ptr<const octomap::OcTree> tree);

  bool occupied(const double* p) const;
  bool collides(const double* p, double r) const;

  // OcTree::memoryUsage(): nodes and child arrays as the library counts them (no allocator
  // overhead; every node is its own heap block).
  size_t memoryBytes() const;

  // The tree as a .bt (writeBinaryConst: the tree is already pruned and at its clamping
  // values, so this is what writeBinary would write), for eodmc, octovis or another process.
  bool writeBinary(const std::string& path) const;

  const std::shared_ptr<const octomap::OcTree>& tree() const { return tree_; }

 private:
  std::shared_ptr<const octomap::OcTree> tree_;
};

}  // namespace eodm::bench
