// DynamicEDT3D (libdynamicedt3d-dev) as its users run it: a DynamicEDTOctomap over the box
// world's OcTree (box_world_octree.hpp), the whole world as its bounding box, unknown space free.
//   distance(p)     getDistance: the Euclidean distance from the centre of p's voxel to the
//                   centre of the nearest occupied voxel (0 inside one), in voxels. Not the
//                   distance from p to the obstacles: for the true distance d(p),
//                   distance(p) - sqrt(3) <= d(p) <= distance(p) + sqrt(3)/2.
//   collides(p, r)  distance(p) <= r, the check this map offers. Outside the world the library
//                   answers -1, so that is a collision, as eodm::Map::collides says there.
// Distances are clamped: for maxDistance m the library keeps centre distances below
// floor(m) + 1 voxels and reports floor(m) + 1 for everything farther (clampDistance()). The
// default m = 3 clamps at 4, above the largest r the benchmarks ask (2), so the clamp never
// decides a collision; a larger m costs build time, not memory.
// The ball is Euclidean; EODM's is L1 (eodm.hpp).
#pragma once

#include <cstddef>
#include <memory>

namespace octomap {
class OcTree;
}

namespace eodm::bench {

class DynamicEdtChecker {
 public:
  static constexpr float kDefaultMaxDistance = 3.0f;

  // Builds the distance map (constructor and update(): the build time). The tree is not
  // const because DynamicEDTOctomap switches on its change detection; it must outlive this.
  DynamicEdtChecker(std::shared_ptr<octomap::OcTree> tree, int levels, float maxDistance = kDefaultMaxDistance);
  ~DynamicEdtChecker();
  DynamicEdtChecker(DynamicEdtChecker&&) noexcept;
  DynamicEdtChecker& operator=(DynamicEdtChecker&&) noexcept;

  float distance(const double* p) const;
  bool collides(const double* p, double r) const { return distance(p) <= r; }
  float clampDistance() const;

  // An estimate from the grid's sizes: one DynamicEDT3D::dataCell per voxel of the bounding box
  // plus the row and plane pointer arrays of its dataCell*** layout. Leaves out the allocator's
  // overhead (one heap block per row), the build's queues, and the OcTree it was built from.
  size_t gridBytes() const;

 private:
  struct Map;
  std::unique_ptr<Map> map_;
};

}  // namespace eodm::bench
