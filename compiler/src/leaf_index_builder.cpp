#include "leaf_index_builder.hpp"

#include <algorithm>

#include "eodm/format.hpp"
#include "eodm/morton.hpp"

namespace eodmc {

namespace fmt = eodm::format;

namespace {

// The grid's cells per axis at top level t: those meeting [lo, hi).
uint64_t gridCells(int d, int levels, int t, const uint32_t* lo, const uint32_t* hi, uint32_t* first, uint32_t* dims) {
  const int shift = levels - t;
  uint64_t cells = 1;
  for (int a = 0; a < 3; ++a) {
    first[a] = a < d ? lo[a] >> shift : 0;
    dims[a] = a < d ? ((hi[a] - 1) >> shift) - first[a] + 1 : 1;
    cells *= dims[a];
  }
  return cells;
}

}  // namespace

void LeafIndexBuilder::chooseGrid(CompiledMap& m, const uint32_t* lo, const uint32_t* hi, uint64_t nodes) {
  const int d = m.dimension;
  int t = 0;
  uint32_t first[3], dims[3];
  // Finer while the table stays no larger than the nodes (and 2^24 cells), within the readers'
  // bound (fmt::kMaxGridBits), which a small extent in a large world would otherwise pass.
  while (t < m.levels && (t + 1) * d <= fmt::kMaxGridBits &&
         gridCells(d, m.levels, t + 1, lo, hi, first, dims) <= std::max<uint64_t>(nodes, 1) &&
         gridCells(d, m.levels, t + 1, lo, hi, first, dims) <= (uint64_t{1} << 24))
    ++t;
  m.topLevels = t;
  gridCells(d, m.levels, t, lo, hi, m.topLo, m.topDims);
}

void LeafIndexBuilder::build() {
  m_.indexBlocks.clear();
  const uint64_t cells = uint64_t{m_.topDims[0]} * m_.topDims[1] * m_.topDims[2];
  m_.topCells.assign(cells, {});
  const int h = m_.levels - m_.topLevels;
  for (uint64_t c = 0; c < cells; ++c) {
    // Row-major, axis 0 fastest (format::topCellIndex).
    uint32_t base[3];
    fmt::gridCellBase(c, 3, m_.topLo, m_.topDims, h, base);
    const uint64_t code = d_ == 2 ? eodm::morton::encode<2>(base) : eodm::morton::encode<3>(base);
    fmt::TopCell& cell = m_.topCells[c];
    cell.index = entryFor(code, h, cell.nodeHeight);
    if (cell.index & fmt::kIndexBlock) cell.nodeHeight = 0;
    const uint64_t first = nodeAt(code), last = nodeAt(code + (uint64_t{1} << (d_ * h)) - 1);
    cell.lower = fmt::kUnbounded;
    for (uint64_t i = first; i <= last; ++i) {
      const fmt::NodeRecord& r = m_.nodes[i];
      cell.lower = std::min(cell.lower, fmt::nodeLowerBound(r, r.kind() == fmt::NodeKind::Brick ? &m_.bricks[r.item()] : nullptr));
    }
    cell.flags = (first == last && m_.nodes[first].black()) ? fmt::kCellBlack : 0;
  }
}

uint64_t LeafIndexBuilder::nodeAt(uint64_t code) const {
  auto it = std::upper_bound(m_.places.begin(), m_.places.end(), code,
                             [](uint64_t c, const NodePlace& p) { return c < p.code; });
  return static_cast<uint64_t>(it - m_.places.begin()) - 1;
}

uint32_t LeafIndexBuilder::entryFor(uint64_t code, int h, uint8_t& nodeHeight) {
  const uint64_t first = nodeAt(code);
  const uint64_t last = nodeAt(code + (uint64_t{1} << (d_ * h)) - 1);
  // Tiled by 2^(d*j) nodes of height h - j (j = 0: inside one node, perhaps a larger one)?
  const int height = m_.places[first].height;
  const int j = height >= h ? 0 : h - height;
  if (j <= 7 && last - first + 1 == (uint64_t{1} << (d_ * j))) {
    bool equal = true;
    for (uint64_t i = first; i <= last && equal; ++i) equal = m_.places[i].height == height;
    if (equal) {
      nodeHeight = static_cast<uint8_t>(height);
      return static_cast<uint32_t>(first | (uint64_t(j) << fmt::kIndexSplitShift));
    }
  }
  const size_t at = m_.indexBlocks.size();
  m_.indexBlocks.resize(at + (size_t{1} << d_));
  for (uint64_t c = 0; c < (uint64_t{1} << d_); ++c) {
    uint8_t ignored;
    const uint32_t e = entryFor(code + (c << (d_ * (h - 1))), h - 1, ignored);
    m_.indexBlocks[at + c] = e;
  }
  return fmt::kIndexBlock | static_cast<uint32_t>(at >> d_);
}

}  // namespace eodmc
