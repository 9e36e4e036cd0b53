// The octree nodes that tile an integer box, for generated maps (tests, benchmarks, bench maps)
// and for rebuilding a map from its own boxes (map_rebuild.hpp).
// A cover from the root visits only nodes that straddle the box's surface: O(surface) work.
#pragma once

#include <cstdint>

#include "eodmc/node_list.hpp"

namespace eodmc {

// Appends the maximal octree nodes inside the voxel box [lo, hi) to list.nodes; false, and the
// list left holding maxNodes, when they would take it past maxNodes.
bool appendBoxNodes(NodeList& list, const uint32_t* lo, const uint32_t* hi, uint64_t maxNodes = UINT64_MAX);

// How many nodes appendBoxNodes would append for [lo, hi) in a world of 2^levels voxels, without
// storing them; counting stops past maxNodes (the result is then maxNodes + 1).
uint64_t boxNodeCount(int dimension, int levels, const uint32_t* lo, const uint32_t* hi, uint64_t maxNodes);

// Makes the world outside list.extent black (nothing without an extent): the padding of a map
// whose unknown space is occupied, as slabs, at most two per axis.
void appendPaddingNodes(NodeList& list);

}  // namespace eodmc
