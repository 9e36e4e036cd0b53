// The one rule for a world's units, which every reader of a map's units applies: the compiler's
// inputs (an OctoMap's res, a ROS map's resolution and origin, --resolution and --origin), the
// runtime's Map::open (and so Verify::Full and eodmc verify) on the header's voxelSize and
// origin. docs/cli.md, "Units must make a usable world".
#pragma once

#include <cmath>
#include <limits>

namespace eodm {

// 2^16 voxels a side is the largest world the format holds.
inline constexpr double kLargestWorldEdge = 65536.0;

// Null when `voxelSize` is a positive normal number whose largest world has finite corners (the
// runtime divides by it); otherwise what is wrong.
inline const char* voxelSizeProblem(double voxelSize) {
  if (!(voxelSize >= std::numeric_limits<double>::min()) || !std::isfinite(voxelSize * kLargestWorldEdge))
    return "the resolution (voxel size) must be a positive number from 2.3e-308 to 2.7e303";
  return nullptr;
}

// Null when an origin coordinate is finite and within 2^40 voxels of 0: coordinates up to
// |origin| + 2^16 voxels then keep 12 bits below a voxel in a double, so that the voxels and
// the points within them stay apart. `voxelSize` must have passed voxelSizeProblem().
inline const char* originProblem(double voxelSize, double origin) {
  if (!std::isfinite(origin) || !(std::fabs(origin) + voxelSize * kLargestWorldEdge < voxelSize * 0x1p40))
    return "the origin must be finite and within 2^40 voxels of 0, so that the world's voxels stay distinct in "
           "double precision";
  return nullptr;
}

}  // namespace eodm
