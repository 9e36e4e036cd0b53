// The peers' map: a box world (random_box_world.hpp) as an octomap::OcTree at resolution 1, so
// that OctoMap, FCL and DynamicEDT3D all read the very map EODM compiles.
//
// Coordinates: voxel i of an axis is OctoMap key 2^15 + i and covers [i, i + 1), so world
// coordinates are EODM's voxel coordinates (origin 0, voxel size 1) with no offset. The world
// is the OcTree node of size 2^levels whose low corner is key 2^15 (levels <= 15); everything
// outside it is unknown (no node).
//
// Free space inside the world is explicit by default: every voxel is either in a box or known
// free, as in a map built from a sensor (ray casting marks free space), so memory and the cost
// of iterating leaves are what users of such maps pay. It also makes the .bt mean the same map
// whatever a reader assumes about unknown space (eodmc --unknown occupied, DynamicEDT3D's
// treatUnknownAsOccupied, FCL's cost mode). FreeSpace::Unknown leaves free space unmapped: the
// smallest tree that holds the obstacles, for memory comparisons; queries answer the same.
//
// Built node by node from the boxes, never voxel by voxel: a cube one box covers is one
// occupied leaf, a cube no box meets one free leaf, and each node is pruned as it is finished
// (OctoMap's own prune() stops at the first depth with nothing to prune). Occupied and free
// leaves hold the clamping bounds, the values a .bt file reads back as.
#pragma once

#include <memory>
#include <vector>

#include "random_box_world.hpp"

namespace octomap {
class OcTree;
}

namespace eodm::bench {

enum class FreeSpace { Explicit, Unknown };

// levels in [1, 15]; boxes in voxels, inside [0, 2^levels)^3.
std::shared_ptr<octomap::OcTree> buildBoxWorldOcTree(int levels, const std::vector<VoxelBox>& boxes,
                                                     FreeSpace freeSpace = FreeSpace::Explicit);

}  // namespace eodm::bench
