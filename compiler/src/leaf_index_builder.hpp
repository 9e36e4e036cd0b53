// The leaf index of a map image (docs/format.md, "TopCells" and "IndexBlocks"): a top table of
// about as many cells as nodes (at most 2^24) over a grid around the extent, refined by blocks of 2^d sub-cells wherever a cell
// is not tiled by equal nodes, so that a lookup is a few table reads and arithmetic, never a
// search. Each top cell also carries the smallest lower bound of the nodes it meets
// (docs/math.md §4 one level up).
#pragma once

#include <cstdint>

#include "compiled_map.hpp"

namespace eodmc {

class LeafIndexBuilder {
 public:
  explicit LeafIndexBuilder(CompiledMap& image) : m_(image), d_(image.dimension) {}

  // Chooses the top grid before the nodes exist: the finest top table of about `nodes` cells (at
  // most 2^24) whose cells cover the voxel box [lo, hi). Sets topLevels, topLo and topDims.
  static void chooseGrid(CompiledMap& image, const uint32_t* lo, const uint32_t* hi, uint64_t nodes);

  // Fills topCells and indexBlocks from nodes and places, over the grid chooseGrid() set: every
  // node meeting the grid must be there.
  void build();

 private:
  uint64_t nodeAt(uint64_t code) const;  // index of the node holding `code`
  // The index entry of the cell of height h starting at `code`; `nodeHeight` receives the
  // height of the nodes a run entry names.
  uint32_t entryFor(uint64_t code, int h, uint8_t& nodeHeight);

  CompiledMap& m_;
  int d_;
};

}  // namespace eodmc
