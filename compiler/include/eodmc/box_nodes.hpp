// The octree nodes that tile an integer box, for generated maps (tests, benchmarks, bench maps).
// A cover from the root visits only nodes that straddle the box's surface: O(surface) work.
#pragma once

#include <cstdint>

#include "eodmc/node_list.hpp"

namespace eodmc {

// Appends the maximal octree nodes inside the voxel box [lo, hi) to list.nodes.
void appendBoxNodes(NodeList& list, const uint32_t* lo, const uint32_t* hi);

// Makes the world outside list.extent black (nothing without an extent): the padding of a map
// whose unknown space is occupied, as slabs, at most two per axis.
void appendPaddingNodes(NodeList& list);

}  // namespace eodmc
