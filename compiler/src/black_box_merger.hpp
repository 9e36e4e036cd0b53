// Turns the black leaves into fewer, larger boxes with the same union.
//
// A box whose coordinates are odd is cut by the octree into a skin of unit voxels; seen from a
// face separator, that skin would be thousands of tiny projections of one height. Merging
// neighbours with equal cross-sections along each axis in turn restores large faces, so the
// face functions get one cell where the leaves would give thousands. Boxes stay disjoint.
#pragma once

#include <vector>

#include "box.hpp"
#include "octree.hpp"

namespace eodmc {

template <int D>
std::vector<Box<D>> mergeBlackLeaves(const LeafSet& leaves);

}  // namespace eodmc
