// The query path: find the leaf holding the point, then answer from the leaf's bounds (math
// note, Fact 4) or, when they do not decide, from its face functions (Facts 1-3). No
// allocation, no I/O; every index read from the file is clamped to its section.
#include <algorithm>
#include <cmath>
#include <string>

#include "eodm/detail/region_function.hpp"
#include "eodm/eodm.hpp"
#include "eodm/format.hpp"
#include "eodm/morton.hpp"

namespace eodm {

namespace fmt = eodm::format;
static_assert(Map::kMaxLevels == fmt::kMaxLevels, "eodm.hpp's kMaxLevels follows the format");
using detail::halfUnits;
using detail::kInf;

template <int D>
struct QueryEngine {
  const Map& m;

  struct Leaf {
    uint64_t index;
    uint32_t base[D];  // voxel coordinates of the leaf's low corner
    uint32_t size;     // edge length in voxels
  };

  // Converts world coordinates to voxels; false when outside the closed world box or NaN.
  bool toVoxels(const double* p, double* v) const {
    const double n = static_cast<double>(uint32_t{1} << m.levels_);
    for (int a = 0; a < D; ++a) {
      v[a] = (p[a] - m.origin_[a]) * m.invVoxelSize_;
      if (!(v[a] >= 0.0 && v[a] <= n)) return false;  // also false for NaN
    }
    return true;
  }

  const fmt::LeafEntry* entries() const { return static_cast<const fmt::LeafEntry*>(m.leaves_); }

  const fmt::TopCell* topCells() const { return static_cast<const fmt::TopCell*>(m.topCells_); }

  // The voxel holding v (the upper world boundary belongs to the last voxel) and its code.
  uint64_t voxelOf(const double* v, uint32_t* cell) const {
    const uint32_t last = (uint32_t{1} << m.levels_) - 1;
    for (int a = 0; a < D; ++a) cell[a] = std::min(static_cast<uint32_t>(v[a]), last);
    return morton::encode<D>(cell);
  }

  Leaf findLeaf(const double* v) const {
    uint32_t cell[D];
    const uint64_t code = voxelOf(v, cell);
    const int topShift = D * (m.levels_ - m.topLevels_);
    return leafAt(leafIndex(code, topCells()[code >> topShift].index, topShift), cell);
  }

  // The leaf holding `code`, which may come from the file: masked to the world first.
  Leaf leafOf(uint64_t code) const {
    code &= (uint64_t{1} << (D * m.levels_)) - 1;
    uint32_t cell[D];
    morton::decode<D>(code, cell);
    const int topShift = D * (m.levels_ - m.topLevels_);
    return leafAt(leafIndex(code, topCells()[code >> topShift].index, topShift), cell);
  }

  // The leaf at `index`, which holds voxel `cell`: leaves are aligned, so its base is the cell
  // with the low bits cleared.
  Leaf leafAt(uint64_t index, const uint32_t* cell) const {
    Leaf leaf;
    leaf.index = index;
    const uint32_t h = std::min<uint32_t>((entries()[index].key >> fmt::kHeightShift) & 31, m.levels_);
    leaf.size = uint32_t{1} << h;
    for (int a = 0; a < D; ++a) leaf.base[a] = cell[a] & ~(leaf.size - 1);
    return leaf;
  }

  // Descends the radix index from `entry` (the index entry of the cell of `code`, whose voxels
  // are the low `shift` bits of the code) to the leaf holding `code`.
  uint64_t leafIndex(uint64_t code, uint32_t entry, int shift) const {
    while ((entry & fmt::kIndexBlock) && shift >= D) {
      shift -= D;
      const uint64_t block = entry & ~fmt::kIndexBlock;
      entry = block < m.indexBlockCount_ ? m.indexBlocks_[(block << D) + ((code >> shift) & ((1u << D) - 1))] : 0;
    }
    // The cell is tiled by 2^(D*j) equal leaves in code order: the one holding `code` follows
    // from the code's bits.
    const int split = D * std::min<int>((entry >> fmt::kIndexSplitShift) & 7, shift / D);
    const uint64_t offset = (code >> (shift - split)) & ((uint64_t{1} << split) - 1);
    return std::min<uint64_t>((entry & fmt::kIndexLeafMask) + offset, m.leafCount_ - 1);
  }

  detail::RegionTables tables() const {
    return {static_cast<const fmt::Cell1*>(m.cell1_),  m.cell1Count_,
            static_cast<const fmt::Inner1*>(m.inner1_), m.inner1Count_,
            static_cast<const fmt::Cell2*>(m.cell2_),  m.cell2Count_,
            static_cast<const fmt::Inner2*>(m.inner2_), m.inner2Count_};
  }

  // L1 distance from v to the leaf's centre, in voxels.
  static double centreOffset(const Leaf& leaf, const double* v) {
    double s = 0;
    for (int a = 0; a < D; ++a) s += std::fabs(v[a] - (leaf.base[a] + 0.5 * leaf.size));
    return s;
  }

  // Fact 4's bounds at v for a white leaf, in half voxels.
  struct Bounds {
    double upper;  // distance(v) <= upper, and the stored faces give the rest exactly
    double lower;  // distance(v) >= lower
  };
  Bounds bounds(const fmt::LeafEntry& e, const Leaf& leaf, const double* v) const {
    const double offset = 2.0 * centreOffset(leaf, v);
    const double unit = static_cast<double>(1u << m.boundShift_);
    Bounds b;
    if (e.centre == fmt::kUnbounded) {
      b.upper = kInf;
      b.lower = kInf;  // no obstacle anywhere
      return b;
    }
    b.upper = e.centre * unit + offset;
    // Stored rounded up: exact when the unit is one half voxel, otherwise within one unit.
    const double centreLow = m.boundShift_ == 0 ? e.centre : std::max(0, e.centre - 1) * unit;
    b.lower = std::max(centreLow - offset, e.lower * unit);
    return b;
  }

  // The leaf's items: faces (Facts 1-3) or a candidate list of boxes (Fact 6).
  double throughItems(const fmt::LeafEntry& e, const Leaf& leaf, const double* v, double best, double limit,
                      double stopAt) const {
    return (e.key & fmt::kListBit) ? throughList(e, v, best, stopAt) : throughFaces(e, leaf, v, best, limit, stopAt);
  }

  // L1 distance in half voxels from v to box b of the Boxes section (b < boxCount_).
  double boxDistance2(uint64_t b, const double* v) const {
    const int32_t* box = m.boxes_ + 2 * D * b;
    double d = 0;
    for (int a = 0; a < D; ++a) d += std::max(0.0, box[a] - v[a]) + std::max(0.0, v[a] - box[D + a]);
    return 2.0 * d;
  }

  // The minimum over the listed boxes and `best`, in half voxels (exact). A list of one box
  // names it in the entry itself.
  double throughList(const fmt::LeafEntry& e, const double* v, double best, double stopAt) const {
    const uint64_t count = (e.key >> fmt::kCountShift) & fmt::kCountMask;
    if (count == 1) return e.first < m.boxCount_ ? std::min(best, boxDistance2(e.first, v)) : best;
    const uint64_t first = e.first;
    if (first > m.listCount_ || count > m.listCount_ - first) return best;
    const uint32_t* items = m.lists_ + first;
    for (uint64_t i = 0; i < count; ++i) {
      const uint64_t b = items[i];
      if (b >= m.boxCount_) continue;
      const double d = boxDistance2(b, v);
      if (d < best) {
        best = d;
        if (best <= stopAt) break;
      }
    }
    return best;
  }

  // The minimum over the leaf's stored faces and `best`, in half voxels; exact when it is at
  // most `limit`. Stops early once a value at most `stopAt` is found (collision queries).
  double throughFaces(const fmt::LeafEntry& e, const Leaf& leaf, const double* v, double best, double limit,
                      double stopAt) const {
    const detail::RegionTables T = tables();
    const uint64_t first = e.first;
    const uint64_t count = std::min<uint64_t>((e.key >> fmt::kCountShift) & fmt::kCountMask, 2 * D);
    if (first > m.faceCount_ || count > m.faceCount_ - first) return best;
    const fmt::FaceEntry* faces = static_cast<const fmt::FaceEntry*>(m.faces_) + first;
    // Visit faces by increasing lower bound: the first ones usually settle the answer.
    double lowerOf[2 * D];
    int order[2 * D];
    const double s = leaf.size;
    for (uint64_t i = 0; i < count; ++i) {
      const int f = faces[i].minFace & 7;
      const int a = std::min(f >> 1, D - 1);
      const double gap = 2.0 * ((f & 1) ? leaf.base[a] + s - v[a] : v[a] - leaf.base[a]);
      lowerOf[i] = gap + static_cast<double>(faces[i].minFace >> 3);
      int j = static_cast<int>(i);
      while (j > 0 && lowerOf[order[j - 1]] > lowerOf[i]) order[j] = order[j - 1], --j;
      order[j] = static_cast<int>(i);
    }
    for (uint64_t k = 0; k < count; ++k) {
      const int i = order[k];
      const double bound = std::min(best, limit);
      if (lowerOf[i] > bound) break;  // sorted: no later face can do better
      const int f = faces[i].minFace & 7;
      const int a = std::min(f >> 1, D - 1);
      const double gap = 2.0 * ((f & 1) ? leaf.base[a] + s - v[a] : v[a] - leaf.base[a]);
      double q[D - 1];
      for (int b = 0, j = 0; b < D; ++b)
        if (b != a) q[j++] = v[b] - leaf.base[b];
      double value;
      if constexpr (D == 2)
        value = gap + detail::RegionFunction<1>::eval(T, faces[i].ref, q[0], s, bound - gap);
      else
        value = gap + detail::RegionFunction<2>::eval(T, faces[i].ref, q[0], q[1], s, bound - gap);
      if (value < best) {
        best = value;
        if (best <= stopAt) break;
      }
    }
    return best;
  }

  // Exact distance in voxels for a point inside the world (v in voxels).
  double distanceVoxels(const double* v) const {
    const Leaf leaf = findLeaf(v);
    const fmt::LeafEntry& e = entries()[leaf.index];
    if (e.key & fmt::kBlackBit) return 0.0;
    const Bounds b = bounds(e, leaf, v);
    if (std::isinf(b.lower)) return kInf;
    return 0.5 * throughItems(e, leaf, v, b.upper, kInf, -1.0);
  }

  // check() in four steps, each ending in one memory read the next step needs: the voxel's
  // code (its top cell), the top cell (its leaf), the leaf's bounds (its items), the items. check() runs
  // them in a row; checkBatch() runs each step over a group of queries and prefetches the reads
  // of the next one, so the reads of independent queries overlap instead of queueing.
  struct Pending {
    double v[D];  // the point in voxels
    uint32_t cell[D];
    uint64_t code;
    double r2;  // radius in half voxels
    Leaf leaf;     // set by decideByBounds()
    double upper;  // Fact 4's upper bound at v, set by decideByBounds()
  };

  // Step 1: false when p is outside the world.
  bool locate(const double* p, double r, Pending& q) const {
    if (!toVoxels(p, q.v)) return false;
    q.r2 = 2.0 * r * m.invVoxelSize_;
    q.code = voxelOf(q.v, q.cell);
    return true;
  }

  int topShift() const { return D * (m.levels_ - m.topLevels_); }

  const fmt::TopCell& topCellOf(const Pending& q) const { return topCells()[q.code >> topShift()]; }

  // Step 2: the top cell alone settles most queries far from obstacles and inside large ones.
  // Returns true with `status` set when it does, otherwise sets `leaf`.
  bool decideAtTop(const Pending& q, Status& status, uint64_t& leaf) const {
    const fmt::TopCell& top = topCellOf(q);
    if (top.flags & fmt::kCellBlack) return status = Status::Collision, true;
    if (q.r2 < static_cast<double>(uint32_t{top.lower} << m.boundShift_)) return status = Status::Free, true;
    leaf = leafIndex(q.code, top.index, topShift());
    return false;
  }

  // Step 3: the leaf's bounds (Fact 4). Returns true with `status` set when they decide;
  // otherwise the leaf's items (step 4) must be read, and `items` is where they start.
  bool decideByBounds(Pending& q, uint64_t index, Status& status, const void*& items) const {
    q.leaf = leafAt(index, q.cell);
    const fmt::LeafEntry& e = entries()[q.leaf.index];
    if (e.key & fmt::kBlackBit) return status = Status::Collision, true;
    const bool list = e.key & fmt::kListBit;
    const uint64_t count = (e.key >> fmt::kCountShift) & fmt::kCountMask;
    // A one-box candidate list is exact and cheaper than the bounds (Fact 6).
    if (!(list && count == 1)) {
      const Bounds b = bounds(e, q.leaf, q.v);
      q.upper = b.upper;
      if (q.r2 >= b.upper) return status = Status::Collision, true;
      if (q.r2 < b.lower) return status = Status::Free, true;
    }
    // Only a hint for prefetching: never dereferenced here, and clamped to the sections.
    if (list && count == 1) items = m.boxes_ + 2 * D * std::min<uint64_t>(e.first, m.boxCount_ ? m.boxCount_ - 1 : 0);
    else if (list) items = m.lists_ + std::min<uint64_t>(e.first, m.listCount_);
    else items = static_cast<const fmt::FaceEntry*>(m.faces_) + std::min<uint64_t>(e.first, m.faceCount_);
    return false;
  }

  // Step 4: the leaf's items, exact (Facts 1-3, 6).
  Status decideByItems(const Pending& q) const {
    const fmt::LeafEntry& e = entries()[q.leaf.index];
    if ((e.key & fmt::kListBit) && ((e.key >> fmt::kCountShift) & fmt::kCountMask) == 1)
      return throughList(e, q.v, kInf, -1.0) <= q.r2 ? Status::Collision : Status::Free;
    return throughItems(e, q.leaf, q.v, q.upper, q.r2, q.r2) <= q.r2 ? Status::Collision : Status::Free;
  }

  Status check(const double* p, double r) const {
    Pending q;
    if (!locate(p, r, q)) return Status::Outside;
    Status status;
    uint64_t leaf;
    if (decideAtTop(q, status, leaf)) return status;
    const void* items;
    if (decideByBounds(q, leaf, status, items)) return status;
    return decideByItems(q);
  }

  // check() over n points (D coordinates each, packed) and n radii, `emit(i, status)` for each.
  template <class Emit>
  void checkBatch(const double* points, const double* radii, size_t n, Emit emit) const {
    constexpr size_t kGroup = 16;  // enough misses in flight to hide DRAM latency; a few KiB of state
    Pending q[kGroup];
    uint64_t leaf[kGroup];
    bool decided[kGroup];
    Status status[kGroup];
    for (size_t g = 0; g < n; g += kGroup) {
      const size_t k = std::min(kGroup, n - g);
      for (size_t i = 0; i < k; ++i) {
        status[i] = Status::Outside;
        decided[i] = !locate(points + (g + i) * D, radii[g + i], q[i]);
        if (!decided[i]) __builtin_prefetch(&topCellOf(q[i]));
      }
      for (size_t i = 0; i < k; ++i) {
        if (decided[i]) continue;
        decided[i] = decideAtTop(q[i], status[i], leaf[i]);
        if (!decided[i]) __builtin_prefetch(&entries()[leaf[i]]);
      }
      for (size_t i = 0; i < k; ++i) {
        const void* items;
        if (decided[i]) continue;
        decided[i] = decideByBounds(q[i], leaf[i], status[i], items);
        if (!decided[i]) __builtin_prefetch(items);
      }
      for (size_t i = 0; i < k; ++i) {
        if (!decided[i]) status[i] = decideByItems(q[i]);
        emit(g + i, status[i]);
      }
    }
  }

  double distance(const double* p) const {
    double v[D];
    if (!toVoxels(p, v)) return std::numeric_limits<double>::quiet_NaN();
    return distanceVoxels(v) * m.voxelSize_;
  }

  // L1 distance in voxels from v to the box [base, base + size].
  static double boxDistance(const double* v, const uint32_t* base, double size) {
    double s = 0;
    for (int a = 0; a < D; ++a) {
      const double lo = base[a], hi = base[a] + size;
      if (v[a] < lo) s += lo - v[a];
      else if (v[a] > hi) s += v[a] - hi;
    }
    return s;
  }

  struct Search {
    double radius;  // voxels: nodes farther than this cannot hold the answer
    double best = kInf;
    uint64_t bestLeaf = 0;
    // Nodes the search may still split. A node is split only when it holds more than one leaf:
    // fewer than leafCount nodes in a well-formed file. A damaged index can make every node look
    // split, and the search would visit every voxel within the radius; this bounds it by the file.
    uint64_t splits;
  };

  // Bounded search of the implicit octree for the black leaf nearest to v (thesis: the node is
  // reported after the distance is known). Recursion depth is at most `levels`, splits at most
  // leafCount.
  void searchBlack(const double* v, uint64_t code, int height, Search& s) const {
    uint32_t base[D];
    morton::decode<D>(code, base);
    const double size = static_cast<double>(uint64_t{1} << height);
    const double d = boxDistance(v, base, size);
    if (d > s.radius || d >= s.best) return;
    const Leaf leaf = leafOf(code);
    const uint64_t span = uint64_t{1} << (D * height);
    if (uint64_t{leaf.size} >= (uint64_t{1} << height) || height == 0) {
      if (entries()[leaf.index].key & fmt::kBlackBit) {
        const double dl = boxDistance(v, leaf.base, leaf.size);
        if (dl < s.best) {
          s.best = dl;
          s.bestLeaf = leaf.index;
        }
      }
      return;
    }
    if (s.splits == 0) return;
    --s.splits;
    const uint64_t childSpan = span >> D;
    for (uint64_t c = 0; c < (uint64_t{1} << D); ++c) searchBlack(v, code + c * childSpan, height - 1, s);
  }

  static constexpr uint64_t kNoNode = ~uint64_t{0};

  // A black leaf at distance `dist` from v found without a search: the leaf itself when it is
  // black; for a list leaf, the leaf holding the point of the nearest listed box closest to v.
  uint64_t nodeAtDistance(const Leaf& leaf, const double* v, double dist) const {
    const fmt::LeafEntry& e = entries()[leaf.index];
    if (e.key & fmt::kBlackBit) return leaf.index;
    if (!(e.key & fmt::kListBit) || m.boxCount_ == 0) return kNoNode;
    const uint64_t count = (e.key >> fmt::kCountShift) & fmt::kCountMask;
    const uint32_t* items = count == 1 ? &e.first : m.lists_ + std::min<uint64_t>(e.first, m.listCount_);
    if (count > 1 && count > m.listCount_ - std::min<uint64_t>(e.first, m.listCount_)) return kNoNode;
    for (uint64_t i = 0; i < count; ++i) {
      const uint64_t b = std::min<uint64_t>(items[i], m.boxCount_ - 1);
      if (0.5 * boxDistance2(b, v) != dist) continue;
      // The voxel of the box nearest to v: inside the box, so inside a black leaf.
      const int32_t* box = m.boxes_ + 2 * D * b;
      const double last = static_cast<double>((uint32_t{1} << m.levels_) - 1);
      uint32_t cell[D];
      for (int a = 0; a < D; ++a) {
        const double c = std::floor(std::min<double>(std::max<double>(v[a], box[a]), box[D + a] - 0.5));
        // Clamped to the world: a damaged box may lie outside it.
        cell[a] = static_cast<uint32_t>(std::min(std::max({c, static_cast<double>(box[a]), 0.0}), last));
      }
      const Leaf black = leafOf(morton::encode<D>(cell));
      if (entries()[black.index].key & fmt::kBlackBit) return black.index;
    }
    return kNoNode;
  }

  Hit closest(const double* p) const {
    Hit hit;
    double v[D];
    if (!toVoxels(p, v)) {
      hit.distance = std::numeric_limits<double>::quiet_NaN();
      return hit;
    }
    const double dist = distanceVoxels(v);
    hit.distance = dist * m.voxelSize_;
    hit.status = dist == 0.0 ? Status::Collision : Status::Free;
    if (!std::isfinite(dist)) return hit;
    const Leaf leaf = findLeaf(v);
    const uint64_t node = nodeAtDistance(leaf, v, dist);
    if (node != kNoNode) {
      const Leaf black = leafOf(entries()[node].key & fmt::kCodeMask);
      hit.morton = entries()[black.index].key & fmt::kCodeMask;
      hit.depth = m.levels_ - (31 - __builtin_clz(black.size));
      return hit;
    }
    Search s;
    s.radius = dist + 1e-9 * (1.0 + dist);
    s.splits = m.leafCount_;
    searchBlack(v, 0, m.levels_, s);
    if (s.best <= s.radius) {
      const Leaf leaf = leafOf(entries()[s.bestLeaf].key & fmt::kCodeMask);
      hit.morton = entries()[leaf.index].key & fmt::kCodeMask;
      hit.depth = m.levels_ - (31 - __builtin_clz(leaf.size));
    }
    return hit;
  }
};

double Map::distance(const double* p) const {
  return dimension_ == 2 ? QueryEngine<2>{*this}.distance(p) : QueryEngine<3>{*this}.distance(p);
}

Status Map::check(const double* p, double r) const {
  return dimension_ == 2 ? QueryEngine<2>{*this}.check(p, r) : QueryEngine<3>{*this}.check(p, r);
}

bool Map::collides(const double* p, double r) const { return check(p, r) != Status::Free; }

void Map::check(const double* points, const double* radii, size_t n, Status* out) const {
  const auto emit = [out](size_t i, Status s) { out[i] = s; };
  if (dimension_ == 2) QueryEngine<2>{*this}.checkBatch(points, radii, n, emit);
  else QueryEngine<3>{*this}.checkBatch(points, radii, n, emit);
}

void Map::collides(const double* points, const double* radii, size_t n, bool* out) const {
  const auto emit = [out](size_t i, Status s) { out[i] = s != Status::Free; };
  if (dimension_ == 2) QueryEngine<2>{*this}.checkBatch(points, radii, n, emit);
  else QueryEngine<3>{*this}.checkBatch(points, radii, n, emit);
}

void Map::distance(const double* points, size_t n, double* out) const {
  for (size_t i = 0; i < n; ++i) out[i] = distance(points + i * dimension_);
}

Hit Map::closest(const double* p) const {
  return dimension_ == 2 ? QueryEngine<2>{*this}.closest(p) : QueryEngine<3>{*this}.closest(p);
}

size_t Map::locationalCode(uint64_t morton, int depth, char* buffer, size_t size) const {
  const int digits = std::max(0, std::min(depth, levels_));
  const int d = dimension_;
  for (int j = 0; j < digits; ++j) {
    if (static_cast<size_t>(j) + 1 >= size) break;
    const int shift = d * (levels_ - 1 - j);
    buffer[j] = static_cast<char>('0' + ((morton >> shift) & ((1u << d) - 1)));
  }
  if (size > 0) buffer[std::min(static_cast<size_t>(digits), size - 1)] = '\0';
  return static_cast<size_t>(digits);
}

std::string Map::locationalCode(uint64_t morton, int depth) const {
  char buffer[kMaxLevels + 1];
  return std::string(buffer, locationalCode(morton, depth, buffer, sizeof buffer));
}

}  // namespace eodm
