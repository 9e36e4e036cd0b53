// A point cloud (.pcd, read by pcd_reader.hpp) as a NodeList in world units: its points binned
// into voxels of --resolution R, voxel k along an axis being [k R, (k+1) R), so that every
// cloud of a place shares one grid whatever its extent (docs/cli.md, "Point cloud input").
//
// - Occupied: a voxel holding at least --min-points points (default 1).
// - Free space, --free-space none (the default): nothing is known free; every other voxel is
//   unknown space, free under --unknown free. --free-space rays: the voxels crossed by the ray
//   from the sensor (--sensor-origin, or the translation of the cloud's VIEWPOINT) to the centre
//   of each voxel holding points are free, as OctoMap's insertPointCloud(discretize) marks them,
//   unless occupied; every other voxel is unknown, an obstacle under --unknown occupied (the
//   other pairings are refused: checkPointCloudOptions).
// - The crop: the occupied voxels' bounding box (and, with rays, the sensor's voxel), padded by
//   --margin voxels (default 1), or the voxels --bbox touches (points outside it are dropped).
//   The map is the cube of 2^levels voxels from the crop's low corner; its extent is the crop.
//   With unknown space occupied the unknown voxels of the whole cube are black, as for an
//   OctoMap (only those inside the crop with --bbox).
//
// Memory: the distinct voxels holding points (and, with rays, those crossed) at ~64 bytes each,
// checked against maxMemory as they are counted; never the points themselves.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "eodmc/build_summary.hpp"
#include "eodmc/compile_options.hpp"
#include "eodmc/node_list.hpp"

namespace eodmc {

// Bytes counted per distinct voxel a point cloud's reading keeps (a hash table's entry).
inline constexpr uint64_t kBytesPerCloudVoxel = 64;

// Throws InputError naming the file and the line or byte for a malformed cloud, OptionError for
// options that do not make a map (no --resolution, see above). `notes` gets the summary's lines.
NodeList readPointCloud(const std::string& path, const CompileOptions& options, uint64_t maxMemory,
                        std::vector<SummaryLine>* notes = nullptr);

}  // namespace eodmc
