// The geometric half of Verify::Full (map_verify.cpp runs the structural half first, and calls
// this once per node it reaches): the black set the nodes describe is exactly the union of the
// stored boxes, and every stored bound holds against the boxes, measured exactly over the box tree.
// docs/format.md ("What Verify::Full proves") gives the argument; docs/math.md §4 and §6 the bounds.
//
// Everything is in half voxels (docs/math.md, "Setting"), so that node centres are integers and
// every distance is an exact int64: a box [lo, hi] is [2 lo, 2 hi] and a node of height k at
// base b is [2 b, 2 b + 2^(k+1)], its centre 2 b + 2^k.
#pragma once

#include <algorithm>
#include <cstdint>
#include <string>

#include "eodm/eodm.hpp"
#include "eodm/format.hpp"
#include "eodm/morton.hpp"
#include "open_failure.hpp"

namespace eodm::detail {

// The geometry's walks over the box tree have a budget of kStepsPerByte steps per byte of the
// file: a step is a box tree node visited, by any of the walks, or a box met by a mixed node or
// a brick. Without it the work is not bounded by the file:
// - the order of the boxes, which decides how well the tree prunes, is not checked: the writer's
//   median split leaves ties in any order, so its order is not a property of the file that
//   Verify::Full could recompute, and a check of the split alone would leave the cost to the
//   boxes' shape. A lying file whose boxes are permuted so that every tree node's bounds cover
//   the world, its bounds exact and every checksum right, makes every query visit every node:
//   N x n for N nodes and n boxes (0.93 MB verified in 0.84 s, 1.7 MB in 6.6 s);
// - mixed nodes sharing one long list meet its boxes once per node.
// With the budget the work is linear in the file whatever the order or the lists (a step costs
// at most about 55 ns, a mixed node's meeting: at most about 1.8 s per MB), and a file past it is
// refused. Honest maps take 1 to 6 steps per byte (the real scans of docs/fuzzing.md, "Verify's
// cost is bounded by the file"): a query prunes to a few paths of the tree, and a mixed node of
// a compiler-written map meets at most a brick's 64 boxes.
inline constexpr uint64_t kStepsPerByte = 32;

template <int D>
class ObstacleVerifier {
  using NodeKind = format::NodeKind;

 public:
  static constexpr int64_t kNone = INT64_MAX;  // no box at all

  // `tables` must have passed the structural checks: boxes inside the world, box tree bounds
  // exact, lists well formed; `sortedLists` is the Lists section with each list's boxes sorted.
  // `size` is the file's, whose bytes buy the walks' steps (kStepsPerByte; tests pass others).
  ObstacleVerifier(const Map::Tables& tables, const uint32_t* sortedLists, int levels, int boundShift,
                   const std::string& name, uint64_t size, uint64_t stepsPerByte = kStepsPerByte)
      : t_(tables), sortedLists_(sortedLists), shift_(boundShift), name_(name), stepsPerByte_(stepsPerByte),
        stepBudget_(size != 0 && stepsPerByte > UINT64_MAX / size ? UINT64_MAX : stepsPerByte * size) {
    // The boxes' total volume, which the black volume met along the walk must equal (finish()).
    // Disjoint boxes in the world hold at most its volume: past it they overlap, and the sum
    // stops there rather than overflow.
    const uint64_t world = uint64_t{1} << (D * levels);
    for (uint64_t i = 0; i < t_.boxCount && boxVolume_ <= world; ++i) {
      uint64_t v = 1;
      for (int a = 0; a < D; ++a) v *= static_cast<uint64_t>(box(i)[D + a] - box(i)[a]);
      boxVolume_ += v;
    }
  }

  // Node `i`, of height `height` at voxel `base`, as the leaf index places it.
  void node(uint64_t i, const uint32_t* base, int height, uint64_t where) {
    checkNode(i, base, height, where);
    charge(where);
  }

  // A top cell holding nodes [first, last]: its lower bound is at most theirs (0 where a node
  // holds black; outside nodes are never queried), which node() checked against the boxes.
  void topCell(const format::TopCell& cell, uint64_t first, uint64_t last, uint64_t where) const {
    uint16_t least = format::kUnbounded;
    for (uint64_t i = first; i <= last; ++i) {
      const format::NodeRecord& r = t_.nodes[i];
      const format::Brick* brick = r.kind() == NodeKind::Brick ? &t_.bricks[r.item()] : nullptr;
      if (r.kind() != NodeKind::Outside) least = std::min(least, format::nodeLowerBound(r, brick));
    }
    if (cell.lower > least) fail(name_, where, "top cell's lower bound exceeds its nodes' (" + std::to_string(cell.lower) +
                                                 " > " + std::to_string(least) + ")");
  }

  // A cell of TopLower's grid, of height `height` at voxel `base`: its byte is at most the least
  // distance over it (docs/format.md, TopLower). The search for a nearer box stops at the bound.
  void lowerGridCell(uint8_t byte, const uint32_t* base, int height, uint64_t where) const {
    const int64_t bound = int64_t{byte} << shift_;
    int64_t best = bound;
    const Region n = regionOf(base, height);
    if (bound > 0 && t_.boxCount > 0) nearestIn(n, 0, 0, t_.boxCount, gap(n, treeBounds(0)), best);
    if (best < bound) fail(name_, where, "TopLower byte " + std::to_string(byte) + " exceeds the distance over its cell");
    charge(where);
  }

  // After the walk: the black volume the nodes hold equals the boxes' volume. With every black
  // leaf and black brick voxel inside the boxes, that leaves no room for a box to reach into
  // white space or to overlap another.
  void finish(uint64_t where) const {
    if (blackVolume_ != boxVolume_)
      fail(name_, where,
           "the stored boxes hold " + std::to_string(boxVolume_) + " voxels but the black nodes " +
               std::to_string(blackVolume_) + " (the boxes must be disjoint and their union the black set)");
  }

  // The steps the walks took (see kStepsPerByte).
  uint64_t steps() const { return steps_; }

 private:
  void checkNode(uint64_t i, const uint32_t* base, int height, uint64_t where) {
    const format::NodeRecord& r = t_.nodes[i];
    Region n = regionOf(base, height);
    const std::string who = "node " + std::to_string(i);
    switch (r.kind()) {
      case NodeKind::Black:
        if (r.centre != 0 || r.lower != 0) fail(name_, where, who + " is black but its bounds are not 0");
        if (!insideOneBox(n, 0, 0, t_.boxCount))
          fail(name_, where, who + " is black but lies in no stored box (the boxes must cover every black leaf)");
        addBlack(uint64_t{1} << (D * height), where);
        return;
      case NodeKind::Outside:
        if (r.centre != format::kUnbounded || r.lower != format::kUnbounded)
          fail(name_, where, who + " is outside the extent but has bounds");
        return;
      case NodeKind::Brick: brick(t_.bricks[r.item()], r, n, who, where); return;
      case NodeKind::Box:
      case NodeKind::List: mixedPart(r, n, who, where); [[fallthrough]];
      default: centreAndLower(r, n, who, where); return;
    }
  }

  struct Region {
    int64_t lo[D], hi[D];  // half voxels, closed
  };

  // Past the budget after a node's or a cell's walks (one query's walk visits each tree node at
  // most once, so the overshoot is bounded by the tree too): the file is refused.
  void charge(uint64_t where) const {
    if (steps_ > stepBudget_)
      fail(name_, where, "the geometry's walks over the box tree take more than " + std::to_string(stepBudget_) +
                             " steps (tree nodes visited, boxes met), " + std::to_string(stepsPerByte_) +
                             " per byte of the file: no map this size needs that (a box tree that does not prune, "
                             "or mixed nodes sharing long lists)");
  }

  const int32_t* box(uint64_t i) const { return t_.boxes + 2 * D * i; }
  const int32_t* treeBounds(uint64_t node) const { return t_.boxTree + 2 * D * node; }

  static Region regionOf(const uint32_t* base, int height) {
    Region r;
    for (int a = 0; a < D; ++a) r.lo[a] = 2 * int64_t{base[a]}, r.hi[a] = r.lo[a] + (int64_t{2} << height);
    return r;
  }
  static Region centreOf(const Region& n) {
    Region c;
    for (int a = 0; a < D; ++a) c.lo[a] = c.hi[a] = (n.lo[a] + n.hi[a]) / 2;
    return c;
  }

  // L1 gap, in half voxels, between a region and the box (voxels) `b`.
  static int64_t gap(const Region& r, const int32_t* b) {
    int64_t g = 0;
    for (int a = 0; a < D; ++a)
      g += std::max<int64_t>(0, std::max(2 * int64_t{b[a]} - r.hi[a], r.lo[a] - 2 * int64_t{b[D + a]}));
    return g;
  }

  // The least gap from `r` to any box, by branch and bound over the box
  // tree, nearer child first: a node's bounds contain its boxes, so its gap bounds theirs from below.
  int64_t nearest(const Region& r) const {
    int64_t best = kNone;
    if (t_.boxCount > 0) nearestIn(r, 0, 0, t_.boxCount, gap(r, treeBounds(0)), best);
    return best;
  }
  void nearestIn(const Region& r, uint64_t node, uint64_t first, uint64_t count,
                 int64_t nodeGap, int64_t& best) const {
    ++steps_;
    if (nodeGap >= best) return;
    if (count <= format::kBoxTreeLeafBoxes) {
      for (uint64_t i = first; i < first + count; ++i) best = std::min(best, gap(r, box(i)));
      return;
    }
    const uint64_t half = count / 2;
    const uint64_t left = node + 1, right = node + 1 + format::boxTreeNodes(half);
    const int64_t leftGap = gap(r, treeBounds(left)), rightGap = gap(r, treeBounds(right));
    if (leftGap <= rightGap) {
      nearestIn(r, left, first, half, leftGap, best);
      nearestIn(r, right, first + half, count - half, rightGap, best);
    } else {
      nearestIn(r, right, first + half, count - half, rightGap, best);
      nearestIn(r, left, first, half, leftGap, best);
    }
  }

  // Whether one box contains `r` whole.
  bool insideOneBox(const Region& r, uint64_t node, uint64_t first, uint64_t count) const {
    auto contains = [&](const int32_t* b) {
      for (int a = 0; a < D; ++a)
        if (2 * int64_t{b[a]} > r.lo[a] || 2 * int64_t{b[D + a]} < r.hi[a]) return false;
      return true;
    };
    ++steps_;
    if (count == 0 || !contains(treeBounds(node))) return false;
    if (count <= format::kBoxTreeLeafBoxes) {
      for (uint64_t i = first; i < first + count; ++i)
        if (contains(box(i))) return true;
      return false;
    }
    const uint64_t half = count / 2;
    return insideOneBox(r, node + 1, first, half) ||
           insideOneBox(r, node + 1 + format::boxTreeNodes(half), first + half, count - half);
  }

  // Calls f(box index, overlap volume in voxels) for every box whose interior meets `r`'s.
  template <class F>
  void meeting(const Region& r, uint64_t node, uint64_t first, uint64_t count, F&& f) const {
    auto overlap = [&](const int32_t* b) {
      uint64_t v = 1;
      for (int a = 0; a < D; ++a) {
        const int64_t lo = std::max(2 * int64_t{b[a]}, r.lo[a]), hi = std::min(2 * int64_t{b[D + a]}, r.hi[a]);
        if (hi <= lo) return uint64_t{0};
        v *= static_cast<uint64_t>((hi - lo) / 2);
      }
      return v;
    };
    ++steps_;
    if (count == 0 || overlap(treeBounds(node)) == 0) return;
    if (count <= format::kBoxTreeLeafBoxes) {
      for (uint64_t i = first; i < first + count; ++i)
        if (const uint64_t v = overlap(box(i))) f(i, v);
      return;
    }
    const uint64_t half = count / 2;
    meeting(r, node + 1, first, half, f);
    meeting(r, node + 1 + format::boxTreeNodes(half), first + half, count - half, f);
  }

  // stored (units of 2^shift half voxels) <= exact (half voxels); kUnbounded stands for itself.
  bool atMost(uint16_t stored, int64_t exact) const {
    return exact == kNone || (int64_t{stored} << shift_) <= exact;
  }

  // §4: centre = dist(centre) rounded up to the unit (the runtime also takes centre - 1 units as
  // a lower bound there), kUnbounded only when there is no obstacle; lower <= the least distance
  // over the node.
  void centreAndLower(const format::NodeRecord& r, const Region& n, const std::string& who, uint64_t where) const {
    const int64_t dc = nearest(centreOf(n));
    if (dc == kNone) {
      if (r.centre != format::kUnbounded || r.lower != format::kUnbounded)
        fail(name_, where, who + " has finite bounds in a map without obstacles");
      return;
    }
    const int64_t unit = int64_t{1} << shift_;
    // kUnbounded reads as "no obstacle anywhere" (the runtime answers +inf): never with one.
    if (r.centre == format::kUnbounded || int64_t{r.centre} != (dc + unit - 1) / unit)
      fail(name_, where, who + "'s centre bound is " + std::to_string(r.centre) + " units where the distance at its centre is " +
                             std::to_string(dc) + " half voxels (units of " + std::to_string(unit) + ")");
    if (!atMost(r.lower, nearest(n)))
      fail(name_, where, who + "'s lower bound exceeds the distance to the nearest box");
  }

  // §6: a list may hold a mixed cell; every box with volume in it must be listed, and its black
  // volume counts. That volume is the sum of the boxes' overlaps with the cell because the boxes
  // are disjoint, which map_verify.cpp proved of them all at once (box_disjointness.hpp) before
  // the walk: the volume equation of finish() cannot see an overlap that both sides count twice.
  // The boxes met are distinct and each is listed, so a node costs at most its list's length.
  void mixedPart(const format::NodeRecord& r, const Region& n, const std::string& who, uint64_t where) {
    // The listed boxes, sorted once per list (map_verify.cpp, lists()): no copy per node.
    const uint32_t only = r.item();
    const uint32_t* first = r.kind() == NodeKind::Box ? &only : sortedLists_ + r.item() + 1;
    const uint32_t* last = r.kind() == NodeKind::Box ? &only + 1 : first + t_.lists[r.item()];
    meeting(n, 0, 0, t_.boxCount, [&](uint64_t b, uint64_t volume) {
      ++steps_;
      if (!std::binary_search(first, last, static_cast<uint32_t>(b)))
        fail(name_, where, who + " holds part of box " + std::to_string(b) + " but does not list it");
      addBlack(volume, where);
    });
  }

  // The black volume met so far, never past the boxes' (which finish() compares): a lying file
  // stops here rather than wrap the sum.
  void addBlack(uint64_t volume, uint64_t where) {
    blackVolume_ += volume;
    if (blackVolume_ > boxVolume_)
      fail(name_, where, "the black nodes hold more volume than the stored boxes (the boxes must be the black set)");
  }

  // A brick's black voxels are exactly the voxels the boxes cover (the rest of finish()'s
  // argument), and its lower bound holds over its white voxels.
  void brick(const format::Brick& b, const format::NodeRecord& r, const Region& n, const std::string& who,
             uint64_t where) {
    uint64_t covered = 0;
    meeting(n, 0, 0, t_.boxCount, [&](uint64_t i, uint64_t) {
      ++steps_;
      for (uint32_t v = 0; v < 64; ++v) {
        uint32_t at[D];
        morton::decode<D>(v, at);
        bool inside = true;
        for (int a = 0; a < D; ++a) {
          const int64_t x = n.lo[a] + 2 * int64_t{at[a]};  // the voxel [x, x + 2] in half voxels
          inside = inside && 2 * int64_t{box(i)[a]} <= x && x + 2 <= 2 * int64_t{box(i)[D + a]};
        }
        if (inside) covered |= uint64_t{1} << v;
      }
    });
    if ((covered & b.black) != b.black)
      fail(name_, where, who + " has black voxels that no stored box covers");
    if (r.centre != 0 || b.reserved != 0) fail(name_, where, who + " is a brick with a centre bound or reserved bits");
    addBlack(static_cast<uint64_t>(__builtin_popcountll(b.black)), where);
    // With black and white voxels, some white voxel touches a black one: the least distance is 0.
    const int64_t least = b.black == 0 ? nearest(n) : b.black == ~uint64_t{0} ? kNone : 0;
    if (!atMost(r.lower, least)) fail(name_, where, who + "'s lower bound exceeds the distance over its white voxels");
  }

  const Map::Tables& t_;
  const uint32_t* sortedLists_;
  int shift_;
  const std::string& name_;
  uint64_t boxVolume_ = 0;
  uint64_t blackVolume_ = 0;
  const uint64_t stepsPerByte_;
  const uint64_t stepBudget_;
  mutable uint64_t steps_ = 0;  // the walks' steps so far (kStepsPerByte)
};

}  // namespace eodm::detail
