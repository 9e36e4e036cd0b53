// The voxels a ray crosses, for a point cloud's free space (--free-space rays): the 3D digital
// differential analyser of Amanatides and Woo ("A fast voxel traversal algorithm", 1987), the
// traversal OctoMap's computeRayKeys makes for insertPointCloud.
#pragma once

#include <cmath>
#include <cstdint>
#include <utility>

namespace eodmc {

// Calls visit(x, y, z) for each voxel of the box [0, size) that the segment from `from` to `to`
// (voxel coordinates) passes through, in order, from the voxel where it enters the box to the one
// before `to`'s voxel: that one is the point's own (its hit), which the caller decides. Each
// voxel is visited once; at most size[0] + size[1] + size[2] of them.
template <class Visit>
void traverseRay(const double from[3], const double to[3], const uint32_t size[3], Visit&& visit) {
  double d[3], t0 = 0, t1 = 1;
  for (int a = 0; a < 3; ++a) {
    d[a] = to[a] - from[a];
    // Clip to the box's slab along this axis.
    if (d[a] == 0) {
      if (!(from[a] >= 0 && from[a] < size[a])) return;
      continue;
    }
    double lo = (0 - from[a]) / d[a], hi = (size[a] - from[a]) / d[a];
    if (lo > hi) std::swap(lo, hi);
    t0 = std::fmax(t0, lo);
    t1 = std::fmin(t1, hi);
  }
  if (!(t0 < t1)) return;
  int64_t voxel[3], end[3], step[3];
  double tMax[3], tDelta[3];
  for (int a = 0; a < 3; ++a) {
    const double start = from[a] + t0 * d[a];
    voxel[a] = static_cast<int64_t>(std::floor(start));
    if (voxel[a] < 0) voxel[a] = 0;
    if (voxel[a] >= int64_t{size[a]}) voxel[a] = int64_t{size[a]} - 1;
    end[a] = static_cast<int64_t>(std::floor(to[a]));
    step[a] = d[a] > 0 ? 1 : d[a] < 0 ? -1 : 0;
    if (step[a] == 0) {
      tMax[a] = tDelta[a] = INFINITY;
    } else {
      const double boundary = static_cast<double>(voxel[a] + (step[a] > 0 ? 1 : 0));
      tMax[a] = (boundary - from[a]) / d[a];
      tDelta[a] = static_cast<double>(step[a]) / d[a];
    }
  }
  const uint64_t limit = uint64_t{size[0]} + size[1] + size[2];
  for (uint64_t n = 0; n < limit; ++n) {
    if (voxel[0] == end[0] && voxel[1] == end[1] && voxel[2] == end[2]) return;
    visit(static_cast<uint32_t>(voxel[0]), static_cast<uint32_t>(voxel[1]), static_cast<uint32_t>(voxel[2]));
    const int a = tMax[0] < tMax[1] ? (tMax[0] < tMax[2] ? 0 : 2) : (tMax[1] < tMax[2] ? 1 : 2);
    if (tMax[a] > t1) return;  // the segment ends (or leaves the box) inside this voxel
    voxel[a] += step[a];
    if (voxel[a] < 0 || voxel[a] >= int64_t{size[a]}) return;
    tMax[a] += tDelta[a];
  }
}

}  // namespace eodmc
