#include "eodmc/eodm_builder.hpp"

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <string>

#include "eodm/format.hpp"
#include "eodm/morton.hpp"
#include "eodmc/black_box_merger.hpp"
#include "eodmc/box_index.hpp"
#include "eodmc/region_builder.hpp"
#include "eodmc/white_leaf_encoder.hpp"

namespace eodmc {

namespace fmt = eodm::format;

namespace {

using Clock = std::chrono::steady_clock;
double seconds(Clock::time_point since) { return std::chrono::duration<double>(Clock::now() - since).count(); }

// The leaf index: a top table of about as many cells as leaves (at most 2^24), refined by
// blocks of 2^d sub-cells wherever a cell is not tiled by equal leaves, so a lookup is a few
// table reads and arithmetic, never a search. Each top cell also carries
// the smallest lower bound of the leaves it meets (Fact 4 one level up).
class LeafIndexBuilder {
 public:
  explicit LeafIndexBuilder(MapImage& image) : m_(image), d_(image.dimension) {}

  void build() {
    const uint64_t n = m_.leaves.size();
    int t = 0;
    while (t < m_.levels && (uint64_t{1} << (d_ * (t + 1))) <= n && d_ * (t + 1) <= 24) ++t;
    m_.topLevels = t;
    const uint64_t cells = uint64_t{1} << (d_ * t);
    m_.topCells.assign(cells, {});
    const int h = m_.levels - t;
    for (uint64_t c = 0; c < cells; ++c) {
      const uint64_t code = c << (d_ * h);
      fmt::TopCell& cell = m_.topCells[c];
      cell.index = entryFor(code, h);
      const uint64_t first = leafAt(code), last = leafAt(code + (uint64_t{1} << (d_ * h)) - 1);
      uint16_t lower = fmt::kUnbounded;
      for (uint64_t i = first; i <= last; ++i)
        lower = std::min(lower, (m_.leaves[i].key & fmt::kBlackBit) ? uint16_t{0} : m_.leaves[i].lower);
      cell.lower = lower;
      cell.flags = (first == last && (m_.leaves[first].key & fmt::kBlackBit)) ? fmt::kCellBlack : 0;
    }
  }

 private:
  uint64_t leafAt(uint64_t code) const {  // index of the leaf holding `code`
    auto it = std::upper_bound(m_.leaves.begin(), m_.leaves.end(), code,
                               [](uint64_t c, const fmt::LeafEntry& e) { return c < (e.key & fmt::kCodeMask); });
    return static_cast<uint64_t>(it - m_.leaves.begin()) - 1;
  }

  // The index entry of the cell of height h starting at `code`.
  uint32_t entryFor(uint64_t code, int h) {
    const uint64_t first = leafAt(code);
    const uint64_t last = leafAt(code + (uint64_t{1} << (d_ * h)) - 1);
    // Tiled by 2^(d*j) leaves of height h - j?
    const int height = (m_.leaves[first].key >> fmt::kHeightShift) & 31;
    const int j = height >= h ? 0 : h - height;
    if (j <= 7 && last - first + 1 == (uint64_t{1} << (d_ * j))) {
      bool equal = true;
      for (uint64_t i = first; i <= last && equal; ++i) equal = int((m_.leaves[i].key >> fmt::kHeightShift) & 31) == height;
      if (equal) return static_cast<uint32_t>(first | (uint64_t(j) << fmt::kIndexSplitShift));
    }
    const size_t at = m_.indexBlocks.size();
    m_.indexBlocks.resize(at + (size_t{1} << d_));
    for (uint64_t c = 0; c < (uint64_t{1} << d_); ++c) {
      const uint32_t e = entryFor(code + (c << (d_ * (h - 1))), h - 1);
      m_.indexBlocks[at + c] = e;
    }
    return fmt::kIndexBlock | static_cast<uint32_t>(at >> d_);
  }

  MapImage& m_;
  int d_;
};

template <int D>
void buildLeafEntries(const LeafSet& leaves, const BuildOptions& options, MapImage& image, BuildStats& stats) {
  auto t0 = Clock::now();
  BoxIndex<D> index(mergeBlackLeaves<D>(leaves));
  stats.obstacleBoxes = index.boxes().size();
  stats.mergeSeconds = seconds(t0);
  t0 = Clock::now();
  for (const Box<D>& b : index.boxes()) {
    image.boxes.insert(image.boxes.end(), b.lo, b.lo + D);
    image.boxes.insert(image.boxes.end(), b.hi, b.hi + D);
  }
  FunctionStore store;
  WhiteLeafEncoder<D> encoder(index, options, image, store, stats);
  for (const Leaf& leaf : leaves.leaves) {
    if (leaf.black) {
      image.leaves.push_back({leaf.morton | (uint64_t{leaf.height} << fmt::kHeightShift) | fmt::kBlackBit, 0, 0, 0});
      continue;
    }
    uint32_t base[D];
    eodm::morton::decode<D>(leaf.morton, base);
    encoder.encode(base, leaf.height);
  }
  image.cell1 = std::move(store.cell1);
  image.inner1 = std::move(store.inner1);
  image.cell2 = std::move(store.cell2);
  image.inner2 = std::move(store.inner2);
  stats.facesSeconds = seconds(t0);
}

}  // namespace

MapImage buildEodm(const LeafSet& leaves, const NodeList& input, BuildStats* statsOut, const BuildOptions& options) {
  BuildStats local;
  BuildStats& stats = statsOut ? *statsOut : local;
  MapImage image;
  image.dimension = leaves.dimension;
  image.levels = leaves.levels;
  for (int a = 0; a < 3; ++a) image.origin[a] = input.origin[a];
  image.voxelSize = input.voxelSize;
  image.sourceFlags = input.sourceFlags;
  image.occupiedThreshold = input.occupiedThreshold;
  image.blackCount = leaves.blackCount;
  image.boundShift = fmt::boundShiftFor(leaves.dimension, leaves.levels);
  image.leaves.reserve(leaves.leaves.size());
  if (leaves.dimension == 2) buildLeafEntries<2>(leaves, options, image, stats);
  else buildLeafEntries<3>(leaves, options, image, stats);
  if (image.leaves.size() > fmt::kMaxLeaves)
    throw std::runtime_error("the map has " + std::to_string(image.leaves.size()) +
                             " leaves; the .eodm format holds at most 2^28");
  LeafIndexBuilder(image).build();
  return image;
}

MapImage buildEodm(const NodeList& input, BuildStats* stats, const BuildOptions& options) {
  auto t0 = Clock::now();
  const LeafSet leaves = buildOctree(input);
  if (stats) stats->octreeSeconds = seconds(t0);
  return buildEodm(leaves, input, stats, options);
}

}  // namespace eodmc
