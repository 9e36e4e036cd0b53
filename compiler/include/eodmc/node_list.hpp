// The compiler's input, whatever file it came from: a world of 2^levels voxels per axis and a
// list of black octree nodes (possibly overlapping or repeated; their union is the obstacle set).
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

namespace eodmc {

struct BlackNode {
  uint64_t morton;  // Morton code of the node's base voxel at the finest level
  int depth;        // 0 = the whole world, levels = one voxel
};

// The part of the world the source describes, voxels [lo, hi) per axis (unused axes 0): a
// grid's image, an OctoMap crop. Queries outside it answer `outside`; the octree's padding
// beyond it costs nothing in the file.
struct Extent {
  uint32_t lo[3] = {0, 0, 0};
  uint32_t hi[3] = {0, 0, 0};
};

struct NodeList {
  int dimension = 0;  // 2 or 3
  int levels = 0;     // n: 2^n voxels per axis, 1 <= n <= 16
  std::vector<BlackNode> nodes;
  double origin[3] = {0, 0, 0};  // world coordinates of voxel corner (0,0,0)
  double voxelSize = 1.0;        // world units per voxel
  std::optional<Extent> extent;  // none: the whole world
  // How the source was read, recorded in the file (Header::sourceFlags, occupiedThreshold).
  uint32_t sourceFlags = 0;
  double occupiedThreshold = 0;
};

}  // namespace eodmc
