#include "box_world_octree.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cstdint>
#include <stdexcept>

namespace eodm::bench {

namespace {

constexpr int kKeyBits = 16;                        // OctoMap's tree depth
constexpr octomap::key_type kWorldKey = 1u << 15;  // the key of coordinate 0 (tree_max_val)

struct Cube {
  uint32_t lo[3];
  uint32_t size;
};

bool meets(const VoxelBox& b, const Cube& c) {
  for (int a = 0; a < 3; ++a)
    if (b.hi[a] <= c.lo[a] || b.lo[a] >= c.lo[a] + c.size) return false;
  return true;
}

bool covers(const VoxelBox& b, const Cube& c) {
  for (int a = 0; a < 3; ++a)
    if (b.lo[a] > c.lo[a] || b.hi[a] < c.lo[a] + c.size) return false;
  return true;
}

class NodeFiller {
 public:
  NodeFiller(octomap::OcTree& tree, const std::vector<VoxelBox>& boxes, FreeSpace freeSpace)
      : tree_(tree),
        boxes_(boxes),
        freeSpace_(freeSpace),
        occupied_(tree.getClampingThresMaxLog()),
        free_(tree.getClampingThresMinLog()) {}

  // Makes `node`, the cube `cube`, hold exactly the voxels of the boxes in `meeting` (those that
  // meet the cube in a volume), as a pruned subtree. A node may arrive with children (the path
  // OctoMap made to create the root): those are filled like the rest, then pruned.
  void fill(octomap::OcTreeNode* node, const Cube& cube, const std::vector<uint32_t>& meeting) {
    const bool covered =
        std::any_of(meeting.begin(), meeting.end(), [&](uint32_t i) { return covers(boxes_[i], cube); });
    if (!tree_.nodeHasChildren(node) && (covered || meeting.empty())) {
      node->setLogOdds(covered ? occupied_ : free_);
      return;
    }
    const uint32_t half = cube.size / 2;
    std::vector<uint32_t> childMeeting;
    for (unsigned i = 0; i < 8; ++i) {  // OctoMap's child index: bit 0 x, bit 1 y, bit 2 z
      Cube child{{cube.lo[0] + (i & 1 ? half : 0), cube.lo[1] + (i & 2 ? half : 0), cube.lo[2] + (i & 4 ? half : 0)},
                 half};
      childMeeting.clear();
      for (uint32_t b : meeting)
        if (meets(boxes_[b], child)) childMeeting.push_back(b);
      const bool exists = tree_.nodeChildExists(node, i);
      if (!exists && childMeeting.empty() && freeSpace_ == FreeSpace::Unknown) continue;
      fill(exists ? tree_.getNodeChild(node, i) : tree_.createNodeChild(node, i), child, childMeeting);
    }
    // Bottom-up, so a node whose eight children ended up equal leaves becomes one leaf.
    if (!tree_.pruneNode(node)) node->updateOccupancyChildren();
  }

 private:
  octomap::OcTree& tree_;
  const std::vector<VoxelBox>& boxes_;
  FreeSpace freeSpace_;
  float occupied_, free_;
};

}  // namespace

std::shared_ptr<octomap::OcTree> buildBoxWorldOcTree(int levels, const std::vector<VoxelBox>& boxes,
                                                     FreeSpace freeSpace) {
  if (levels < 1 || levels > kKeyBits - 1)
    throw std::invalid_argument("buildBoxWorldOcTree: levels must be in [1, 15] (the world starts at key 2^15)");
  const uint32_t n = 1u << levels;
  for (const VoxelBox& b : boxes)
    for (int a = 0; a < 3; ++a)
      if (b.lo[a] >= b.hi[a] || b.hi[a] > n) throw std::invalid_argument("buildBoxWorldOcTree: box outside the world");

  auto tree = std::make_shared<octomap::OcTree>(1.0);
  if (boxes.empty() && freeSpace == FreeSpace::Unknown) return tree;  // nothing known: no root

  // OctoMap offers no public way to make a root or a node above the finest depth except by
  // setting a voxel: set one (in a box, so that with unknown free space the path it leaves
  // is needed anyway), then fill the world node that path passes through.
  const uint32_t* seed = boxes.empty() ? nullptr : boxes.front().lo;
  const octomap::OcTreeKey seedKey(kWorldKey + (seed ? seed[0] : 0), kWorldKey + (seed ? seed[1] : 0),
                                   kWorldKey + (seed ? seed[2] : 0));
  tree->setNodeValue(seedKey, tree->getClampingThresMaxLog(), true);
  octomap::OcTreeNode* world = tree->search(seedKey, kKeyBits - levels);

  std::vector<uint32_t> all(boxes.size());
  for (uint32_t i = 0; i < all.size(); ++i) all[i] = i;
  NodeFiller(*tree, boxes, freeSpace).fill(world, Cube{{0, 0, 0}, n}, all);
  tree->updateInnerOccupancy();  // the world node's ancestors, still holding the seed's value
  return tree;
}

}  // namespace eodm::bench
