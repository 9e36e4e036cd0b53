// What a point cloud's reading (point_cloud_input.hpp) and its streamed atlas plan
// (atlas_plan.hpp) share, so that both choose one frame for one cloud: a point's voxel of the
// resolution, the voxels --bbox touches, the crop around the occupied voxels and the map's world
// (origin, levels, extent) the crop makes (docs/cli.md, "Point cloud input").
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "eodmc/node_list.hpp"
#include "pcd_reader.hpp"

namespace eodmc {

using Voxel = std::array<int64_t, 3>;

// Voxels [lo, hi) per axis.
struct VoxelBox {
  Voxel lo, hi;
  bool holds(const Voxel& v) const {
    for (int a = 0; a < 3; ++a)
      if (v[a] < lo[a] || v[a] >= hi[a]) return false;
    return true;
  }
};

// The voxel [k R, (k+1) R) per axis a point lies in. Throws InputError naming the point (its
// place in the file, reader.where) for a coordinate beyond 2^40 voxels of 0.
Voxel pointVoxel(const PcdReader& reader, const PcdPoint& point, double r);

// The voxels a --bbox touches (floor of its low corner to ceiling of its high one). Throws
// InputError naming `path` for an empty, infinite or too large box.
VoxelBox bboxVoxels(const std::string& path, const std::array<double, 6>& box, double r);

// The crop around the occupied voxels [lo, hi] (inclusive) and, with rays, the sensor's voxel,
// padded by `margin` voxels. Throws InputError naming `path` past the 65536 voxels a map holds.
VoxelBox cropAround(const std::string& path, Voxel lo, Voxel hi, int64_t margin, const std::optional<Voxel>& sensor);

// The map a crop makes, without its nodes: the cube of 2^levels voxels (levels >= 1) from the
// crop's low corner, its extent the crop, voxels of `r`, and the source flags of a cloud.
NodeList cloudFrame(const std::string& path, const VoxelBox& crop, double r, bool unknownOccupied);

}  // namespace eodmc
