// The gradient's rule on a surface (docs/math.md §10, "Ties"), shared by eodm::Map
// (signed_query.cpp) and eodm::Atlas (atlas_signed.cpp), which differ only in how they tell a
// free voxel: the map from its own nodes, the atlas from the tile that owns the voxel. Private
// to runtime/src.
#pragma once

#include <cmath>
#include <cstdint>

namespace eodm::detail {

// Whether the ray from surface point v (voxels) along dir enters only free voxels: on an axis
// where it runs along a voxel boundary, those on both sides (a point of the boundary is free
// only if both are). isFree(centre) is asked only of voxels inside the extent [lo, hi).
template <int D, class IsFree>
bool leadsIntoFree(const double* v, const double* dir, const uint32_t* lo, const uint32_t* hi, IsFree isFree) {
  bool any = false;
  for (int a = 0; a < D; ++a) any |= dir[a] != 0.0;
  if (!any) return false;
  for (int c = 0; c < (1 << D); ++c) {
    double centre[D];
    bool valid = true;
    for (int a = 0; a < D && valid; ++a) {
      const bool low = (c >> a) & 1;
      const bool boundary = v[a] == std::floor(v[a]);
      double cell;
      if (!boundary) cell = std::floor(v[a]), valid = !low;
      else if (dir[a] > 0) cell = v[a], valid = !low;
      else if (dir[a] < 0) cell = v[a] - 1, valid = !low;
      else cell = low ? v[a] - 1 : v[a];
      centre[a] = cell + 0.5;
      if (cell < lo[a] || cell + 1 > hi[a]) return false;
    }
    if (valid && !isFree(centre)) return false;
  }
  return true;
}

// The direction out of an obstacle at a surface point v (signed distance 0): the sum of the
// directions from v to the centres of the free voxels whose closed cubes hold v where that
// leads into free voxels only, otherwise the direction to the first of them. False when none
// is free.
template <int D, class IsFree>
bool surfaceDirection(const double* v, const uint32_t* lo, const uint32_t* hi, IsFree isFree, double* dir) {
  // Along an axis where v lies on a voxel boundary, the voxels on both sides hold it.
  bool onBoundary[D];
  for (int a = 0; a < D; ++a) onBoundary[a] = v[a] == std::floor(v[a]);
  double first[D] = {};
  bool any = false;
  for (int a = 0; a < D; ++a) dir[a] = 0.0;
  for (int c = 0; c < (1 << D); ++c) {
    double centre[D];
    bool valid = true;
    for (int a = 0; a < D && valid; ++a) {
      const bool low = (c >> a) & 1;
      if (low && !onBoundary[a]) valid = false;
      const double cell = low ? v[a] - 1 : std::floor(v[a]);
      if (cell < lo[a] || cell + 1 > hi[a]) valid = false;
      centre[a] = cell + 0.5;
    }
    // A voxel is black or white whole: free when its centre is off every obstacle.
    if (!valid || !isFree(centre)) continue;
    for (int a = 0; a < D; ++a) dir[a] += centre[a] - v[a];
    if (!any)
      for (int a = 0; a < D; ++a) first[a] = centre[a] - v[a];
    any = true;
  }
  if (!any) return false;
  if (!leadsIntoFree<D>(v, dir, lo, hi, isFree))
    for (int a = 0; a < D; ++a) dir[a] = first[a];
  return true;
}

}  // namespace eodm::detail
