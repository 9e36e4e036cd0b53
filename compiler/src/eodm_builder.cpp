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

int32_t stored(int64_t v) { return v >= kFar ? fmt::kInfinity : static_cast<int32_t>(v); }

// The top table names, for each of the 2^(d*T) top cells, the leaf holding its first voxel.
// T is chosen so the table has about as many entries as there are leaves (at most 2^18).
void buildTopTable(MapImage& image) {
  const int d = image.dimension;
  const uint64_t n = image.leafCodes.size();
  int t = 0;
  while (t < image.levels && (uint64_t{1} << (d * (t + 1))) <= n && d * (t + 1) <= 18) ++t;
  image.topLevels = t;
  const uint64_t cells = uint64_t{1} << (d * t);
  const int shift = d * (image.levels - t);
  image.topTable.resize(cells + 1);
  uint64_t leaf = 0;
  for (uint64_t c = 0; c < cells; ++c) {
    const uint64_t code = c << shift;
    while (leaf + 1 < n && image.leafCodes[leaf + 1] <= code) ++leaf;
    image.topTable[c] = static_cast<uint32_t>(leaf);
  }
  image.topTable[cells] = static_cast<uint32_t>(n - 1);
}

template <int D>
void buildWhiteRecords(const LeafSet& leaves, MapImage& image, BuildStats& stats) {
  auto t0 = Clock::now();
  BoxIndex<D> index(mergeBlackLeaves<D>(leaves));
  stats.obstacleBoxes = index.boxes().size();
  stats.mergeSeconds = seconds(t0);
  t0 = Clock::now();

  FunctionStore store;
  RegionBuilder builder(store);
  std::vector<WeightedBox<D - 1>> candidates;
  fmt::WhiteRecord<D> rec;
  for (const Leaf& leaf : leaves.leaves) {
    if (leaf.black) {
      image.leafRefs.push_back(fmt::kBlackLeaf);
      continue;
    }
    image.leafRefs.push_back(static_cast<uint32_t>(image.white.size() / (sizeof rec / 4)));
    uint32_t base[D];
    eodm::morton::decode<D>(leaf.morton, base);
    const int64_t s = int64_t{1} << leaf.height;  // voxels; also the centre offset in half voxels
    int64_t centre[D];
    for (int a = 0; a < D; ++a) centre[a] = 2 * int64_t{base[a]} + s;
    const int64_t dc = index.nearest(centre);
    rec.centreDistance = stored(dc);
    int64_t lower = dc;
    for (int f = 0; f < 2 * D; ++f) {
      rec.faceRef[f] = fmt::kNoRef;
      rec.faceMin[f] = fmt::kInfinity;
      if (dc >= kFar) continue;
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
      anchor.base = dc + s;  // U(q) = d(centre) + L1(q - centre) on the face
      for (int x = 0, k = 0; x < D; ++x)
        if (x != a) faceLo[k] = 2 * int64_t{base[x]}, anchor.point[k] = centre[x], ++k;
      const BuiltFunction fn = builder.build<D - 1>(faceLo, 2 * s, candidates, kFar, &anchor);
      rec.faceRef[f] = fn.ref;
      rec.faceMin[f] = stored(fn.min);
      lower = std::min(lower, fn.min);
      if (fn.ref == fmt::kNoRef) ++stats.facesPruned;
      else ++stats.facesStored;
    }
    rec.lowerBound = stored(lower);
    const int32_t* words = reinterpret_cast<const int32_t*>(&rec);
    image.white.insert(image.white.end(), words, words + sizeof rec / 4);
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
  image.leafCodes.reserve(leaves.leaves.size());
  for (const Leaf& l : leaves.leaves) image.leafCodes.push_back(l.morton);
  image.leafRefs.reserve(leaves.leaves.size());
  if (leaves.dimension == 2) buildWhiteRecords<2>(leaves, image, stats);
  else buildWhiteRecords<3>(leaves, image, stats);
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
