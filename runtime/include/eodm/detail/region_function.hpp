// Evaluating a stored distance function over a K-dimensional region (K = 1 or 2): the faces of
// white leaves and, one level down, the edges of face cells.
//
// docs/math.md §1-3, applied recursively: on a cell where the nearest obstacle "above"
// the plane has constant height eta,
//     f(q) = min( eta,  min over the cell's 2K faces e of  gap(q, e) + f_e(q projected onto e) )
// and a cell's faces are functions one dimension down, down to plain numbers at K = 0 (which
// Cell1 stores inline as its two end values). Cells are found by descending a 2^K-ary region
// tree. Stored values are half-voxel integers; q and the region are in voxels.
//
// Robust against any bytes: every index is clamped to its table and the descent stops at unit
// size, so a corrupt file gives wrong numbers, never an out-of-bounds read or an endless loop.
#pragma once

#include <algorithm>
#include <cstdint>
#include <limits>

#include "eodm/format.hpp"

namespace eodm::detail {

struct RegionTables {
  const format::Cell1* cell1;
  uint64_t cell1Count;
  const format::Inner1* inner1;
  uint64_t inner1Count;
  const format::Cell2* cell2;
  uint64_t cell2Count;
  const format::Inner2* inner2;
  uint64_t inner2Count;
};

inline constexpr double kInf = std::numeric_limits<double>::infinity();

inline double halfUnits(int32_t v) { return v == format::kInfinity ? kInf : static_cast<double>(v); }

template <int K>
struct RegionFunction;

// Descends from `ref` to the cell containing q (coordinates relative to the region, in voxels,
// each within [0, size]); rewrites q and size to the cell's. Returns the cell index, or -1.
template <int K, class Inner>
inline int64_t findCell(uint32_t ref, const Inner* inner, uint64_t innerCount, uint64_t cellCount,
                        double* q, double& size) {
  while (ref & format::kInnerBit) {
    const uint64_t i = ref & ~format::kInnerBit;
    if (i >= innerCount || size <= 1.0) return -1;
    size *= 0.5;
    // Without branches: which half q lies in is as good as random from one query to the next.
    unsigned child = 0;
    for (int b = 0; b < K; ++b) {
      const bool upper = q[b] >= size;
      child |= unsigned{upper} << b;
      q[b] -= upper ? size : 0.0;
    }
    ref = inner[i].child[child];
  }
  if (ref == format::kNoRef || ref >= cellCount) return -1;
  return ref;
}

template <>
struct RegionFunction<1> {
  // f(t) in half voxels for t in [0, size]; values above `limit` may be reported as any larger
  // number (callers only need the minimum when it is at most the limit).
  static double eval(const RegionTables& T, uint32_t ref, double t, double size, double /*limit*/) {
    double q[1] = {t};
    const int64_t c = findCell<1>(ref, T.inner1, T.inner1Count, T.cell1Count, q, size);
    if (c < 0) return kInf;
    const format::Cell1& cell = T.cell1[c];
    double v = halfUnits(cell.eta);
    const double lo = 2.0 * q[0] + halfUnits(cell.end[0]);
    const double hi = 2.0 * (size - q[0]) + halfUnits(cell.end[1]);
    return std::min(v, std::min(lo, hi));
  }
};

template <>
struct RegionFunction<2> {
  static double eval(const RegionTables& T, uint32_t ref, double u, double w, double size, double limit) {
    double q[2] = {u, w};
    const int64_t c = findCell<2>(ref, T.inner2, T.inner2Count, T.cell2Count, q, size);
    if (c < 0) return kInf;
    const format::Cell2& cell = T.cell2[c];
    double v = halfUnits(cell.eta);
    if (limit > v) limit = v;
    for (int e = 0; e < 4; ++e) {
      const uint32_t edge = cell.edge[e];
      if (edge == format::kNoRef) continue;
      const int b = e >> 1;
      const double gap = 2.0 * ((e & 1) ? size - q[b] : q[b]);
      if (gap > limit) continue;  // every value through this edge exceeds the limit
      const double f = gap + RegionFunction<1>::eval(T, edge, q[1 - b], size, limit - gap);
      if (f < v) {
        v = f;
        if (v < limit) limit = v;
      }
    }
    return v;
  }
};

}  // namespace eodm::detail
