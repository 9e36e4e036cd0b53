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

// Fact 4's bounds as stored: the centre distance rounded up (it serves as an upper bound, and
// the faces are pruned against exactly this value), the lower bound rounded down.
uint16_t roundedUp(int64_t v, int shift) {
  if (v >= kFar) return fmt::kUnbounded;
  return static_cast<uint16_t>((v + (int64_t{1} << shift) - 1) >> shift);
}
uint16_t roundedDown(int64_t v, int shift) {
  if (v >= kFar) return fmt::kUnbounded;
  return static_cast<uint16_t>(std::min<int64_t>(v >> shift, fmt::kUnbounded));
}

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
  const int shift = image.boundShift;
  const size_t maxList = std::min<uint32_t>(options.maxListLength, fmt::kCountMask);
  FunctionStore store;
  std::vector<uint32_t> list;
  RegionBuilder builder(store);
  std::vector<WeightedBox<D - 1>> candidates;
  for (const Leaf& leaf : leaves.leaves) {
    fmt::LeafEntry entry{leaf.morton | (uint64_t{leaf.height} << fmt::kHeightShift),
                         static_cast<uint32_t>(image.faces.size()), 0, 0};
    if (leaf.black) {
      entry.key |= fmt::kBlackBit;
      image.leaves.push_back(entry);
      continue;
    }
    uint32_t base[D];
    eodm::morton::decode<D>(leaf.morton, base);
    const int64_t s = int64_t{1} << leaf.height;  // voxels; also the centre offset in half voxels
    int64_t centre[D];
    for (int a = 0; a < D; ++a) centre[a] = 2 * int64_t{base[a]} + s;
    const int64_t exact = index.nearest(centre);
    entry.centre = roundedUp(exact, shift);
    // The runtime's upper bound U(p) = dc + L1(p - centre) uses the rounded value; prune with it.
    const int64_t dc = exact >= kFar ? kFar : int64_t{entry.centre} << shift;
    int64_t lower = exact;
    // Fact 6: near obstacles a short list of boxes is exact and cheaper than face functions.
    // Every point's nearest box is within U(p) <= dc + D*s/2 voxels (dc + D*s half voxels).
    if (dc < kFar && options.maxListLength > 0) {
      int64_t lo[D], hi[D];
      for (int a = 0; a < D; ++a) lo[a] = 2 * int64_t{base[a]}, hi[a] = lo[a] + 2 * s;
      list.clear();
      index.within(lo, hi, dc + D * s, [&](uint32_t i) {
        list.push_back(i);
        return list.size() <= maxList;
      });
      if (list.size() <= maxList) {
        entry.first = static_cast<uint32_t>(image.lists.size());
        entry.key |= fmt::kListBit | (uint64_t{list.size()} << fmt::kCountShift);
        lower = kFar;
        for (uint32_t i : list) {
          const Box<D>& b = index.boxes()[i];
          int64_t blo[D], bhi[D];
          for (int a = 0; a < D; ++a) blo[a] = 2 * int64_t{b.lo[a]}, bhi[a] = 2 * int64_t{b.hi[a]};
          lower = std::min(lower, l1BoxBox<D>(lo, hi, blo, bhi));
        }
        if (list.size() == 1) entry.first = list[0];
        else image.lists.insert(image.lists.end(), list.begin(), list.end());
        entry.lower = roundedDown(lower, shift);
        image.leaves.push_back(entry);
        ++stats.listLeaves;
        continue;
      }
    }
    uint64_t kept = 0;
    for (int f = 0; f < 2 * D && dc < kFar; ++f) {
      const int a = f >> 1;
      const bool upper = f & 1;
      const int32_t plane = static_cast<int32_t>(base[a] + (upper ? s : 0));
      int64_t faceCentre[D];
      std::copy(centre, centre + D, faceCentre);
      faceCentre[a] = 2 * int64_t{plane};
      // Fact 5 with the leaf's own bound: only boxes this close can be nearest on the face.
      const int64_t radius = dc + s + 2 * (D - 1) * s;
      candidates.clear();
      index.beyond(faceCentre, radius, a, upper, plane, [&](const Box<D>& b) {
        WeightedBox<D - 1> w;
        w.w = upper ? 2 * int64_t{b.lo[a] - plane} : 2 * int64_t{plane - b.hi[a]};
        for (int x = 0, k = 0; x < D; ++x)
          if (x != a) w.lo[k] = 2 * int64_t{b.lo[x]}, w.hi[k] = 2 * int64_t{b.hi[x]}, ++k;
        candidates.push_back(w);
      });
      int64_t faceLo[D - 1];
      Anchor<D - 1> anchor;
      anchor.base = dc + s;  // U(q) = dc + L1(q - centre) on the face
      for (int x = 0, k = 0; x < D; ++x)
        if (x != a) faceLo[k] = 2 * int64_t{base[x]}, anchor.point[k] = centre[x], ++k;
      const BuiltFunction fn = builder.build<D - 1>(faceLo, 2 * s, candidates, kFar, &anchor);
      if (fn.ref == fmt::kNoRef) {
        ++stats.facesPruned;
        continue;
      }
      ++stats.facesStored;
      ++kept;
      lower = std::min(lower, fn.min);
      const uint32_t min = static_cast<uint32_t>(std::min<int64_t>(fn.min, fmt::kMaxFaceMin));
      image.faces.push_back({fn.ref, (min << 3) | static_cast<uint32_t>(f)});
    }
    entry.key |= kept << fmt::kCountShift;
    entry.lower = roundedDown(lower, shift);
    image.leaves.push_back(entry);
  }
  image.cell1 = std::move(store.cell1);
  image.inner1 = std::move(store.inner1);
  image.cell2 = std::move(store.cell2);
  image.inner2 = std::move(store.inner2);
  stats.facesSeconds = seconds(t0);
}

}  // namespace

MapImage buildEodm(const LeafSet& leaves, const NodeList& input, BuildStats* statsOut, const BuildOptions& options) {
  if (leaves.leaves.size() > fmt::kMaxLeaves)
    throw std::runtime_error("the map has " + std::to_string(leaves.leaves.size()) +
                             " octree leaves; the .eodm format holds at most 2^28");
  BuildStats local;
  BuildStats& stats = statsOut ? *statsOut : local;
  MapImage image;
  image.dimension = leaves.dimension;
  image.levels = leaves.levels;
  for (int a = 0; a < 3; ++a) image.origin[a] = input.origin[a];
  image.voxelSize = input.voxelSize;
  image.blackCount = leaves.blackCount;
  image.boundShift = fmt::boundShiftFor(leaves.dimension, leaves.levels);
  image.leaves.reserve(leaves.leaves.size());
  if (leaves.dimension == 2) buildLeafEntries<2>(leaves, options, image, stats);
  else buildLeafEntries<3>(leaves, options, image, stats);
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
