// Whether any two of a map's boxes overlap with volume (touching faces are allowed), in
// O(n log^2 n) time and O(n) memory for n boxes, 2D or 3D. Verify::Full runs it once over the
// Boxes section (map_verify.cpp): with the boxes disjoint, the black volume a mixed node meets is
// the sum of its boxes' overlaps with it, which the volume equation of ObstacleVerifier::finish()
// needs (docs/format.md, "What Verify::Full proves").
//
// The method is a segment tree over x, streamed in place (Zomorodian and Edelsbrunner, "Fast
// software for box intersections", 2002): a slab of x holds the boxes that meet it; those that
// span it are checked against each other and against the ones that only reach into it by a
// sweep of the cross-section (y, z); the others go on to the two halves of the slab, split at
// the median of their ends inside it, so that the depth is O(log n) and every box reaches into
// at most two slabs of a depth. Two boxes that overlap share an elementary x interval; on the
// way down to it the first of the two to span its slab meets the other there, spanning or
// reaching in, which is where the cross-section finds them.
#pragma once

#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

namespace eodm::detail {

template <int D>
class BoxDisjointness {
 public:
  // `boxes`: lo[D], hi[D] per box, every box non-empty (map_verify.cpp, boxes()).
  BoxDisjointness(const int32_t* boxes, uint64_t count) : boxes_(boxes), count_(count) {}

  // True when two boxes overlap with volume; `a` < `b` are then two such boxes.
  bool findOverlap(uint64_t& a, uint64_t& b) {
    if (count_ < 2) return false;
    std::vector<uint32_t> order(count_);
    int32_t xl = INT32_MAX, xr = INT32_MIN;
    for (uint64_t i = 0; i < count_; ++i) {
      order[i] = static_cast<uint32_t>(i);
      xl = std::min(xl, lo(order[i], 0)), xr = std::max(xr, hi(order[i], 0));
    }
    found_ = false;
    slab(order.data(), order.data() + order.size(), xl, xr);
    if (found_) a = std::min(first_, second_), b = std::max(first_, second_);
    return found_;
  }

 private:
  // Axis 2 of a 2D box is [0, 1): the cross-section sweep is then one of intervals in y.
  int32_t lo(uint32_t i, int axis) const { return axis < D ? boxes_[2 * D * uint64_t{i} + axis] : 0; }
  int32_t hi(uint32_t i, int axis) const { return axis < D ? boxes_[2 * D * uint64_t{i} + D + axis] : 1; }

  bool interiorsMeet(uint32_t i, uint32_t j) const {
    for (int a = 0; a < D; ++a)
      if (std::max(lo(i, a), lo(j, a)) >= std::min(hi(i, a), hi(j, a))) return false;
    return true;
  }

  // [first, last) are the boxes that meet the slab [xl, xr) of x with volume.
  void slab(uint32_t* first, uint32_t* last, int32_t xl, int32_t xr) {
    uint32_t* reaching = std::partition(first, last, [&](uint32_t i) { return lo(i, 0) <= xl && hi(i, 0) >= xr; });
    if (reaching != first && crossSection(first, reaching, last)) return;
    if (reaching == last) return;
    // Each box that only reaches in has an end strictly inside the slab.
    std::vector<int32_t> ends;
    ends.reserve(static_cast<size_t>(last - reaching));
    for (const uint32_t* i = reaching; i != last; ++i) {
      if (lo(*i, 0) > xl) ends.push_back(lo(*i, 0));
      if (hi(*i, 0) < xr) ends.push_back(hi(*i, 0));
    }
    std::nth_element(ends.begin(), ends.begin() + static_cast<std::ptrdiff_t>(ends.size() / 2), ends.end());
    const int32_t mid = ends[ends.size() / 2];
    std::vector<int32_t>().swap(ends);
    uint32_t* left = std::partition(reaching, last, [&](uint32_t i) { return lo(i, 0) < mid; });
    slab(reaching, left, xl, mid);
    if (found_) return;
    uint32_t* right = std::partition(reaching, last, [&](uint32_t i) { return hi(i, 0) > mid; });
    slab(reaching, right, mid, xr);
  }

  // Counts over ranks of z, for a point update and a prefix sum (a Fenwick tree).
  struct Counts {
    std::vector<int32_t> c;
    explicit Counts(size_t n) : c(n + 1, 0) {}
    void add(size_t i, int32_t v) {
      for (++i; i < c.size(); i += i & (~i + 1)) c[i] += v;
    }
    int32_t before(size_t i) const {  // the sum over ranks < i
      int32_t s = 0;
      for (; i > 0; i -= i & (~i + 1)) s += c[i];
      return s;
    }
  };
  // The z intervals [zlo, zhi) of the active boxes of one kind: zlo and zhi as ranks. An interval
  // [a, b) meets [zlo, zhi) exactly when it holds zlo or starts inside [zlo, zhi).
  struct Intervals {
    Counts covering, starts;
    explicit Intervals(size_t n) : covering(n), starts(n) {}
    void add(uint32_t zlo, uint32_t zhi, int32_t v) { covering.add(zlo, v), covering.add(zhi, -v), starts.add(zlo, v); }
    bool meets(uint32_t zlo, uint32_t zhi) const {
      return covering.before(zlo + 1) > 0 || starts.before(zhi) - starts.before(zlo) > 0;
    }
  };

  // Spanning boxes [first, reaching), reaching ones [reaching, last): all meet in x, so an
  // overlap of their (y, z) cross-sections is an overlap; two reaching boxes need not meet in x
  // and are left to the halves. A sweep over y, ends before starts at one y (touching faces).
  bool crossSection(const uint32_t* first, const uint32_t* reaching, const uint32_t* last) {
    const size_t m = static_cast<size_t>(last - first);
    std::vector<int32_t> zs;
    zs.reserve(2 * m);
    for (const uint32_t* i = first; i != last; ++i) zs.push_back(lo(*i, 2)), zs.push_back(hi(*i, 2));
    std::sort(zs.begin(), zs.end());
    zs.erase(std::unique(zs.begin(), zs.end()), zs.end());
    auto rank = [&](int32_t z) { return static_cast<uint32_t>(std::lower_bound(zs.begin(), zs.end(), z) - zs.begin()); };
    struct Event {
      int32_t y;
      uint32_t start;  // 0: an end, 1: a start (ends first)
      uint32_t k;      // the box's place in [first, last)
      bool operator<(const Event& o) const { return y != o.y ? y < o.y : start < o.start; }
    };
    std::vector<Event> events;
    events.reserve(2 * m);
    for (size_t k = 0; k < m; ++k)
      events.push_back({lo(first[k], 1), 1, static_cast<uint32_t>(k)}), events.push_back({hi(first[k], 1), 0, static_cast<uint32_t>(k)});
    std::sort(events.begin(), events.end());
    Intervals spanning(zs.size()), reachingIn(zs.size());
    const size_t spanningCount = static_cast<size_t>(reaching - first);
    for (const Event& e : events) {
      const uint32_t box = first[e.k];
      const uint32_t zlo = rank(lo(box, 2)), zhi = rank(hi(box, 2));
      const bool spans = e.k < spanningCount;
      if (!e.start) {
        (spans ? spanning : reachingIn).add(zlo, zhi, -1);
        continue;
      }
      if (spanning.meets(zlo, zhi) || (spans && reachingIn.meets(zlo, zhi))) {
        // Name the other box: one that overlaps this one (there is one, by the counts).
        for (const uint32_t* j = first; j != last; ++j)
          if (*j != box && interiorsMeet(*j, box)) {
            found_ = true, first_ = box, second_ = *j;
            return true;
          }
      }
      (spans ? spanning : reachingIn).add(zlo, zhi, 1);
    }
    return false;
  }

  const int32_t* boxes_;
  uint64_t count_;
  bool found_ = false;
  uint64_t first_ = 0, second_ = 0;
};

}  // namespace eodm::detail
