// Jung's Octree Distance Map (ODM, thesis §1.2), the thesis' second baseline, pointer-free: the
// octree of bench/flat_octree.hpp plus, for every white node, a minimum and a maximum Nodal
// Separation Index (NSI):
//   min NSI: the least distance from any point of the node to an obstacle; a sphere of radius
//            below it, centred in the node, is free;
//   max NSI: a radius from which a sphere centred anywhere in the node collides.
// The query locates the white node holding the centre, settles the sphere by the two NSIs when
// it can, and otherwise runs the octree's depth-first search, but only below the lowest
// ancestor of that node whose cell holds the whole ball ("only performed for a specific number
// of levels within the tree", §4.1), not from the root.
//
// The NSIs are two uint16 per white node, in voxels (the thesis' "2 bytes" per value). The min
// NSI is exact: the L1 distance between the node's cell and the nearest black cell, an integer.
// The max NSI is an upper bound (the exact maximum of the distance over a cell can be a third of
// a voxel): the smaller of the farthest corner's distance to the best single black cell (the
// distance to one cell is convex, so its maximum over the node is at a corner) and
// ceil(dist(centre) + D * size / 2) (docs/math.md §4). An upper bound keeps every answer exact;
// it only sends a few more queries to the search. Both NSIs come from a branch-and-bound search
// of the octree itself, one per white node, outwards from the node through its ancestors.
#pragma once

#include <algorithm>
#include <cstdint>
#include <limits>
#include <vector>

#include "flat_octree.hpp"

namespace eodm::bench {

template <int D>
class OctreeDistanceMap {
 public:
  struct Nsi {
    uint16_t min;  // voxels, saturated (a lower bound stays a lower bound)
    uint16_t max;  // voxels; kUnknown when the bound does not fit
  };
  static constexpr uint16_t kUnknown = 0xFFFF;

  explicit OctreeDistanceMap(const eodmc::LeafSet& leaves) : tree_(leaves), nsi_(tree_.whiteCount()) {
    Node path[17] = {tree_.root()};
    computeNsi(path, 0);
  }

  const FlatOctree<D>& tree() const { return tree_; }
  size_t bytes() const { return tree_.bytes() + nsi_.size() * sizeof(Nsi); }
  Nsi nsi(uint32_t white) const { return nsi_[white]; }

  bool collides(const double* p, double r) const {
    typename FlatOctree<D>::Node path[17];
    const int depth = tree_.locate(p, path);
    const uint32_t e = tree_.entry(path[depth].entry);
    if (FlatOctree<D>::kind(e) == FlatOctree<D>::kBlack) return true;
    const Nsi s = nsi_[FlatOctree<D>::payload(e)];
    if (r < s.min) return false;
    if (s.max != kUnknown && r >= s.max) return true;
    int k = depth;
    while (k > 0 && !holdsBall(path[k], p, r)) --k;
    return tree_.anyBlackWithin(path[k], p, r);
  }

 private:
  using Node = typename FlatOctree<D>::Node;

  // Does the cell hold the open ball, so that nothing outside it is within r? A side on the
  // world's boundary holds everything beyond it (there is nothing there).
  bool holdsBall(const Node& n, const double* p, double r) const {
    const double size = static_cast<double>(1u << n.height), world = tree_.worldSize();
    for (int a = 0; a < D; ++a) {
      const double lo = n.base[a], hi = lo + size;
      if (!(p[a] - r > lo || lo == 0) || !(p[a] + r < hi || hi == world)) return false;
    }
    return true;
  }

  // The three quantities the NSIs are made of, in the order of the comment above: least
  // cell-to-cell distance, least farthest-corner distance, least centre distance (half voxels).
  struct Reach {
    int64_t cell = kNone, corner = kNone, centre2 = kNone;
  };
  static constexpr int64_t kNone = std::numeric_limits<int64_t>::max();

  // The same three from a white cell [lo, hi] to the cell `c`: exact when c is black, lower
  // bounds of every black cell inside c otherwise.
  static Reach reachOf(const int64_t* lo, const int64_t* hi, const Node& c) {
    Reach r{0, 0, 0};
    const int64_t size = int64_t{1} << c.height;
    for (int a = 0; a < D; ++a) {
      const int64_t clo = c.base[a], chi = clo + size;
      const auto gap = [&](int64_t x) { return std::max({int64_t{0}, clo - x, x - chi}); };
      r.cell += std::max({int64_t{0}, clo - hi[a], lo[a] - chi});
      r.corner += std::max(gap(lo[a]), gap(hi[a]));
      r.centre2 += std::max({int64_t{0}, 2 * clo - (lo[a] + hi[a]), (lo[a] + hi[a]) - 2 * chi});
    }
    return r;
  }

  static bool dominated(const Reach& r, const Reach& best) {
    return r.cell >= best.cell && r.corner >= best.corner && r.centre2 >= best.centre2;
  }

  // Improves `best` with every black cell among n's children (but `skip`) and below them,
  // nearest child first, pruning what cannot improve any of the three.
  void searchChildren(const int64_t* lo, const int64_t* hi, const Node& n, uint32_t skip, Reach& best) const {
    const uint32_t first = FlatOctree<D>::payload(tree_.entry(n.entry));
    Node kids[FlatOctree<D>::kChildren];
    Reach reach[FlatOctree<D>::kChildren];
    int order[FlatOctree<D>::kChildren], count = 0;
    for (int c = 0; c < FlatOctree<D>::kChildren; ++c) {
      const uint32_t e = tree_.entry(first + c);
      if (FlatOctree<D>::kind(e) == FlatOctree<D>::kWhite || first + c == skip) continue;
      kids[c] = tree_.child(n, c);
      reach[c] = reachOf(lo, hi, kids[c]);
      int i = count++;
      for (; i > 0 && reach[order[i - 1]].cell > reach[c].cell; --i) order[i] = order[i - 1];  // nearest first
      order[i] = c;
    }
    for (int i = 0; i < count; ++i) {
      const int c = order[i];
      const Reach& r = reach[c];
      if (dominated(r, best)) continue;
      if (FlatOctree<D>::kind(tree_.entry(kids[c].entry)) == FlatOctree<D>::kBlack) {
        best.cell = std::min(best.cell, r.cell);
        best.corner = std::min(best.corner, r.corner);
        best.centre2 = std::min(best.centre2, r.centre2);
      } else {
        searchChildren(lo, hi, kids[c], kNoSkip, best);
      }
    }
  }

  // Lower bounds of the three for every cell outside ancestor a's cell: such a cell lies
  // beyond one of a's faces that is not on the world's boundary.
  Reach outside(const Node& a, const int64_t* lo, const int64_t* hi) const {
    Reach r;
    const int64_t size = int64_t{1} << a.height, world = tree_.worldSize();
    for (int d = 0; d < D; ++d) {
      const int64_t alo = a.base[d], ahi = alo + size;
      if (alo > 0) {
        r.cell = std::min(r.cell, lo[d] - alo);
        r.corner = std::min(r.corner, hi[d] - alo);
        r.centre2 = std::min(r.centre2, lo[d] + hi[d] - 2 * alo);
      }
      if (ahi < world) {
        r.cell = std::min(r.cell, ahi - hi[d]);
        r.corner = std::min(r.corner, ahi - lo[d]);
        r.centre2 = std::min(r.centre2, 2 * ahi - lo[d] - hi[d]);
      }
    }
    return r;
  }

  // Visits every white node below path[depth] and stores its NSIs. The search for a white
  // node's nearest black cells goes up its ancestors, from its siblings out, and stops at the
  // first ancestor beyond whose cell nothing can be nearer.
  void computeNsi(Node* path, int depth) {
    const Node& n = path[depth];
    const uint32_t e = tree_.entry(n.entry);
    if (FlatOctree<D>::kind(e) == FlatOctree<D>::kGrey) {
      for (int c = 0; c < FlatOctree<D>::kChildren; ++c) {
        path[depth + 1] = tree_.child(n, c);
        computeNsi(path, depth + 1);
      }
      return;
    }
    if (FlatOctree<D>::kind(e) != FlatOctree<D>::kWhite) return;
    int64_t lo[D], hi[D];
    const int64_t size = int64_t{1} << n.height;
    for (int a = 0; a < D; ++a) lo[a] = n.base[a], hi[a] = lo[a] + size;
    Reach best;
    for (int k = depth - 1; k >= 0; --k) {
      searchChildren(lo, hi, path[k], path[k + 1].entry, best);
      if (k > 0 && dominated(outside(path[k], lo, hi), best)) break;
    }
    Nsi& s = nsi_[FlatOctree<D>::payload(e)];
    s.min = static_cast<uint16_t>(std::min<int64_t>(best.cell, 0xFFFF));
    int64_t max = best.corner;
    if (best.centre2 != kNone) max = std::min(max, (best.centre2 + D * size + 1) / 2);
    s.max = max >= kUnknown ? kUnknown : static_cast<uint16_t>(max);
  }

  static constexpr uint32_t kNoSkip = 0xFFFFFFFF;

  FlatOctree<D> tree_;
  std::vector<Nsi> nsi_;
};

}  // namespace eodm::bench
