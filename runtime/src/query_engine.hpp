// The query engine shared by the runtime's query files (as zstd's decoder shares one internal
// header): find the node holding a point, then answer from the node's bounds (docs/math.md §4)
// or, when they do not decide, from its items: a brick's black bits and candidate list, a leaf's
// candidate list (§6) or its face functions (§1-3). No allocation, no I/O; every index read from
// the file is clamped to its section.
//
// The lookup and the L1 steps are inline here, as every query starts with them. The rest is
// defined in one file per job and instantiated there for D = 2 and 3:
//   l1_query.cpp          the L1 batches, nodeAt(), locationalCode()
//   closest_query.cpp     closest(): the black node at the distance (§9)
//   box_tree_search.cpp   the box tree's nearest and first-within walks
//   euclidean_query.cpp   Euclidean distance, sphere checks, closest() and gradient() (§8)
// Private: not installed, included only by runtime/src.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "eodm/detail/region_function.hpp"
#include "eodm/eodm.hpp"
#include "eodm/format.hpp"
#include "eodm/morton.hpp"
#include "swept_sphere.hpp"

namespace eodm {

namespace fmt = eodm::format;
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

  // A node of the box tree (format.hpp, BoxTree) as its walks see it: its index, its boxes, its
  // depth. The two children of an inner node (count > kBoxTreeLeafBoxes) follow from the box
  // count alone; false past the deepest level a well-formed tree has.
  struct BoxTreeNode {
    uint64_t node, first, count;
    int depth;
  };
  bool boxTreeChildren(const BoxTreeNode& n, BoxTreeNode& left, BoxTreeNode& right) const {
    const uint64_t half = n.count / 2;
    const int depth = n.depth + 1;
    if (depth >= 64) return false;
    // half is boxCount >> depth or one more (the tree's shape, format::boxTreeNodes).
    const uint64_t leftNodes = m.boxTreeNodesAt[depth][half == (t.boxCount >> depth) ? 0 : 1];
    left = {n.node + 1, n.first, half, depth};
    right = {n.node + 1 + leftNodes, n.first + half, n.count - half, depth};
    return true;
  }
  const int32_t* boundsOf(const BoxTreeNode& n) const { return t.boxTree + 2 * D * n.node; }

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

  // The boxes among which, at every point of a node, some box nearest in L2 lies (docs/math.md
  // §8): its list and the list's Euclidean part, or a Box node's one box. Not copyable: `listed`
  // may point at `one`.
  struct EuclideanCandidates {
    ListView listed, extra;
    uint32_t one = 0;
    EuclideanCandidates() = default;
    EuclideanCandidates(const EuclideanCandidates&) = delete;
  };
  // False when the file leaves the node's Euclidean distance to the box tree: a face or bounded
  // leaf, a list without its Euclidean part, a file before 2.3.
  bool euclideanCandidates(const fmt::NodeRecord& r, EuclideanCandidates& c) const {
    if (!m.euclideanLists) return false;
    uint64_t at = 0;
    switch (r.kind()) {
      case NodeKind::Box:
        if (r.item() >= t.boxCount) return false;
        c.one = r.item();
        c.listed = {&c.one, 1};
        c.extra = {};
        return true;
      case NodeKind::List: at = r.item(); break;
      case NodeKind::Brick:
        if (const fmt::Brick* brick = brickOf(r)) at = brick->list;
        else return false;
        break;
      default: return false;
    }
    c.listed = listAt(at);
    const uint64_t part = at + 1 + c.listed.count;
    if (c.listed.count == 0 || part >= t.listCount || t.lists[part] == fmt::kNoEuclideanList) return false;
    c.extra.boxes = t.lists + part + 1;
    c.extra.count = std::min<uint64_t>(t.lists[part], t.listCount - part - 1);
    return true;
  }

  // gradient() where the node holding v (in voxels) names its nearest boxes in `metric`, outside
  // obstacles; false elsewhere, and there closest() is asked.
  bool gradientFromLists(const double* v, Metric metric, double* g) const;
  // gradient() at v inside an obstacle, off its surface; false elsewhere.
  bool gradientInside(const double* v, Metric metric, double* g) const;

  // The boxes among which some box nearest in `metric` lies at every white point of the node:
  // in L1 its list (§6), a Box node's one box; in L2 with the list's Euclidean part (§8). False
  // for a node without them (a face or bounded leaf, a list without its part; a black node).
  bool candidatesIn(const fmt::NodeRecord& r, Metric metric, EuclideanCandidates& c) const {
    if (metric == Metric::Euclidean) return euclideanCandidates(r, c);
    switch (r.kind()) {
      case NodeKind::Box:
        if (r.item() >= t.boxCount) return false;
        c.one = r.item();
        c.listed = {&c.one, 1};
        return true;
      case NodeKind::List: c.listed = listAt(r.item()); return true;
      case NodeKind::Brick:
        if (const fmt::Brick* brick = brickOf(r)) return c.listed = listAt(brick->list), true;
        return false;
      default: return false;
    }
  }

  // The squared L2 distance in voxels from v to box b (b < boxCount).
  double boxSquaredDistance(uint64_t b, const double* v) const {
    const int32_t* box = t.boxes + 2 * D * b;
    double s = 0;
    for (int a = 0; a < D; ++a) {
      const double gap = 0.5 * gapInHalfVoxels(box[a], box[D + a], v[a]);
      s += gap * gap;
    }
    return s;
  }

  // Of the listed boxes, the one nearest to v in L2 if nearer than `bestSquared` (updated: its
  // squared distance), else -1.
  int64_t nearestSquared(ListView l, const double* v, double& bestSquared) const {
    int64_t found = -1;
    for (uint64_t i = 0; i < l.count; ++i) {
      const uint64_t b = l.boxes[i];
      if (b >= t.boxCount) continue;
      const double s = boxSquaredDistance(b, v);
      if (s < bestSquared) bestSquared = s, found = static_cast<int64_t>(b);
    }
    return found;
  }

  // Whether some listed box lies within L2 distance r (voxels) of v, contact included.
  bool anyWithin(ListView l, const double* v, double r) const {
    for (uint64_t i = 0; i < l.count; ++i)
      if (l.boxes[i] < t.boxCount && std::sqrt(boxSquaredDistance(l.boxes[i], v)) <= r) return true;
    return false;
  }

  // How much of the cube [base, base + size) (voxels) the listed boxes cover, counting at most
  // up to its volume. The boxes are disjoint, so their parts add up (a damaged file may make it
  // too large, never a wild read).
  uint64_t coveredVolume(const ListView& l, const int64_t* base, int64_t size) const {
    const uint64_t volume = uint64_t{1} << (D * __builtin_ctzll(static_cast<uint64_t>(size)));
    uint64_t covered = 0;
    for (uint64_t i = 0; i < l.count && covered < volume; ++i) {
      if (l.boxes[i] >= t.boxCount) continue;
      const int32_t* box = t.boxes + 2 * D * uint64_t{l.boxes[i]};
      uint64_t part = 1;
      for (int a = 0; a < D && part; ++a) {
        const int64_t from = std::max<int64_t>(base[a], box[a]), to = std::min<int64_t>(base[a] + size, box[D + a]);
        part = to > from ? part * static_cast<uint64_t>(to - from) : 0;
      }
      covered += part;
    }
    return covered;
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

  // A NaN or negative radius is taken as infinite: it collides wherever the map has an
  // obstacle, so that a caller's bad number fails closed (eodm.hpp, "Radii").
  static double failClosed(double r) { return r >= 0 ? r : kInf; }

  // Step 1: false when p is outside the world.
  bool locate(const double* p, double r, Pending& q) const {
    if (!toVoxels(p, q.v)) return false;
    locateAt(r, q);
    return true;
  }
  // The same for q.v already in voxels.
  void locateAt(double r, Pending& q) const {
    q.rInHalfVoxels = 2.0 * failClosed(r) * m.invVoxelSize;
    cellOf(q.v, q.cell);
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
  // check() of a point already in voxels, v within the extent as toVoxels() gives it: an atlas
  // has them from finding the tile, whose frame is its own.
  Status checkAt(const double* v, double r) const {
    Pending q;
    for (int a = 0; a < D; ++a) q.v[a] = v[a];
    locateAt(r, q);
    return decide(q);
  }

  // The queries a batch call takes each step for together: enough misses in flight to hide DRAM
  // latency, and a few KiB of state.
  static constexpr size_t kGroup = 16;

  // check() over n points (D coordinates each, packed) and n radii, `emit(i, status)` for each.
  template <class Emit>
  void checkBatch(const double* points, const double* radii, size_t n, Emit emit) const;

  double distance(const double* p) const {
    double v[D];
    if (!toVoxels(p, v)) return std::numeric_limits<double>::quiet_NaN();
    return 0.5 * distanceInHalfVoxels(v) * m.voxelSize;
  }

  // distance() over n points (D coordinates each, packed) into out, the same answers: the
  // queries of a group take each step together, top cell, node, items, the items' next reads,
  // and each step starts the reads of the next (as checkBatch() does), so that a large map's
  // cache misses overlap across queries instead of queueing.
  void distanceBatch(const double* points, size_t n, double* out) const;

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

  // The 2^D children of the cube at `base` (edge 2 half voxels), nearest first: their
  // distances (distanceOf(childBase)) into distance[c] and their order into order[], by an
  // insertion sort of at most eight. The octree searches visit children in this order.
  static constexpr int kChildren = 1 << D;
  template <class DistanceOf>
  static void childrenNearestFirst(const uint32_t* base, uint32_t half, DistanceOf distanceOf, double* distance,
                                   int* order) {
    for (int c = 0; c < kChildren; ++c) {
      uint32_t childBase[D];
      for (int a = 0; a < D; ++a) childBase[a] = base[a] + (((c >> a) & 1) ? half : 0);
      distance[c] = distanceOf(childBase);
      int j = c;
      while (j > 0 && distance[order[j - 1]] > distance[c]) order[j] = order[j - 1], --j;
      order[j] = c;
    }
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
  BlackNode blackLeafInList(ListView l, const Node& n, const uint32_t* cell) const;

  // The black node of the canonical tree that holds voxel `cell` (code `code`), if it is black:
  // a Black node itself, or inside a brick the largest aligned block of black voxels around it.
  BlackNode blackNodeAt(uint64_t code, const uint32_t* cell) const;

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
  void searchBrick(const double* v, const fmt::Brick& brick, uint64_t code, int height, Search& s) const;

  // Bounded search of the implicit octree for a black node at the known distance (as in the
  // thesis, the node is looked for once the distance is known): nearest children first, and done
  // at the first black node within the radius. Recursion depth is at most `levels`.
  void searchBlack(const double* v, uint64_t code, int height, Search& s) const;

  // A black node at distance `dist` (voxels) from v found without a search: inside the node's
  // nearest listed box, the voxel closest to v.
  BlackNode nodeFromList(ListView l, const double* v, double dist) const;

  // The black node holding the voxel of box b (b < boxCount) nearest to v, in any metric: the
  // box's point nearest to v is v clamped to it, and that voxel's node holds that point.
  BlackNode blackNodeInBox(uint64_t b, const double* v) const;

  // The black node at distance `dist` (voxels) from v that node record r's items name without a
  // search: the black node holding v, or one in the nearest of its listed boxes; {} for a face
  // leaf.
  BlackNode nodeWithoutSearch(const fmt::NodeRecord& r, uint64_t code, const uint32_t* cell, const double* v,
                              double dist) const;

  // In face leaf n, the black node at distance `dist` (voxels) from v without searching the box
  // tree. `face` is the leaf's face whose function gives the distance: the nearest box lies
  // wholly beyond it, so the point w where v's path straight to that face meets it has that box
  // among its nearest (dist(w) = dist - |v - w|, docs/math.md §9), and the node just beyond the
  // face holds w. Its list names the box; a face leaf there is crossed the same way. {} when a
  // hop does not confirm the distance (the bound U(p) gave it, or a damaged file), or after
  // kMaxFaceHops (ties can lead back and forth).
  static constexpr int kMaxFaceHops = 8;
  BlackNode nodeThroughFaces(Node n, int face, const double* v, double dist) const;

  // A box at distance at most `radius` (voxels) from v, found in the box tree nearest child
  // first; -1 when there is none. Every box is within the clamped section, whatever the bounds
  // say, and the walk is bounded by the tree's depth.
  int64_t boxWithin(const double* v, double radius, Metric metric = Metric::L1) const;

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
  int64_t searchBoxTree(const double* v, double& best, Metric metric, bool first) const;

  // The Euclidean distance in voxels at v (docs/math.md §8): the L1 distance d1 bounds it,
  // d1 / sqrt(D) <= d2 <= d1, and the box tree is searched for the nearest box within d1.
  // `box` receives that box, or -1 when d2 is 0 or infinite.
  double euclideanInVoxels(const double* v, int64_t& box) const;

  // Of the boxes node record r lists (a list leaf's, a mixed cell's, a brick's, one box), the one
  // nearest to v in L2 within `best` (updated), or -1.
  int64_t nearestListed(const fmt::NodeRecord& r, const double* v, double& best) const;

  // check() for a round sphere: the L1 answers settle it outside the band d1 in (r, sqrt(D)*r],
  // and only there the box tree is asked for a box within r.
  Status checkEuclidean(const double* p, double r) const;
  // The same at v, a point of the closed extent in voxels, for the radius rv in voxels (>= 0).
  Status checkEuclideanAt(const double* v, double rv) const;

  // Map::distanceLowerBound: the TopLower byte bounds d1 over its cell from below, and
  // d2 >= d1 / sqrt(D); shrunk by a rounding margin so that it never exceeds the exact answer.
  double distanceLowerBound(const double* p, Metric metric) const {
    double v[D];
    if (!toVoxels(p, v)) return std::numeric_limits<double>::quiet_NaN();
    uint32_t cell[D];
    cellOf(v, cell);
    const double l1 = 0.5 * static_cast<double>(uint32_t{topLowerOf(cell)} << m.boundShift) * m.voxelSize;
    return (metric == Metric::L1 ? l1 : l1 / std::sqrt(double{D})) * (1 - 1e-12);
  }

  double distance(const double* p, Metric metric) const {
    if (metric == Metric::L1) return distance(p);
    double v[D];
    if (!toVoxels(p, v)) return std::numeric_limits<double>::quiet_NaN();
    return distanceAt(v, metric);
  }
  // distance() of a point already in voxels, as checkAt() takes it.
  double distanceAt(const double* v, Metric metric) const {
    if (metric == Metric::L1) return 0.5 * distanceInHalfVoxels(v) * m.voxelSize;
    int64_t box;
    return euclideanInVoxels(v, box) * m.voxelSize;
  }

  // The point of the node (base voxel `code`, edge 2^height) nearest to v, in world units: the
  // clamp of v onto it, nearest in every metric.
  void nearestPointOf(uint64_t code, int height, const double* v, double* out) const;

  Hit closest(const double* p, Metric metric) const;

  bool gradient(const double* p, Metric metric, double* g) const;

  Hit closest(const double* p) const;

  uint64_t nodeAt(const double* p) const;

  // --- The signed distance (signed_query.cpp, docs/math.md §10) ---

  // The free space nearest to a point: the white points of the extent. The search walks the
  // implicit octree nearest cube first and prunes cubes no nearer than `best`.
  struct FreeSearch {
    Metric metric;
    double best = kInf;  // voxels: the distance to the nearest free point found so far
    double point[D];     // that point, voxels
    // Cubes the search may still split: bounds the work in a damaged file, as Search::splits.
    uint64_t splits;
  };

  // Distance in voxels from v to the box [lo, hi] (double corners) in `metric`, and the box's
  // nearest point to v (v clamped to it, nearest in every metric).
  static double nearestInBox(const double* v, const double* lo, const double* hi, Metric metric, double* at) {
    double l1 = 0, squares = 0;
    for (int a = 0; a < D; ++a) {
      at[a] = std::min(std::max(v[a], lo[a]), hi[a]);
      const double gap = std::fabs(v[a] - at[a]);
      l1 += gap;
      squares += gap * gap;
    }
    return metric == Metric::L1 ? l1 : std::sqrt(squares);
  }

  // The part of the cube [base, base + size] inside the extent, as [lo, hi]; false when that
  // part has no volume (free space beyond the extent does not count, §10).
  bool cubeInExtent(const uint32_t* base, double size, double* lo, double* hi) const {
    for (int a = 0; a < D; ++a) {
      lo[a] = std::max<double>(base[a], m.extentLo[a]);
      hi[a] = std::min<double>(base[a] + size, m.extentHi[a]);
      if (!(lo[a] < hi[a])) return false;
    }
    return true;
  }

  // Offers the free cube [base, base + size] (clamped to the extent) to the search.
  void offerFree(const double* v, const uint32_t* base, double size, FreeSearch& s) const;
  // The free voxels of a brick's part [code, code + 2^(D*height)).
  void searchFreeInBrick(const double* v, const fmt::Brick& brick, uint64_t code, int height, FreeSearch& s) const;
  // The part of cube (code, height) that the listed boxes do not cover: a mixed cell's white
  // leaves, the whole cube for a white leaf's list (no listed box meets a white leaf).
  void searchFreeInList(const double* v, ListView l, uint64_t code, int height, FreeSearch& s) const;
  void searchFree(const double* v, uint64_t code, int height, FreeSearch& s) const;

  // The distance in voxels from v to the nearest free point, which goes to `nearest` (voxels)
  // when finite; +inf when the extent holds no free point nearer than `bound`. v may lie
  // anywhere in the world, also off the extent (an atlas asking a neighbouring tile).
  double freeDistanceInVoxels(const double* v, Metric metric, double* nearest, double bound = kInf) const;
  // The Morton code of the aligned cube of edge 2^height holding voxel `cell`.
  static uint64_t cubeCode(const uint32_t* cell, int height);

  // Positive outside obstacles (the distance), minus the distance to free space inside, 0 on a
  // surface; NaN outside the map.
  double signedDistance(const double* p, Metric metric) const;
  void signedDistanceBatch(const double* points, size_t n, double* out, Metric metric) const;

  // The direction out of an obstacle at a surface point v (signed distance 0): the sum of the
  // directions from v to the centres of the free voxels whose closed cubes hold v where that
  // leads into free voxels only, otherwise the direction to the first of them (docs/math.md
  // §10, "ties"). False when none is free.
  bool surfaceDirection(const double* v, double* dir) const;

  // closest()'s answer completed inside an obstacle: the signed distance and the nearest free
  // point (world units) in place of p.
  void completeInside(const double* v, Metric metric, Hit& hit) const;

  // --- Motion checks (motion_query.cpp, docs/math.md §11) ---

  // A sphere of radius r (voxels) at a + t dir (voxels), t in [0, 1] (swept_sphere.hpp, whose
  // walk along the segment Map and Atlas share).
  using Segment = detail::SweptSphere<D>;

  // The least t in [from, to] at which the sphere touches the box [lo, hi], or +inf.
  static double firstContactWithBox(const double* lo, const double* hi, const Segment& s, double from, double to);
  // The least t in [from, to] at which the sphere touches any box (the box tree's walk, the
  // node met first first), or +inf.
  double firstContactInTree(const Segment& s, double from, double to) const;
  // The least t at which the segment, for t in [from, to], enters the box b grown by r on every
  // side (a lower bound of its first contact with b), or +inf: the slab test.
  static double reachOfBox(const int32_t* b, const Segment& s, double from, double to);
  // The same as firstContactInTree, node by node along the segment: where the node names the
  // boxes nearest to its points (its list, with the Euclidean part in L2) only those are
  // solved; where its bound proves it free nothing is; elsewhere the tree answers (§11).
  double firstContactThroughNodes(const Segment& s, double from, double to) const;
  // The least t in [from, to], a span of the segment inside node n (entered at `from` through
  // the voxel of code `code`), at which the sphere touches, or +inf.
  double firstContactInNode(const Node& n, uint64_t code, const Segment& s, double from, double to) const;
  Motion firstContact(const double* from, const double* to, double r, Metric metric, bool anyContact = false) const;
};

}  // namespace eodm
