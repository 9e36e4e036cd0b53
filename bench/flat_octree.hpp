// The thesis' octree baseline (chapter 4), pointer-free: the canonical quadtree/octree of a map
// as one array of 32-bit entries. An entry holds the node's colour in its top two bits; a grey
// node's low 30 bits are the index of its first child, its 2^D children being contiguous in
// Morton order (digit 4z + 2y + x); a white node's low bits number it among the white nodes (the
// ODM's index into its NSI table, bench/octree_distance_map.hpp). The root is entry 0.
//
// The sphere query is the thesis' depth-first search (§4.1): from the root, every child that is
// grey or black and meets the L1 ball of radius r around p is a target; the first black target
// is a collision (contact counts). In the worst case it explores the whole tree.
#pragma once

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "octree.hpp"

namespace eodm::bench {

// The L1 distance from p to the closed cube [base, base + size]^D, written term for term like
// the oracle's (tests/support/oracle.hpp), so that equal distances compare equal.
template <int D>
inline double l1ToCell(const double* p, const uint32_t* base, double size) {
  double s = 0;
  for (int a = 0; a < D; ++a) {
    const double lo = base[a], hi = lo + size;
    s += std::max({0.0, lo - p[a], p[a] - hi});
  }
  return s;
}

template <int D>
class FlatOctree {
 public:
  static constexpr int kChildren = 1 << D;
  enum Kind : uint32_t { kWhite = 0, kBlack = 1, kGrey = 2 };

  // A node as the searches see it: its entry and its cell.
  struct Node {
    uint32_t entry;
    uint32_t base[D];
    int height;  // edge 2^height voxels
  };

  explicit FlatOctree(const eodmc::LeafSet& leaves) : levels_(leaves.levels) {
    if (leaves.dimension != D) throw std::invalid_argument("FlatOctree: dimension mismatch");
    entries_.push_back(0);
    build(leaves.leaves, 0, 0, leaves.leaves.size(), 0, levels_);
    if (entries_.size() > kPayload) throw std::length_error("FlatOctree: more than 2^30 entries");
  }

  int levels() const { return levels_; }
  uint32_t worldSize() const { return 1u << levels_; }
  size_t bytes() const { return entries_.size() * sizeof(uint32_t); }
  size_t nodeCount() const { return entries_.size(); }
  uint32_t whiteCount() const { return whiteCount_; }

  static Kind kind(uint32_t e) { return static_cast<Kind>(e >> 30); }
  static uint32_t payload(uint32_t e) { return e & kPayload; }
  uint32_t entry(uint32_t i) const { return entries_[i]; }
  Node root() const {
    Node r{0, {}, levels_};
    std::fill(r.base, r.base + D, 0u);
    return r;
  }

  Node child(const Node& n, int c) const {
    Node k{payload(entries_[n.entry]) + c, {}, n.height - 1};
    const uint32_t half = 1u << k.height;
    for (int a = 0; a < D; ++a) k.base[a] = n.base[a] + (((c >> a) & 1) ? half : 0);
    return k;
  }

  // The leaf whose cell holds p (a point on a cell boundary goes to the upper cell, a point on
  // the world's upper boundary to the last one), and its ancestors: path[0] is the root,
  // path[depth] the leaf. Returns depth.
  int locate(const double* p, Node* path) const {
    uint32_t v[D];
    for (int a = 0; a < D; ++a) v[a] = std::min(static_cast<uint32_t>(p[a]), worldSize() - 1);
    path[0] = root();
    int depth = 0;
    while (kind(entries_[path[depth].entry]) == kGrey) {
      const int h = path[depth].height - 1;
      int c = 0;
      for (int a = 0; a < D; ++a) c |= ((v[a] >> h) & 1) << a;
      path[depth + 1] = child(path[depth], c);
      ++depth;
    }
    return depth;
  }

  // Is there a black node in `start`'s subtree within L1 distance r of p (start is taken to
  // meet the ball)? The thesis' depth-first search: grey and black children that meet the ball
  // are targets, explored depth first.
  bool anyBlackWithin(const Node& start, const double* p, double r) const {
    if (kind(entries_[start.entry]) != kGrey) return kind(entries_[start.entry]) == kBlack;
    Node stack[kStackSize];
    int top = 0;
    stack[top++] = start;
    while (top > 0) {
      const Node n = stack[--top];
      const uint32_t first = payload(entries_[n.entry]);
      const double size = static_cast<double>(1u << (n.height - 1));
      for (int c = kChildren - 1; c >= 0; --c) {
        const uint32_t e = entries_[first + c];
        if (kind(e) == kWhite) continue;
        const Node k = child(n, c);
        if (l1ToCell<D>(p, k.base, size) > r) continue;
        if (kind(e) == kBlack) return true;
        stack[top++] = k;
      }
    }
    return false;
  }

  bool collides(const double* p, double r) const { return anyBlackWithin(root(), p, r); }

  // The area (voxel faces, in 3D; edges in 2D) of the boundary between black and white: the
  // obstacle surface the thesis says octree size follows (§1.1). The world's boundary does not
  // count. Face-adjacent pairs are walked down to the finer side only: O(nodes).
  uint64_t obstacleSurface() const { return cellSurface(0, levels_); }

 private:
  static constexpr uint32_t kPayload = (1u << 30) - 1;
  static constexpr int kStackSize = 17 * kChildren;  // depth 16, at most 2^D pushes per level

  // Fills entry `at` with the node of code range [base, base + 2^(D*height)) from the sorted
  // leaves [begin, end) that tile it.
  void build(const std::vector<eodmc::Leaf>& leaves, uint32_t at, size_t begin, size_t end, uint64_t base, int height) {
    if (end - begin == 1 && leaves[begin].height == height) {
      entries_[at] = leaves[begin].black ? uint32_t{kBlack} << 30 : (uint32_t{kWhite} << 30) | whiteCount_++;
      return;
    }
    const uint32_t first = static_cast<uint32_t>(entries_.size());
    entries_[at] = (uint32_t{kGrey} << 30) | first;
    entries_.resize(entries_.size() + kChildren);
    const uint64_t span = uint64_t{1} << (D * (height - 1));
    size_t from = begin;
    for (int c = 0; c < kChildren; ++c) {
      const uint64_t limit = base + (c + 1) * span;
      const size_t to = c + 1 == kChildren ? end
                                           : std::lower_bound(leaves.begin() + from, leaves.begin() + end, limit,
                                                              [](const eodmc::Leaf& l, uint64_t code) { return l.morton < code; }) -
                                                 leaves.begin();
      build(leaves, first + c, from, to, base + c * span, height - 1);
      from = to;
    }
  }

  uint64_t cellSurface(uint32_t at, int height) const {
    const uint32_t e = entries_[at];
    if (kind(e) != kGrey) return 0;
    const uint32_t first = payload(e);
    uint64_t s = 0;
    for (int c = 0; c < kChildren; ++c) s += cellSurface(first + c, height - 1);
    for (int a = 0; a < D; ++a)
      for (int c = 0; c < kChildren; ++c)
        if (!((c >> a) & 1)) s += faceSurface(first + c, first + (c | (1 << a)), a, height - 1);
    return s;
  }

  // The black/white boundary on the common face of two cells of one height, `low` below `high`
  // along axis a; a leaf stands for each of its parts when the other side is finer.
  uint64_t faceSurface(uint32_t low, uint32_t high, int a, int height) const {
    const uint32_t el = entries_[low], eh = entries_[high];
    if (kind(el) != kGrey && kind(eh) != kGrey)
      return kind(el) == kind(eh) ? 0 : uint64_t{1} << (height * (D - 1));
    uint64_t s = 0;
    for (int c = 0; c < kChildren; ++c) {
      if ((c >> a) & 1) continue;
      const uint32_t l = kind(el) == kGrey ? payload(el) + (c | (1 << a)) : low;
      const uint32_t h = kind(eh) == kGrey ? payload(eh) + c : high;
      s += faceSurface(l, h, a, height - 1);
    }
    return s;
  }

  int levels_;
  uint32_t whiteCount_ = 0;
  std::vector<uint32_t> entries_;
};

}  // namespace eodm::bench
