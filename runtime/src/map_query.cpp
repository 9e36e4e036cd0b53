// The query path: find the node holding the point, then answer from the node's bounds
// (docs/math.md §4) or, when they do not decide, from its items: a brick's black bits and
// candidate list, a leaf's candidate list (§6) or its face functions (§1-3). No allocation, no
// I/O; every index read from the file is clamped to its section.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "eodm/detail/region_function.hpp"
#include "eodm/eodm.hpp"
#include "eodm/format.hpp"
#include "eodm/morton.hpp"

namespace eodm {

namespace fmt = eodm::format;
static_assert(Map::kMaxLevels == fmt::kMaxLevels, "eodm.hpp's kMaxLevels follows the format");
using detail::kInf;
using fmt::NodeKind;

template <int D>
struct QueryEngine {
  const Map::State& m;
  const Map::Tables& t;

  explicit QueryEngine(const Map& map) : m(map.s_), t(map.s_.t) {}

  static constexpr int kBrickLevels = fmt::brickLevels(D);

  // A stored node and where it lies.
  struct Node {
    uint64_t index;
    uint32_t base[D];  // voxel coordinates of its low corner
    uint32_t size;     // edge length in voxels
  };

  // Converts world coordinates to voxels; false when outside the closed extent box or NaN. A
  // point on the extent's boundary, as a caller computes it from origin() and voxelSize(), may
  // land a rounding error outside: within kBoundarySlack voxels it is moved onto the boundary.
  static constexpr double kBoundarySlack = 1e-9;
  bool toVoxels(const double* p, double* v) const {
    for (int a = 0; a < D; ++a) {
      v[a] = (p[a] - m.origin[a]) * m.invVoxelSize;
      const double lo = m.extentLo[a], hi = m.extentHi[a];
      if (!(v[a] >= lo - kBoundarySlack && v[a] <= hi + kBoundarySlack)) return false;  // also false for NaN
      v[a] = std::min(std::max(v[a], lo), hi);
    }
    return true;
  }

  // The voxel holding v, a point of the closed extent (its upper boundary belongs to the last
  // voxel), and its code.
  void cellOf(const double* v, uint32_t* cell) const {
    for (int a = 0; a < D; ++a) cell[a] = std::min(static_cast<uint32_t>(v[a]), m.extentHi[a] - 1);
  }
  uint64_t voxelOf(const double* v, uint32_t* cell) const {
    cellOf(v, cell);
    return morton::encode<D>(cell);
  }

  // The top cell of a voxel inside the top grid (every voxel of the extent is): its index, its
  // record.
  uint64_t topIndexOf(const uint32_t* cell) const {
    return fmt::topCellIndex<D>(cell, m.topLo, m.topDims, m.levels - m.topLevels);
  }
  const fmt::TopCell& topCellOf(const uint32_t* cell) const { return t.topCells[topIndexOf(cell)]; }

  // The TopLower byte of a voxel inside the top grid (a zero byte in a file without the section).
  const uint8_t& topLowerOf(const uint32_t* cell) const {
    return t.topLower[fmt::topCellIndex<D>(cell, m.lowerLo, m.lowerDims, m.lowerShift) & t.topLowerMask];
  }

  // A voxel from the file (a box's), moved into the top grid so that looking it up stays inside
  // the tables.
  void clampToGrid(uint32_t* cell) const {
    for (int a = 0; a < D; ++a) cell[a] = std::min(std::max(cell[a], m.gridLo[a]), m.gridHi[a] - 1);
  }

  // Descends the radix index from the top cell of `code` to the node holding it: its index and
  // height. Only a top cell can lie inside a larger node, and it says the node's height.
  Node nodeOf(uint64_t code, const uint32_t* cell) const {
    const fmt::TopCell& top = topCellOf(cell);
    uint32_t entry = top.index;
    int h = m.levels - m.topLevels;  // height of the cell `entry` describes
    const bool atTop = !(entry & fmt::kIndexBlock);
    while ((entry & fmt::kIndexBlock) && h > 0) {
      --h;
      const uint64_t block = entry & ~fmt::kIndexBlock;
      entry = block < t.indexBlockCount ? t.indexBlocks[(block << D) + ((code >> (D * h)) & ((1u << D) - 1))] : 0;
    }
    // The cell is tiled by 2^(D*j) equal nodes in code order: the one holding `code` follows
    // from the code's bits.
    const int j = std::min<int>((entry >> fmt::kIndexSplitShift) & 7, h);
    const uint64_t offset = (code >> (D * (h - j))) & ((uint64_t{1} << (D * j)) - 1);
    int height = h - j;
    if (atTop && j == 0) height = std::max<int>(h, std::min<int>(top.nodeHeight, m.levels));
    Node n;
    n.index = std::min<uint64_t>((entry & fmt::kIndexNodeMask) + offset, t.nodeCount - 1);
    n.size = uint32_t{1} << height;
    for (int a = 0; a < D; ++a) n.base[a] = cell[a] & ~(n.size - 1);
    return n;
  }

  const fmt::NodeRecord& record(const Node& n) const { return t.nodes[n.index]; }

  // The brick record of a Brick node, clamped; nullptr when the file has none.
  const fmt::Brick* brickOf(const fmt::NodeRecord& r) const {
    return t.brickCount ? &t.bricks[std::min<uint64_t>(r.item(), t.brickCount - 1)] : nullptr;
  }

  // The voxel's bit in its brick: the low 6 bits of its Morton code.
  static uint32_t brickVoxel(uint64_t code) { return static_cast<uint32_t>(code & 63); }

  detail::RegionTables tables() const {
    return {t.cell1, t.cell1Count, t.inner1, t.inner1Count, t.cell2, t.cell2Count, t.inner2, t.inner2Count};
  }

  // L1 distance from v to the node's centre, in voxels.
  static double centreOffset(const Node& n, const double* v) {
    double s = 0;
    for (int a = 0; a < D; ++a) s += std::fabs(v[a] - (n.base[a] + 0.5 * n.size));
    return s;
  }

  // §4's bounds at v for a white leaf, in half voxels.
  struct Bounds {
    double upper;  // distance(v) <= upper, and the stored items give the rest exactly
    double lower;  // distance(v) >= lower
  };
  Bounds bounds(const fmt::NodeRecord& r, const Node& n, const double* v) const {
    Bounds b;
    if (r.kind() == NodeKind::Brick) {  // its black bits and list decide
      b.upper = kInf;
      b.lower = 0.0;
      return b;
    }
    if (r.centre == fmt::kUnbounded) {
      b.upper = kInf;
      b.lower = kInf;  // no obstacle anywhere
      return b;
    }
    const double offset = 2.0 * centreOffset(n, v);
    const double unit = static_cast<double>(1u << m.boundShift);
    b.upper = r.centre * unit + offset;
    // Stored rounded up: exact when the unit is one half voxel, otherwise within one unit.
    const double centreLow = m.boundShift == 0 ? r.centre : std::max(0, r.centre - 1) * unit;
    b.lower = std::max(centreLow - offset, r.lower * unit);
    return b;
  }

  // 2 max(0, x), exactly and without a branch: whether a query lies below, inside or above a
  // box's extent on an axis is as good as random from one box to the next, and a mispredicted
  // branch per axis and box costs more than the arithmetic.
  static double twicePositivePart(double x) { return x + std::fabs(x); }

  // Twice the distance from v to [lo, hi] along axis a: the box gap, in half voxels.
  static double gapInHalfVoxels(double lo, double hi, double v) {
    return twicePositivePart(lo - v) + twicePositivePart(v - hi);
  }

  // L1 distance in half voxels from v to box b of the Boxes section (b < boxCount).
  double boxDistanceInHalfVoxels(uint64_t b, const double* v) const {
    const int32_t* box = t.boxes + 2 * D * b;
    double d = 0;
    for (int a = 0; a < D; ++a) d += gapInHalfVoxels(box[a], box[D + a], v[a]);
    return d;
  }

  // The list at word `at` of Lists: its boxes and their count, clamped to the section.
  struct ListView {
    const uint32_t* boxes = nullptr;
    uint64_t count = 0;
  };
  ListView listAt(uint64_t at) const {
    ListView l;
    if (at >= t.listCount) return l;
    l.boxes = t.lists + at + 1;
    l.count = std::min<uint64_t>(t.lists[at], t.listCount - at - 1);
    return l;
  }

  // The minimum over the listed boxes and `best`, in half voxels (exact). Stops early once a
  // value at most `stopAt` is found (collision queries).
  // Starts the loads of the listed boxes. They lie apart in the Boxes section: started together,
  // their cache misses overlap instead of following one another.
  void prefetchBoxes(ListView l) const {
    for (uint64_t i = 0; i < l.count; ++i)
      if (l.boxes[i] < t.boxCount) __builtin_prefetch(t.boxes + 2 * D * uint64_t{l.boxes[i]});
  }

  double throughList(ListView l, const double* v, double best, double stopAt) const {
    prefetchBoxes(l);
    for (uint64_t i = 0; i < l.count; ++i) {
      const uint64_t b = l.boxes[i];
      if (b >= t.boxCount) continue;
      best = std::min(best, boxDistanceInHalfVoxels(b, v));
      if (best <= stopAt) break;
    }
    return best;
  }

  // The minimum over the leaf's stored faces and `best`, in half voxels; exact when it is at
  // most `limit`. Stops early once a value at most `stopAt` is found (collision queries).
  // `winner`, when given, receives the face (2a or 2a+1) whose function gave the minimum, or -1
  // when no face went below `best`.
  double throughFaces(const fmt::NodeRecord& r, const Node& n, const double* v, double best, double limit,
                      double stopAt, int* winner = nullptr) const {
    if (winner) *winner = -1;
    const detail::RegionTables T = tables();
    const uint64_t first = r.item();
    if (first >= t.faceCount) return best;
    const fmt::FaceEntry* faces = t.faces + first;
    // The leaf's faces run to the one flagged last (at most 2D, inside the section).
    uint64_t count = 1;
    while (count < 2 * D && first + count < t.faceCount && !faces[count - 1].last()) ++count;
    // Visit faces by increasing lower bound: the first ones usually settle the answer.
    double lowerOf[2 * D], gapOf[2 * D];
    int order[2 * D];
    const double s = n.size;
    for (uint64_t i = 0; i < count; ++i) {
      const int f = faces[i].face();
      const int a = std::min(f >> 1, D - 1);
      gapOf[i] = 2.0 * ((f & 1) ? n.base[a] + s - v[a] : v[a] - n.base[a]);
      lowerOf[i] = gapOf[i] + static_cast<double>(faces[i].minimum());
      int j = static_cast<int>(i);
      while (j > 0 && lowerOf[order[j - 1]] > lowerOf[i]) order[j] = order[j - 1], --j;
      order[j] = static_cast<int>(i);
    }
    for (uint64_t k = 0; k < count; ++k) {
      const int i = order[k];
      const double bound = std::min(best, limit);
      if (lowerOf[i] > bound) break;  // sorted: no later face can do better
      const int a = std::min(faces[i].face() >> 1, D - 1);
      const double gap = gapOf[i];
      double q[D - 1];
      for (int b = 0, j = 0; b < D; ++b)
        if (b != a) q[j++] = v[b] - n.base[b];
      double value;
      if constexpr (D == 2)
        value = gap + detail::RegionFunction<1>::eval(T, faces[i].ref, q[0], s, bound - gap);
      else
        value = gap + detail::RegionFunction<2>::eval(T, faces[i].ref, q[0], q[1], s, bound - gap);
      if (value < best) {
        best = value;
        if (winner) *winner = 2 * a + (faces[i].face() & 1);  // the face as evaluated: a damaged file's axis is clamped
        if (best <= stopAt) break;
      }
    }
    return best;
  }

  // The node's exact answer from its items, in half voxels: at most `stopAt` as soon as one is
  // found, otherwise the minimum of `best` and the items (exact where at most `limit`).
  // `winner`: as throughFaces' for a face leaf.
  double throughItems(const fmt::NodeRecord& r, const Node& n, uint64_t code, const double* v, double best,
                      double limit, double stopAt, int* winner = nullptr) const {
    switch (r.kind()) {
      case NodeKind::Black: return 0.0;
      case NodeKind::Bounded: return best;
      case NodeKind::Box: return r.item() < t.boxCount ? std::min(best, boxDistanceInHalfVoxels(r.item(), v)) : best;
      case NodeKind::List: return throughList(listAt(r.item()), v, best, stopAt);
      case NodeKind::Faces: return throughFaces(r, n, v, best, limit, stopAt, winner);
      case NodeKind::Outside: return best;  // never reached in a well-formed file
      case NodeKind::Brick: {
        const fmt::Brick* brick = brickOf(r);
        if (brick == nullptr) return best;
        if (brick->isBlack(brickVoxel(code))) return 0.0;
        // `lower` bounds the distance over the brick's white voxels: a collision query with a
        // smaller radius is free without reading the list.
        const double lower = static_cast<double>(uint32_t{r.lower} << m.boundShift);
        if (stopAt >= 0.0 && stopAt < lower) return std::min(best, lower);
        return throughList(listAt(brick->list), v, best, stopAt);
      }
    }
    return best;  // an unknown kind in a damaged file
  }

  // Exact distance in half voxels for a point inside the world (v in voxels).
  double distanceInHalfVoxels(const double* v) const {
    uint32_t cell[D];
    const uint64_t code = voxelOf(v, cell);
    return distanceInHalfVoxels(nodeOf(code, cell), code, v);
  }

  // The same from the node holding v (code `code`), already looked up; `winner` as
  // throughFaces'.
  double distanceInHalfVoxels(const Node& n, uint64_t code, const double* v, int* winner = nullptr) const {
    if (winner) *winner = -1;
    const fmt::NodeRecord& r = record(n);
    if (r.black()) return 0.0;
    const Bounds b = bounds(r, n, v);
    if (std::isinf(b.lower)) return kInf;
    return throughItems(r, n, code, v, b.upper, kInf, -1.0, winner);
  }

  // check() in five steps, each ending in one memory read the next step needs: the voxel (its
  // TopLower byte), that byte (its top cell), the top cell (its node), the node's
  // bounds (its items), the items. check() runs them in a row; checkBatch() runs each step over
  // a group of queries and prefetches the reads of the next one, so the reads of independent
  // queries overlap instead of queueing.
  struct Pending {
    double v[D];  // the point in voxels
    uint32_t cell[D];
    // Set once the TopLower byte has not decided, which most checks far from obstacles end on:
    uint64_t top;   // the top cell's index (by decideByTopLower())
    uint64_t code;  // the voxel's Morton code (by decideAtTop())
    double rInHalfVoxels;
    Node node;     // set by decideByBounds()
    double upper;  // §4's upper bound at v, set by decideByBounds()
  };

  // Step 1: false when p is outside the world.
  bool locate(const double* p, double r, Pending& q) const {
    if (!toVoxels(p, q.v)) return false;
    q.rInHalfVoxels = 2.0 * r * m.invVoxelSize;
    cellOf(q.v, q.cell);
    return true;
  }

  // Step 2: the voxel's TopLower byte settles most queries far from obstacles, from a table
  // small enough to stay in the cache. Returns true with `status` set when it does; otherwise
  // finds the top cell.
  bool decideByTopLower(Pending& q, Status& status) const {
    if (q.rInHalfVoxels < static_cast<double>(uint32_t{topLowerOf(q.cell)} << m.boundShift)) return status = Status::Free, true;
    q.top = topIndexOf(q.cell);
    return false;
  }

  // Step 3: the top cell settles queries inside large obstacles and those its full bound decides.
  // Returns true with `status` set when it does, otherwise sets `node`.
  bool decideAtTop(Pending& q, Status& status, Node& node) const {
    q.code = morton::encode<D>(q.cell);
    const fmt::TopCell& top = t.topCells[q.top];
    if (top.flags & fmt::kCellBlack) return status = Status::Collision, true;
    if (q.rInHalfVoxels < static_cast<double>(uint32_t{top.lower} << m.boundShift)) return status = Status::Free, true;
    node = nodeOf(q.code, q.cell);
    return false;
  }

  // Step 4: the node's bounds (§4). Returns true with `status` set when they decide; otherwise
  // the node's items (step 5) must be read, and `items` is where they start.
  bool decideByBounds(Pending& q, const Node& node, Status& status, const void*& items) const {
    q.node = node;
    const fmt::NodeRecord& r = record(node);
    q.upper = kInf;
    if (r.kind() == NodeKind::Black) return status = Status::Collision, true;
    items = itemsOf(r);
    if (r.kind() == NodeKind::Box) return false;  // one box is exact and cheaper than the bounds (§6)
    const Bounds b = bounds(r, node, q.v);
    q.upper = b.upper;
    if (q.rInHalfVoxels >= b.upper) return status = Status::Collision, true;
    if (q.rInHalfVoxels < b.lower) return status = Status::Free, true;
    if (r.kind() == NodeKind::Bounded) return status = Status::Free, true;  // the bound is exact
    return false;
  }

  // Where node record r's items start, or null when it has none: only a hint for prefetching,
  // never dereferenced here, and clamped to the sections.
  const void* itemsOf(const fmt::NodeRecord& r) const {
    switch (r.kind()) {
      case NodeKind::Box: return t.boxes + 2 * D * std::min<uint64_t>(r.item(), t.boxCount ? t.boxCount - 1 : 0);
      case NodeKind::Brick: return brickOf(r);
      case NodeKind::List: return t.lists + std::min<uint64_t>(r.item(), t.listCount);
      case NodeKind::Faces: return t.faces + std::min<uint64_t>(r.item(), t.faceCount);
      default: return nullptr;
    }
  }

  // The reads that follow the items' first one, started once that one is in: a list's boxes,
  // a brick's list.
  void prefetchAfterItems(const fmt::NodeRecord& r) const {
    if (r.kind() == NodeKind::List) {
      prefetchBoxes(listAt(r.item()));
    } else if (r.kind() == NodeKind::Brick) {
      if (const fmt::Brick* brick = brickOf(r)) __builtin_prefetch(t.lists + std::min<uint64_t>(brick->list, t.listCount));
    }
  }

  // Step 5: the node's items, exact (§1-3, 6).
  Status decideByItems(const Pending& q) const {
    const fmt::NodeRecord& r = record(q.node);
    const double d = throughItems(r, q.node, q.code, q.v, q.upper, q.rInHalfVoxels, q.rInHalfVoxels);
    return d <= q.rInHalfVoxels ? Status::Collision : Status::Free;
  }

  // Steps 2-5 in a row for a located query.
  Status decide(Pending& q) const {
    Status status;
    if (decideByTopLower(q, status)) return status;
    Node node;
    if (decideAtTop(q, status, node)) return status;
    const void* items;
    if (decideByBounds(q, node, status, items)) return status;
    return decideByItems(q);
  }

  Status check(const double* p, double r) const {
    Pending q;
    if (!locate(p, r, q)) return Status::Outside;
    return decide(q);
  }

  // The queries a batch call takes each step for together: enough misses in flight to hide DRAM
  // latency, and a few KiB of state.
  static constexpr size_t kGroup = 16;

  // check() over n points (D coordinates each, packed) and n radii, `emit(i, status)` for each.
  template <class Emit>
  void checkBatch(const double* points, const double* radii, size_t n, Emit emit) const {
    Pending q[kGroup];
    Node node[kGroup];
    bool decided[kGroup];
    Status status[kGroup];
    for (size_t g = 0; g < n; g += kGroup) {
      const size_t k = std::min(kGroup, n - g);
      for (size_t i = 0; i < k; ++i) {
        status[i] = Status::Outside;
        decided[i] = !locate(points + (g + i) * D, radii[g + i], q[i]);
        if (!decided[i]) __builtin_prefetch(&topLowerOf(q[i].cell));
      }
      for (size_t i = 0; i < k; ++i) {
        if (decided[i]) continue;
        decided[i] = decideByTopLower(q[i], status[i]);
        if (!decided[i]) __builtin_prefetch(&t.topCells[q[i].top]);
      }
      for (size_t i = 0; i < k; ++i) {
        if (decided[i]) continue;
        decided[i] = decideAtTop(q[i], status[i], node[i]);
        if (!decided[i]) __builtin_prefetch(&record(node[i]));
      }
      for (size_t i = 0; i < k; ++i) {
        const void* items = nullptr;
        if (decided[i]) continue;
        decided[i] = decideByBounds(q[i], node[i], status[i], items);
        if (!decided[i] && items) __builtin_prefetch(items);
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
    return 0.5 * distanceInHalfVoxels(v) * m.voxelSize;
  }

  // distance() over n points (D coordinates each, packed) into out, the same answers: the
  // queries of a group take each step together, top cell, node, items, the items' next reads,
  // and each step starts the reads of the next (as checkBatch() does), so that a large map's
  // cache misses overlap across queries instead of queueing.
  void distanceBatch(const double* points, size_t n, double* out) const {
    double v[kGroup][D];
    uint32_t cell[kGroup][D];
    uint64_t code[kGroup];
    Node node[kGroup];
    bool inside[kGroup];
    for (size_t g = 0; g < n; g += kGroup) {
      const size_t k = std::min(kGroup, n - g);
      for (size_t i = 0; i < k; ++i) {
        inside[i] = toVoxels(points + (g + i) * D, v[i]);
        if (!inside[i]) continue;
        code[i] = voxelOf(v[i], cell[i]);
        __builtin_prefetch(&topCellOf(cell[i]));
      }
      for (size_t i = 0; i < k; ++i)
        if (inside[i]) node[i] = nodeOf(code[i], cell[i]), __builtin_prefetch(&record(node[i]));
      for (size_t i = 0; i < k; ++i)
        if (inside[i])
          if (const void* items = itemsOf(record(node[i]))) __builtin_prefetch(items);
      for (size_t i = 0; i < k; ++i)
        if (inside[i]) prefetchAfterItems(record(node[i]));
      for (size_t i = 0; i < k; ++i)
        out[g + i] = inside[i] ? 0.5 * distanceInHalfVoxels(node[i], code[i], v[i]) * m.voxelSize
                               : std::numeric_limits<double>::quiet_NaN();
    }
  }

  // L1 distance in voxels from v to the box [base, base + size].
  static double cubeDistance(const double* v, const uint32_t* base, double size) {
    double s = 0;
    for (int a = 0; a < D; ++a) s += gapInHalfVoxels(base[a], base[a] + size, v[a]);
    return 0.5 * s;
  }

  // The largest L1 distance in voxels from v to a point of the box [base, base + size].
  static double farthestCubeDistance(const double* v, const uint32_t* base, double size) {
    double s = 0;
    for (int a = 0; a < D; ++a) s += std::max(std::fabs(v[a] - base[a]), std::fabs(base[a] + size - v[a]));
    return s;
  }

  // A black node of the canonical tree: its base code and height.
  struct BlackNode {
    uint64_t code = 0;
    int height = -1;
  };

  // Inside a mixed node (one list over black and white leaves): the canonical tree's black leaf
  // holding voxel `cell`, the largest aligned cube around it that the listed boxes cover. The
  // list holds every box meeting the node and boxes are disjoint, so covered volumes add up;
  // the leaf is smaller than the node, which also holds white.
  BlackNode blackLeafInList(ListView l, const Node& n, const uint32_t* cell) const {
    BlackNode out;
    for (int h = 0; (uint32_t{1} << h) < n.size; ++h) {
      const int64_t size = int64_t{1} << h;
      int64_t lo[D];
      for (int a = 0; a < D; ++a) lo[a] = cell[a] & ~static_cast<uint32_t>(size - 1);
      const uint64_t volume = uint64_t{1} << (D * h);
      uint64_t covered = 0;
      for (uint64_t i = 0; i < l.count && covered < volume; ++i) {
        if (l.boxes[i] >= t.boxCount) continue;
        const int32_t* box = t.boxes + 2 * D * uint64_t{l.boxes[i]};
        uint64_t part = 1;
        for (int a = 0; a < D && part; ++a) {
          const int64_t from = std::max<int64_t>(lo[a], box[a]), to = std::min<int64_t>(lo[a] + size, box[D + a]);
          part = to > from ? part * static_cast<uint64_t>(to - from) : 0;
        }
        covered += part;
      }
      if (covered < volume) break;
      out.code = morton::encode<D>(cell) & ~((uint64_t{1} << (D * h)) - 1);
      out.height = h;
    }
    return out;
  }

  // The black node of the canonical tree that holds voxel `cell` (code `code`), if it is black:
  // a Black node itself, or inside a brick the largest aligned block of black voxels around it.
  BlackNode blackNodeAt(uint64_t code, const uint32_t* cell) const {
    const Node n = nodeOf(code, cell);
    const fmt::NodeRecord& r = record(n);
    BlackNode out;
    if (r.black()) {
      out.code = morton::encode<D>(n.base);
      out.height = 31 - __builtin_clz(n.size);
      return out;
    }
    if (r.kind() == NodeKind::List) return blackLeafInList(listAt(r.item()), n, cell);
    if (r.kind() == NodeKind::Box) {
      const uint32_t one = r.item();
      return blackLeafInList({&one, 1}, n, cell);
    }
    if (r.kind() != NodeKind::Brick || n.size != (1u << kBrickLevels)) return out;
    const fmt::Brick* brick = brickOf(r);
    const uint32_t voxel = brickVoxel(code);
    if (brick == nullptr || !brick->isBlack(voxel)) return out;
    int h = 0;
    while (h + 1 < kBrickLevels) {
      const uint32_t span = 1u << (D * (h + 1));
      const uint32_t first = voxel & ~(span - 1);
      const uint64_t bits = ((uint64_t{1} << span) - 1) << first;
      if ((brick->black & bits) != bits) break;
      ++h;
    }
    out.code = code & ~((uint64_t{1} << (D * h)) - 1);
    out.height = h;
    return out;
  }

  struct Search {
    double radius;  // voxels: nodes farther than this cannot hold the answer
    double inner;   // voxels: nodes wholly nearer than this are free
    double best = kInf;
    BlackNode node;
    // Nodes the search may still split. A node is split only when it holds more than one stored
    // node: fewer than nodeCount of them in a well-formed file. A damaged index can make every
    // node look split; this bounds the search by the file.
    uint64_t splits;
  };

  // The black voxels of a brick's part [code, code + 2^(D*height)) nearest to v.
  void searchBrick(const double* v, const fmt::Brick& brick, uint64_t code, int height, Search& s) const {
    const uint32_t span = 1u << (D * height);
    const uint32_t first = brickVoxel(code) & ~(span - 1);
    uint64_t bits = brick.black & ((span == 64 ? ~uint64_t{0} : (uint64_t{1} << span) - 1) << first);
    while (bits) {
      const uint32_t voxel = static_cast<uint32_t>(__builtin_ctzll(bits));
      bits &= bits - 1;
      const uint64_t vcode = (code & ~uint64_t{63}) | voxel;
      uint32_t base[D];
      morton::decode<D>(vcode, base);
      const double d = cubeDistance(v, base, 1.0);
      if (d < s.best) {
        s.best = d;
        s.node = blackNodeAt(vcode, base);
      }
    }
  }

  // Bounded search of the implicit octree for a black node at the known distance (as in the
  // thesis, the node is looked for once the distance is known): nearest children first, and done
  // at the first black node within the radius. Recursion depth is at most `levels`.
  void searchBlack(const double* v, uint64_t code, int height, Search& s) const {
    uint32_t base[D];
    morton::decode<D>(code, base);
    const double size = static_cast<double>(uint64_t{1} << height);
    const double d = cubeDistance(v, base, size);
    if (d > s.radius || d >= s.best || s.best <= s.radius) return;
    // Every point nearer than the distance is free: a node lying wholly inside that ball holds no
    // obstacle, so only the nodes that reach the ball's surface are searched.
    if (farthestCubeDistance(v, base, size) < s.inner) return;
    // Nodes are stored only in the top grid, and every black one lies there; a cube reaching past
    // the grid is larger than a top cell and is split.
    bool inGrid = true;
    for (int a = 0; a < D; ++a) {
      if (base[a] + size <= m.gridLo[a] || base[a] >= m.gridHi[a]) return;
      inGrid &= base[a] >= m.gridLo[a] && base[a] + size <= m.gridHi[a];
    }
    if (inGrid) {
      const Node n = nodeOf(code, base);
      const fmt::NodeRecord& r = record(n);
      if (uint64_t{n.size} >= (uint64_t{1} << height) || height == 0) {
        if (r.black()) {
          const double dn = cubeDistance(v, n.base, n.size);
          if (dn < s.best) {
            s.best = dn;
            s.node = {morton::encode<D>(n.base), 31 - __builtin_clz(n.size)};
          }
        } else if (r.kind() == NodeKind::Brick && height <= kBrickLevels) {
          if (const fmt::Brick* brick = brickOf(r)) searchBrick(v, *brick, code, height, s);
        }
        return;
      }
    }
    if (s.splits == 0) return;
    --s.splits;
    const uint64_t childSpan = uint64_t{1} << (D * (height - 1));
    constexpr int kChildren = 1 << D;
    double distanceOf[kChildren];
    int order[kChildren];
    const double half = static_cast<double>(uint64_t{1} << (height - 1));
    for (int c = 0; c < kChildren; ++c) {
      uint32_t childBase[D];
      for (int a = 0; a < D; ++a) childBase[a] = base[a] + (((c >> a) & 1) ? static_cast<uint32_t>(half) : 0);
      distanceOf[c] = cubeDistance(v, childBase, half);
      int j = c;
      while (j > 0 && distanceOf[order[j - 1]] > distanceOf[c]) order[j] = order[j - 1], --j;
      order[j] = c;
    }
    for (int k = 0; k < kChildren; ++k) searchBlack(v, code + uint64_t(order[k]) * childSpan, height - 1, s);
  }

  // A black node at distance `dist` (voxels) from v found without a search: inside the node's
  // nearest listed box, the voxel closest to v.
  BlackNode nodeFromList(ListView l, const double* v, double dist) const {
    for (uint64_t i = 0; i < l.count; ++i) {
      const uint64_t b = l.boxes[i];
      if (b >= t.boxCount || std::fabs(0.5 * boxDistanceInHalfVoxels(b, v) - dist) > 1e-9 * (1.0 + dist)) continue;
      const BlackNode found = blackNodeInBox(b, v);
      if (found.height >= 0) return found;
    }
    return {};
  }

  // The black node holding the voxel of box b (b < boxCount) nearest to v, in any metric: the
  // box's point nearest to v is v clamped to it, and that voxel's node holds that point.
  BlackNode blackNodeInBox(uint64_t b, const double* v) const {
    const int32_t* box = t.boxes + 2 * D * b;
    uint32_t cell[D];
    for (int a = 0; a < D; ++a) {
      const double c = std::floor(std::min<double>(std::max<double>(v[a], box[a]), box[D + a] - 0.5));
      // Within the largest world (2^16 voxels) for the conversion, then within the top grid: a
      // damaged box may lie anywhere.
      cell[a] = static_cast<uint32_t>(std::min(std::max({c, static_cast<double>(box[a]), 0.0}), 65535.0));
    }
    clampToGrid(cell);
    return blackNodeAt(morton::encode<D>(cell), cell);
  }

  BlackNode nodeWithoutSearch(const fmt::NodeRecord& r, uint64_t code, const uint32_t* cell, const double* v,
                              double dist) const {
    switch (r.kind()) {
      case NodeKind::Black: return blackNodeAt(code, cell);
      case NodeKind::Box: {
        const uint32_t one[2] = {1, r.item()};
        return nodeFromList({one + 1, 1}, v, dist);
      }
      case NodeKind::List: return nodeFromList(listAt(r.item()), v, dist);
      case NodeKind::Brick: {
        const fmt::Brick* brick = brickOf(r);
        if (brick == nullptr) return {};
        if (brick->isBlack(brickVoxel(code))) return blackNodeAt(code, cell);
        return nodeFromList(listAt(brick->list), v, dist);
      }
      default: return {};
    }
  }

  // In face leaf n, the black node at distance `dist` (voxels) from v without searching the box
  // tree. `face` is the leaf's face whose function gives the distance: the nearest box lies
  // wholly beyond it, so the point w where v's path straight to that face meets it has that box
  // among its nearest (dist(w) = dist - |v - w|, docs/math.md §9), and the node just beyond the
  // face holds w. Its list names the box; a face leaf there is crossed the same way. {} when a
  // hop does not confirm the distance (the bound U(p) gave it, or a damaged file), or after
  // kMaxFaceHops (ties can lead back and forth).
  static constexpr int kMaxFaceHops = 8;
  BlackNode nodeThroughFaces(Node n, int face, const double* v, double dist) const {
    double w[D];
    uint32_t cell[D];
    for (int a = 0; a < D; ++a) w[a] = v[a];
    double travelled = 0;  // |v - w|, voxels
    for (int hop = 0; hop < kMaxFaceHops; ++hop) {
      if (hop > 0) {
        const fmt::NodeRecord& r = record(n);
        const double value = 0.5 * throughFaces(r, n, w, bounds(r, n, w).upper, kInf, -1.0, &face);
        if (std::fabs(value + travelled - dist) > 1e-9 * (1.0 + dist)) return {};
      }
      if (face < 0) return {};
      const int a = face >> 1;
      const bool high = face & 1;
      const double plane = high ? double(n.base[a]) + n.size : double(n.base[a]);
      travelled += std::fabs(plane - w[a]);
      w[a] = plane;
      // The voxel beyond the face next to w, on n's side of any other plane w lies on: a voxel
      // of the node across the face. (Taking the voxel above w on every axis can lead back and
      // forth between two nodes when w lies on an edge and the box is beyond both.)
      if (!high && n.base[a] == 0) return {};
      for (int b = 0; b < D; ++b) {
        const double inside = std::min(std::max(std::floor(w[b]), double(n.base[b])), double(n.base[b] + n.size - 1));
        cell[b] = static_cast<uint32_t>(inside);
      }
      cell[a] = high ? n.base[a] + n.size : n.base[a] - 1;
      for (int b = 0; b < D; ++b)
        if (cell[b] < m.gridLo[b] || cell[b] >= m.gridHi[b]) return {};
      const uint64_t beyond = morton::encode<D>(cell);
      n = nodeOf(beyond, cell);
      const fmt::NodeRecord& next = record(n);
      if (next.kind() != NodeKind::Faces) return nodeWithoutSearch(next, beyond, cell, v, dist);
    }
    return {};
  }

  // A box at distance at most `radius` (voxels) from v, found in the box tree nearest child
  // first; -1 when there is none. Every box is within the clamped section, whatever the bounds
  // say, and the walk is bounded by the tree's depth.
  int64_t boxWithin(const double* v, double radius, Metric metric = Metric::L1) const {
    double best = radius;
    return searchBoxTree(v, best, metric, /*first=*/true);
  }

  // Distance in voxels from v to the box [lo, hi] (int32 voxel corners) in `metric`.
  static double boxDistance(const int32_t* lo, const int32_t* hi, const double* v, Metric metric) {
    double l1 = 0, squares = 0;
    for (int a = 0; a < D; ++a) {
      const double gap = 0.5 * gapInHalfVoxels(lo[a], hi[a], v[a]);
      l1 += gap;
      squares += gap * gap;
    }
    return metric == Metric::L1 ? l1 : std::sqrt(squares);
  }

  // The box tree walked nearest child first for the box nearest to v within `best` (voxels; on
  // return the distance found), or with `first` the first box within it; -1 when there is none.
  // Every box is within the clamped section, whatever the bounds say, and the walk is bounded
  // by the tree's depth.
  int64_t searchBoxTree(const double* v, double& best, Metric metric, bool first) const {
    if (t.boxCount == 0 || t.boxTree == nullptr) return -1;
    struct Pending {
      uint64_t node, first, count;
      int depth;
      double distance;  // key (below) of the node's bounds
    };
    Pending stack[2 * 64];
    int top = 0;
    // The walk prunes by a key cheaper than the distance: the L1 distance itself, in Euclidean
    // the sum of squared gaps (no square root per node), against best's key widened by a
    // rounding error, so that no box at distance <= best is ever pruned. Boxes that pass are
    // compared by their distance, as the answer is.
    const bool squares = metric == Metric::Euclidean;
    auto keyOf = [&](const int32_t* b) {
      double l1 = 0, sum = 0;
      for (int a = 0; a < D; ++a) {
        const double gap = 0.5 * gapInHalfVoxels(b[a], b[D + a], v[a]);
        l1 += gap;
        sum += gap * gap;
      }
      return squares ? sum : l1;
    };
    auto boundOf = [&](double distance) { return squares ? distance * distance * (1 + 1e-12) : distance; };
    double bound = boundOf(best);
    stack[top++] = {0, 0, t.boxCount, 0, keyOf(t.boxTree)};
    int64_t found = -1;
    while (top > 0) {
      const Pending n = stack[--top];
      if (n.distance > bound) continue;
      if (n.count <= fmt::kBoxTreeLeafBoxes) {
        for (uint64_t i = n.first; i < n.first + n.count; ++i) {
          const int32_t* box = t.boxes + 2 * D * i;
          if (keyOf(box) > bound) continue;
          const double d = boxDistance(box, box + D, v, metric);
          if (d <= best && (found < 0 || d < best)) {
            best = d;
            bound = boundOf(best);
            found = static_cast<int64_t>(i);
            if (first) return found;
          }
        }
        continue;
      }
      const uint64_t half = n.count / 2;
      const int depth = n.depth + 1;
      if (depth >= 64 || top + 2 > static_cast<int>(sizeof stack / sizeof stack[0])) break;
      // half is boxCount >> depth or one more (the tree's shape, format::boxTreeNodes).
      const uint64_t leftNodes = m.boxTreeNodesAt[depth][half == (t.boxCount >> depth) ? 0 : 1];
      const uint64_t rightNode = n.node + 1 + leftNodes;
      const Pending left{n.node + 1, n.first, half, depth, keyOf(t.boxTree + 2 * D * (n.node + 1))};
      const Pending right{rightNode, n.first + half, n.count - half, depth, keyOf(t.boxTree + 2 * D * rightNode)};
      // The nearer child is popped first.
      if (left.distance <= right.distance) stack[top++] = right, stack[top++] = left;
      else stack[top++] = left, stack[top++] = right;
    }
    return found;
  }

  // The Euclidean distance in voxels at v (docs/math.md §8): the L1 distance d1 bounds it,
  // d1 / sqrt(D) <= d2 <= d1, and the box tree is searched for the nearest box within d1.
  // `box` receives that box, or -1 when d2 is 0 or infinite.
  double euclideanInVoxels(const double* v, int64_t& box) const {
    box = -1;
    uint32_t cell[D];
    const uint64_t code = voxelOf(v, cell);
    const Node n = nodeOf(code, cell);
    const double d1 = 0.5 * distanceInHalfVoxels(n, code, v);
    if (d1 == 0.0 || !std::isfinite(d1)) return d1;
    // Widened by a rounding error: a box exactly at d1 (a nearest point straight along an axis)
    // must be found although its square root may round up. The node's own candidates usually
    // hold the nearest box in L2 too: starting from the best of them, the walk only has to
    // confirm it.
    double best = d1 * (1 + 1e-12);
    box = nearestListed(record(n), v, best);
    const int64_t nearer = searchBoxTree(v, best, Metric::Euclidean, false);
    if (nearer >= 0) box = nearer;
    return box >= 0 ? std::min(best, d1) : d1;
  }

  // Of the boxes node record r lists (a list leaf's, a mixed cell's, a brick's, one box), the one
  // nearest to v in L2 within `best` (updated), or -1.
  int64_t nearestListed(const fmt::NodeRecord& r, const double* v, double& best) const {
    ListView view;
    uint32_t one = 0;
    switch (r.kind()) {
      case NodeKind::List: view = listAt(r.item()); break;
      case NodeKind::Brick:
        if (const fmt::Brick* brick = brickOf(r)) view = listAt(brick->list);
        break;
      case NodeKind::Box:
        one = r.item();
        view = {&one, 1};
        break;
      default: break;
    }
    int64_t found = -1;
    for (uint64_t i = 0; i < view.count; ++i) {
      const uint64_t b = view.boxes[i];
      if (b >= t.boxCount) continue;
      const int32_t* lo = t.boxes + 2 * D * b;
      const double d = boxDistance(lo, lo + D, v, Metric::Euclidean);
      if (d <= best) best = d, found = static_cast<int64_t>(b);
    }
    return found;
  }

  // check() for a round sphere: the L1 answers settle it outside the band d1 in (r, sqrt(D)*r],
  // and only there the box tree is asked for a box within r.
  Status checkEuclidean(const double* p, double r) const {
    Pending q;
    if (!locate(p, r * std::sqrt(double{D}) * (1 + 1e-12), q)) return Status::Outside;
    if (decide(q) == Status::Free) return Status::Free;  // d1 > sqrt(D) r, so d2 >= d1 / sqrt(D) > r
    const double rv = r * m.invVoxelSize;
    const Node n = nodeOf(q.code, q.cell);  // not free: decide() got past the TopLower byte and set q.code
    if (0.5 * distanceInHalfVoxels(n, q.code, q.v) <= rv) return Status::Collision;  // d2 <= d1 <= r
    // A listed box within r is a witness; only a free answer needs the whole tree.
    double best = rv;
    if (nearestListed(record(n), q.v, best) >= 0) return Status::Collision;
    return searchBoxTree(q.v, best, Metric::Euclidean, true) >= 0 ? Status::Collision : Status::Free;
  }

  double distance(const double* p, Metric metric) const {
    if (metric == Metric::L1) return distance(p);
    double v[D];
    if (!toVoxels(p, v)) return std::numeric_limits<double>::quiet_NaN();
    int64_t box;
    return euclideanInVoxels(v, box) * m.voxelSize;
  }

  // The point of the node (base voxel `code`, edge 2^height) nearest to v, in world units: the
  // clamp of v onto it, nearest in every metric.
  void nearestPointOf(uint64_t code, int height, const double* v, double* out) const {
    uint32_t base[D];
    morton::decode<D>(code, base);
    const double size = static_cast<double>(uint64_t{1} << height);
    for (int a = 0; a < D; ++a) out[a] = m.origin[a] + std::min(std::max(v[a], double(base[a])), base[a] + size) * m.voxelSize;
  }

  Hit closest(const double* p, Metric metric) const {
    if (metric == Metric::L1) return closest(p);
    Hit hit;
    double v[D];
    if (!toVoxels(p, v)) {
      hit.distance = std::numeric_limits<double>::quiet_NaN();
      return hit;
    }
    int64_t box;
    const double dist = euclideanInVoxels(v, box);
    hit.distance = dist * m.voxelSize;
    hit.status = dist == 0.0 ? Status::Collision : Status::Free;
    if (box < 0 && dist == 0.0) {  // inside an obstacle: the black node holding p, in either metric
      const Hit inside = closest(p);
      hit.morton = inside.morton;
      hit.depth = inside.depth;
      for (int a = 0; a < 3; ++a) hit.point[a] = inside.point[a];
      return hit;
    }
    if (box < 0) return hit;
    const BlackNode found = blackNodeInBox(static_cast<uint64_t>(box), v);
    if (found.height >= 0) {
      hit.morton = found.code;
      hit.depth = m.levels - found.height;
      nearestPointOf(found.code, found.height, v, hit.point);
    }
    return hit;
  }

  bool gradient(const double* p, Metric metric, double* g) const {
    for (int a = 0; a < D; ++a) g[a] = 0.0;
    const Hit h = closest(p, metric);
    if (!h.found() || h.distance == 0.0 || !std::isfinite(h.distance)) return false;
    double norm = 0;
    for (int a = 0; a < D; ++a) {
      g[a] = p[a] - h.point[a];
      norm += metric == Metric::L1 ? std::fabs(g[a]) : g[a] * g[a];
    }
    norm = metric == Metric::L1 ? norm : std::sqrt(norm);
    if (!(norm > 0)) {
      for (int a = 0; a < D; ++a) g[a] = 0.0;
      return false;
    }
    for (int a = 0; a < D; ++a) g[a] /= norm;
    return true;
  }

  Hit closest(const double* p) const {
    Hit hit;
    double v[D];
    if (!toVoxels(p, v)) {
      hit.distance = std::numeric_limits<double>::quiet_NaN();
      return hit;
    }
    uint32_t cell[D];
    const uint64_t code = voxelOf(v, cell);
    const Node n = nodeOf(code, cell);
    int face;
    const double dist = 0.5 * distanceInHalfVoxels(n, code, v, &face);
    hit.distance = dist * m.voxelSize;
    hit.status = dist == 0.0 ? Status::Collision : Status::Free;
    if (!std::isfinite(dist)) return hit;
    const fmt::NodeRecord& r = record(n);
    BlackNode found = nodeWithoutSearch(r, code, cell, v, dist);
    if (found.height < 0 && face >= 0) found = nodeThroughFaces(n, face, v, dist);
    if (found.height < 0) {
      // The box tree names a box at the distance; its voxel nearest to v gives the node.
      const int64_t box = boxWithin(v, dist + 1e-9 * (1.0 + dist));
      if (box >= 0) {
        const uint32_t one = static_cast<uint32_t>(box);
        found = nodeFromList({&one, 1}, v, dist);
      }
    }
    if (found.height < 0) {  // a damaged file: search the octree itself
      Search s;
      s.radius = dist + 1e-9 * (1.0 + dist);
      s.inner = dist - 1e-9 * (1.0 + dist);
      s.splits = t.nodeCount;
      searchBlack(v, 0, m.levels, s);
      if (s.best <= s.radius) found = s.node;
    }
    if (found.height >= 0) {
      hit.morton = found.code;
      hit.depth = m.levels - found.height;
      nearestPointOf(found.code, found.height, v, hit.point);
    }
    return hit;
  }

  uint64_t nodeAt(const double* p) const {
    double v[D];
    if (!toVoxels(p, v)) return Map::kNoNode;
    uint32_t cell[D];
    const uint64_t code = voxelOf(v, cell);
    return nodeOf(code, cell).index;
  }
};

double Map::distance(const double* p) const {
  return s_.dimension == 2 ? QueryEngine<2>(*this).distance(p) : QueryEngine<3>(*this).distance(p);
}

Status Map::check(const double* p, double r) const {
  return s_.dimension == 2 ? QueryEngine<2>(*this).check(p, r) : QueryEngine<3>(*this).check(p, r);
}

bool Map::collides(const double* p, double r) const { return check(p, r) != Status::Free; }

void Map::check(const double* points, const double* radii, size_t n, Status* out) const {
  const auto emit = [out](size_t i, Status s) { out[i] = s; };
  if (s_.dimension == 2) QueryEngine<2>(*this).checkBatch(points, radii, n, emit);
  else QueryEngine<3>(*this).checkBatch(points, radii, n, emit);
}

void Map::collides(const double* points, const double* radii, size_t n, bool* out) const {
  const auto emit = [out](size_t i, Status s) { out[i] = s != Status::Free; };
  if (s_.dimension == 2) QueryEngine<2>(*this).checkBatch(points, radii, n, emit);
  else QueryEngine<3>(*this).checkBatch(points, radii, n, emit);
}

void Map::distance(const double* points, size_t n, double* out) const {
  if (s_.dimension == 2) QueryEngine<2>(*this).distanceBatch(points, n, out);
  else QueryEngine<3>(*this).distanceBatch(points, n, out);
}

Hit Map::closest(const double* p) const {
  return s_.dimension == 2 ? QueryEngine<2>(*this).closest(p) : QueryEngine<3>(*this).closest(p);
}

double Map::distance(const double* p, Metric metric) const {
  return s_.dimension == 2 ? QueryEngine<2>(*this).distance(p, metric) : QueryEngine<3>(*this).distance(p, metric);
}

Status Map::check(const double* p, double r, Metric metric) const {
  if (metric == Metric::L1) return check(p, r);
  return s_.dimension == 2 ? QueryEngine<2>(*this).checkEuclidean(p, r) : QueryEngine<3>(*this).checkEuclidean(p, r);
}

bool Map::collides(const double* p, double r, Metric metric) const { return check(p, r, metric) != Status::Free; }

Hit Map::closest(const double* p, Metric metric) const {
  return s_.dimension == 2 ? QueryEngine<2>(*this).closest(p, metric) : QueryEngine<3>(*this).closest(p, metric);
}

bool Map::gradient(const double* p, Metric metric, double* g) const {
  return s_.dimension == 2 ? QueryEngine<2>(*this).gradient(p, metric, g) : QueryEngine<3>(*this).gradient(p, metric, g);
}

// The Euclidean batches answer one point at a time: their band queries walk the box tree, whose
// reads do not follow the four steps the L1 batches overlap.
void Map::check(const double* points, const double* radii, size_t n, Status* out, Metric metric) const {
  if (metric == Metric::L1) return check(points, radii, n, out);
  for (size_t i = 0; i < n; ++i) out[i] = check(points + i * s_.dimension, radii[i], metric);
}

void Map::collides(const double* points, const double* radii, size_t n, bool* out, Metric metric) const {
  if (metric == Metric::L1) return collides(points, radii, n, out);
  for (size_t i = 0; i < n; ++i) out[i] = check(points + i * s_.dimension, radii[i], metric) != Status::Free;
}

void Map::distance(const double* points, size_t n, double* out, Metric metric) const {
  for (size_t i = 0; i < n; ++i) out[i] = distance(points + i * s_.dimension, metric);
}

uint64_t Map::nodeAt(const double* p) const {
  return s_.dimension == 2 ? QueryEngine<2>(*this).nodeAt(p) : QueryEngine<3>(*this).nodeAt(p);
}

size_t Map::locationalCode(uint64_t morton, int depth, char* buffer, size_t size) const {
  const int digits = std::max(0, std::min(depth, s_.levels));
  const int d = s_.dimension;
  for (int j = 0; j < digits; ++j) {
    if (static_cast<size_t>(j) + 1 >= size) break;
    const int shift = d * (s_.levels - 1 - j);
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
