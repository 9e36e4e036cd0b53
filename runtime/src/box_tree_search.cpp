// The box tree (format.hpp, BoxTree): the nearest box within a bound, or the first box within
// a radius, walked nearest child first without recursion.
#include "query_engine.hpp"

namespace eodm {

template <int D>
int64_t QueryEngine<D>::boxWithin(const double* v, double radius, Metric metric) const {
  double best = radius;
  return searchBoxTree(v, best, metric, /*first=*/true);
}

template <int D>
int64_t QueryEngine<D>::searchBoxTree(const double* v, double& best, Metric metric, bool first) const {
  if (t.boxCount == 0 || t.boxTree == nullptr) return -1;
  struct Pending {
    BoxTreeNode node;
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
  stack[top++] = {{0, 0, t.boxCount, 0}, keyOf(t.boxTree)};
  int64_t found = -1;
  while (top > 0) {
    const Pending p = stack[--top];
    const BoxTreeNode& n = p.node;
    if (p.distance > bound) continue;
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
    BoxTreeNode l, r;
    if (top + 2 > static_cast<int>(sizeof stack / sizeof stack[0]) || !boxTreeChildren(n, l, r)) break;
    const Pending left{l, keyOf(boundsOf(l))}, right{r, keyOf(boundsOf(r))};
    // The nearer child is popped first.
    if (left.distance <= right.distance) stack[top++] = right, stack[top++] = left;
    else stack[top++] = left, stack[top++] = right;
  }
  return found;
}
template int64_t QueryEngine<2>::searchBoxTree(const double*, double&, Metric, bool) const;
template int64_t QueryEngine<3>::searchBoxTree(const double*, double&, Metric, bool) const;
template int64_t QueryEngine<2>::boxWithin(const double*, double, Metric) const;
template int64_t QueryEngine<3>::boxWithin(const double*, double, Metric) const;

}  // namespace eodm
