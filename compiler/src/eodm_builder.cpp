#include "eodmc/eodm_builder.hpp"

#include <algorithm>
#include <chrono>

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

// The top table names, for each of the 2^(d*T) top cells, the leaf holding its first voxel.
// T is chosen so the table has about as many entries as there are leaves (at most 2^18).
void buildTopTable(MapImage& image) {
  const int d = image.dimension;
  const uint64_t n = image.leaves.size();
  int t = 0;
  while (t < image.levels && (uint64_t{1} << (d * (t + 1))) <= n && d * (t + 1) <= 18) ++t;
  image.topLevels = t;
  const uint64_t cells = uint64_t{1} << (d * t);
  const int shift = d * (image.levels - t);
  image.topTable.resize(cells + 1);
  uint64_t leaf = 0;
  for (uint64_t c = 0; c < cells; ++c) {
    const uint64_t code = c << shift;
    while (leaf + 1 < n && (image.leaves[leaf + 1].key & fmt::kCodeMask) <= code) ++leaf;
    image.topTable[c] = static_cast<uint32_t>(leaf);
  }
  image.topTable[cells] = static_cast<uint32_t>(n - 1);
}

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
void buildLeafEntries(const LeafSet& leaves, MapImage& image, BuildStats& stats) {
  auto t0 = Clock::now();
  BoxIndex<D> index(mergeBlackLeaves<D>(leaves));
  stats.obstacleBoxes = index.boxes().size();
  stats.mergeSeconds = seconds(t0);
  t0 = Clock::now();

  const int shift = image.boundShift;
  FunctionStore store;
  RegionBuilder builder(store);
  std::vector<WeightedBox<D - 1>> candidates;
  for (const Leaf& leaf : leaves.leaves) {
    fmt::LeafEntry entry{leaf.morton, static_cast<uint32_t>(image.faces.size()), 0, 0};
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
    entry.key |= kept << fmt::kFaceCountShift;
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

MapImage buildEodm(const LeafSet& leaves, const NodeList& input, BuildStats* statsOut) {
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
  if (leaves.dimension == 2) buildLeafEntries<2>(leaves, image, stats);
  else buildLeafEntries<3>(leaves, image, stats);
  buildTopTable(image);
  return image;
}

MapImage buildEodm(const NodeList& input, BuildStats* stats) {
  auto t0 = Clock::now();
  const LeafSet leaves = buildOctree(input);
  if (stats) stats->octreeSeconds = seconds(t0);
  return buildEodm(leaves, input, stats);
}

}  // namespace eodmc
