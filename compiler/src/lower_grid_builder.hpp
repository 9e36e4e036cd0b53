// The TopLower section of a map image (docs/format.md, "TopLower"): the top grid refined as far
// as format::kTopLowerBudget bytes and the size of TopCells allow, one byte per cell, the least L1 distance from the cell
// to any obstacle box in bound units, capped at 255. A collision check reads it first.
#pragma once

#include "box_index.hpp"
#include "compiled_map.hpp"

namespace eodmc {

// Sets topLowerLevels and topLower from the grid chooseGrid() set, the boxes of `index` and
// boundShift, on `threads` workers (0: every core); the bytes do not depend on the count.
template <int D>
void buildLowerGrid(const BoxIndex<D>& index, int threads, CompiledMap& image);

}  // namespace eodmc
