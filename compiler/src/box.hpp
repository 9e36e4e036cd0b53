// Axis-aligned integer boxes, the compiler's unit of obstacle geometry.
#pragma once

#include <cstdint>
#include <cstdlib>

namespace eodmc {

// A closed box [lo, hi] in voxel coordinates.
template <int D>
struct Box {
  int32_t lo[D];
  int32_t hi[D];
};

// A box of a K-dimensional projection with an additive weight (docs/math.md §2): the obstacle
// it came from lies `w` away from the plane, measured normal to it. Everything in half voxels,
// so that leaf centres are integers.
template <int K>
struct WeightedBox {
  int64_t lo[K > 0 ? K : 1];
  int64_t hi[K > 0 ? K : 1];
  int64_t w;
};

inline constexpr int64_t kFar = INT64_MAX / 4;  // "no obstacle", safe to add to

// L1 distance from point p to box [lo, hi] (any consistent unit).
template <int D, class T, class U>
inline int64_t l1PointBox(const T* p, const U* lo, const U* hi) {
  int64_t s = 0;
  for (int a = 0; a < D; ++a) {
    if (p[a] < lo[a]) s += lo[a] - p[a];
    else if (p[a] > hi[a]) s += p[a] - hi[a];
  }
  return s;
}

// L1 distance between boxes [alo, ahi] and [blo, bhi].
template <int D, class T>
inline int64_t l1BoxBox(const T* alo, const T* ahi, const T* blo, const T* bhi) {
  int64_t s = 0;
  for (int a = 0; a < D; ++a) {
    if (bhi[a] < alo[a]) s += alo[a] - bhi[a];
    else if (blo[a] > ahi[a]) s += blo[a] - ahi[a];
  }
  return s;
}

}  // namespace eodmc
