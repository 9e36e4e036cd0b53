// Normalising a black-node list into the canonical quadtree/octree: the union of the nodes,
// with children of one colour merged, as leaves (white and black) in locational-code order.
//
// A node of height h (edge 2^h voxels) is an aligned run of 2^(d*h) Morton codes, so the black
// set is a union of code ranges. Merging overlapping and adjacent ranges and splitting every
// black and white range greedily into the largest aligned blocks gives exactly the leaves of
// the canonical tree (each block's parent straddles a range end). The cost follows the number
// of nodes, never the world's volume.
#pragma once

#include <cstdint>
#include <vector>

#include "eodmc/node_list.hpp"

namespace eodmc {

struct Leaf {
  uint64_t morton;  // base voxel code
  uint8_t height;   // edge length is 2^height voxels
  bool black;
};

struct LeafSet {
  int dimension = 0;
  int levels = 0;
  std::vector<Leaf> leaves;  // sorted by morton, tiling the world
  uint64_t blackCount = 0;

  uint64_t whiteCount() const { return leaves.size() - blackCount; }
};

LeafSet buildOctree(const NodeList& input);

}  // namespace eodmc
