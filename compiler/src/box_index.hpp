// A bounding-volume hierarchy over the obstacle boxes, for the two searches the sparse build
// needs (docs/math.md §5-6): the nearest obstacle from a leaf centre, and the obstacles
// within a radius of a face that lie wholly beyond it. Distances in half voxels.
#pragma once

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <vector>

#include "eodm/format.hpp"
#include "box.hpp"

namespace eodmc {

template <int D>
class BoxIndex {
 public:
  explicit BoxIndex(std::vector<Box<D>> boxes) : boxes_(std::move(boxes)) {
    if (boxes_.empty()) return;
    order_.resize(boxes_.size());
    std::iota(order_.begin(), order_.end(), 0u);
    nodes_.reserve(2 * boxes_.size() / kLeafSize + 2);
    build(0, static_cast<uint32_t>(boxes_.size()));
    std::vector<Box<D>> sorted(boxes_.size());
    for (size_t i = 0; i < order_.size(); ++i) sorted[i] = boxes_[order_[i]];
    boxes_.swap(sorted);
  }

  const std::vector<Box<D>>& boxes() const { return boxes_; }

  // The hierarchy's bounding boxes in preorder: the BoxTree section, whose shape
  // (eodm::format::boxTreeNodes) is this build's, first half of the boxes to the first child.
  std::vector<Box<D>> nodeBounds() const {
    std::vector<Box<D>> out;
    for (const Node& n : nodes_) out.push_back(n.bounds);
    return out;
  }

  // Smallest L1 distance from p (half voxels) to any box; kFar when there is none.
  int64_t nearest(const int64_t* p) const {
    int64_t best = kFar;
    if (!nodes_.empty()) nearest(0, p, best);
    return best;
  }

  // Smallest L1 distance from the box [lo, hi] (half voxels) to any box, or `cap` when none is
  // nearer: the search prunes every subtree at least `cap` away.
  int64_t nearestToBox(const int64_t* lo, const int64_t* hi, int64_t cap) const {
    int64_t best = cap;
    if (!nodes_.empty()) nearestToBox(0, lo, hi, best);
    return best;
  }

  // Calls f(box) for every box with L1(p, box) <= radius (half voxels) that lies wholly in the
  // closed half-space beyond the plane x_axis = plane (voxels): lo >= plane when `upper`, else
  // hi <= plane.
  template <class F>
  void beyond(const int64_t* p, int64_t radius, int axis, bool upper, int32_t plane, F&& f) const {
    if (!nodes_.empty()) beyond(0, p, radius, axis, upper, plane, f);
  }

  // The box nearest the box [lo, hi] (half voxels), the one of lowest index among equally near
  // ones, and its distance, when one is within `bound`; box kNone otherwise. The search prunes
  // at the bound from the start.
  struct Nearest {
    static constexpr uint32_t kNone = UINT32_MAX;
    int64_t distance = kFar;
    uint32_t box = kNone;
  };
  Nearest firstNearestToBox(const int64_t* lo, const int64_t* hi, int64_t bound = kFar) const {
    Nearest best{bound, Nearest::kNone};
    if (!nodes_.empty()) firstNearestToBox(0, lo, hi, best);
    return best;
  }

  // Calls f(index) for every box within L1 distance `radius` of the box [lo, hi] (half voxels),
  // index into boxes(), in index order, while f returns true.
  template <class F>
  void within(const int64_t* lo, const int64_t* hi, int64_t radius, F&& f) const {
    within(lo, hi, radius, [](const Box<D>&, int64_t) { return false; }, f);
  }

  // The same, passing over every subtree for which skip(bounds, distance) is true: its bounds
  // (voxels) and their distance from [lo, hi] (half voxels), at most `radius`.
  template <class Skip, class F>
  void within(const int64_t* lo, const int64_t* hi, int64_t radius, Skip&& skip, F&& f) const {
    if (!nodes_.empty()) within(0, lo, hi, radius, skip, f);
  }

  // Calls f(index) for every box whose squared L2 distance from the box [lo, hi] (half voxels)
  // is at most `bound`, in index order, while f returns true. f may lower `bound`: every subtree
  // after that is pruned by the new one.
  template <class F>
  void withinSquared(const int64_t* lo, const int64_t* hi, int64_t& bound, F&& f) const {
    if (!nodes_.empty()) withinSquared(0, lo, hi, bound, f);
  }

 private:
  static constexpr uint32_t kLeafSize = eodm::format::kBoxTreeLeafBoxes;

  static int64_t squared(const int64_t* lo, const int64_t* hi, const Box<D>& b) {
    int64_t s = 0;
    for (int a = 0; a < D; ++a) {
      const int64_t g = std::max<int64_t>({0, 2 * int64_t{b.lo[a]} - hi[a], lo[a] - 2 * int64_t{b.hi[a]}});
      s += g * g;
    }
    return s;
  }

  template <class F>
  bool withinSquared(uint32_t n, const int64_t* lo, const int64_t* hi, int64_t& bound, F& f) const {
    const Node& node = nodes_[n];
    if (squared(lo, hi, node.bounds) > bound) return true;
    if (node.count > 0) {
      for (uint32_t i = node.first; i < node.first + node.count; ++i)
        if (squared(lo, hi, boxes_[i]) <= bound && !f(i)) return false;
      return true;
    }
    return withinSquared(n + 1, lo, hi, bound, f) && withinSquared(node.right, lo, hi, bound, f);
  }

  struct Node {
    Box<D> bounds;
    uint32_t first, count;  // boxes [first, first+count) when count > 0
    uint32_t right;         // second child (first child is the next node) when count == 0
  };

  static int64_t distance(const int64_t* lo, const int64_t* hi, const Box<D>& b) {
    int64_t blo[D], bhi[D];
    for (int a = 0; a < D; ++a) blo[a] = 2 * int64_t{b.lo[a]}, bhi[a] = 2 * int64_t{b.hi[a]};
    return l1BoxBox<D>(lo, hi, blo, bhi);
  }

  template <class Skip, class F>
  bool within(uint32_t n, const int64_t* lo, const int64_t* hi, int64_t radius, Skip& skip, F& f) const {
    const Node& node = nodes_[n];
    const int64_t d = distance(lo, hi, node.bounds);
    if (d > radius || skip(node.bounds, d)) return true;
    if (node.count > 0) {
      for (uint32_t i = node.first; i < node.first + node.count; ++i)
        if (distance(lo, hi, boxes_[i]) <= radius && !f(i)) return false;
      return true;
    }
    return within(n + 1, lo, hi, radius, skip, f) && within(node.right, lo, hi, radius, skip, f);
  }

  void firstNearestToBox(uint32_t n, const int64_t* lo, const int64_t* hi, Nearest& best) const {
    const Node& node = nodes_[n];
    if (distance(lo, hi, node.bounds) > best.distance) return;  // equally near may still be lower
    if (node.count > 0) {
      for (uint32_t i = node.first; i < node.first + node.count; ++i) {
        const int64_t d = distance(lo, hi, boxes_[i]);
        if (d < best.distance || (d == best.distance && i < best.box)) best = {d, i};
      }
      return;
    }
    const uint32_t a = n + 1, b = node.right;
    const bool aFirst = distance(lo, hi, nodes_[a].bounds) <= distance(lo, hi, nodes_[b].bounds);
    firstNearestToBox(aFirst ? a : b, lo, hi, best);
    firstNearestToBox(aFirst ? b : a, lo, hi, best);
  }

  static int64_t distance(const int64_t* p, const Box<D>& b) {
    int64_t lo[D], hi[D];
    for (int a = 0; a < D; ++a) lo[a] = 2 * int64_t{b.lo[a]}, hi[a] = 2 * int64_t{b.hi[a]};
    return l1PointBox<D>(p, lo, hi);
  }

  uint32_t build(uint32_t first, uint32_t count) {
    const uint32_t index = static_cast<uint32_t>(nodes_.size());
    nodes_.push_back({});
    Box<D> bounds = boxes_[order_[first]];
    for (uint32_t i = first + 1; i < first + count; ++i)
      for (int a = 0; a < D; ++a) {
        bounds.lo[a] = std::min(bounds.lo[a], boxes_[order_[i]].lo[a]);
        bounds.hi[a] = std::max(bounds.hi[a], boxes_[order_[i]].hi[a]);
      }
    nodes_[index].bounds = bounds;
    if (count <= kLeafSize) {
      nodes_[index].first = first;
      nodes_[index].count = count;
      return index;
    }
    int axis = 0;
    for (int a = 1; a < D; ++a)
      if (bounds.hi[a] - bounds.lo[a] > bounds.hi[axis] - bounds.lo[axis]) axis = a;
    const uint32_t half = count / 2;
    auto centre = [&](uint32_t i) { return int64_t{boxes_[i].lo[axis]} + boxes_[i].hi[axis]; };
    std::nth_element(order_.begin() + first, order_.begin() + first + half, order_.begin() + first + count,
                     [&](uint32_t x, uint32_t y) { return centre(x) < centre(y); });
    nodes_[index].count = 0;
    build(first, half);
    const uint32_t right = build(first + half, count - half);
    nodes_[index].right = right;
    return index;
  }

  void nearest(uint32_t n, const int64_t* p, int64_t& best) const {
    const Node& node = nodes_[n];
    if (distance(p, node.bounds) >= best) return;
    if (node.count > 0) {
      for (uint32_t i = node.first; i < node.first + node.count; ++i) best = std::min(best, distance(p, boxes_[i]));
      return;
    }
    const uint32_t a = n + 1, b = node.right;
    const int64_t da = distance(p, nodes_[a].bounds), db = distance(p, nodes_[b].bounds);
    if (da <= db) {
      nearest(a, p, best);
      nearest(b, p, best);
    } else {
      nearest(b, p, best);
      nearest(a, p, best);
    }
  }

  void nearestToBox(uint32_t n, const int64_t* lo, const int64_t* hi, int64_t& best) const {
    const Node& node = nodes_[n];
    if (best == 0 || distance(lo, hi, node.bounds) >= best) return;
    if (node.count > 0) {
      for (uint32_t i = node.first; i < node.first + node.count; ++i) best = std::min(best, distance(lo, hi, boxes_[i]));
      return;
    }
    const uint32_t a = n + 1, b = node.right;
    const bool aFirst = distance(lo, hi, nodes_[a].bounds) <= distance(lo, hi, nodes_[b].bounds);
    nearestToBox(aFirst ? a : b, lo, hi, best);
    nearestToBox(aFirst ? b : a, lo, hi, best);
  }

  template <class F>
  void beyond(uint32_t n, const int64_t* p, int64_t radius, int axis, bool upper, int32_t plane, F& f) const {
    const Node& node = nodes_[n];
    if (distance(p, node.bounds) > radius) return;
    if (upper ? node.bounds.hi[axis] < plane : node.bounds.lo[axis] > plane) return;
    if (node.count > 0) {
      for (uint32_t i = node.first; i < node.first + node.count; ++i) {
        const Box<D>& b = boxes_[i];
        if ((upper ? b.lo[axis] >= plane : b.hi[axis] <= plane) && distance(p, b) <= radius) f(b);
      }
      return;
    }
    beyond(n + 1, p, radius, axis, upper, plane, f);
    beyond(node.right, p, radius, axis, upper, plane, f);
  }

  std::vector<Box<D>> boxes_;
  std::vector<uint32_t> order_;
  std::vector<Node> nodes_;
};

}  // namespace eodmc
