// What a build may be told: how the source is read, how it is encoded, how the file is written.
// Each field is one option of `eodmc build` (docs/cli.md) and of Python's eodm.build; the option
// table (compiler/src/option_table.cpp) maps the names onto these fields.
//
// A reading option left unset takes its default; one set for a source it does not apply to (a
// --bbox for a .lin file, a resolution for an OcTree) is refused with OptionError rather than
// ignored.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

namespace eodmc {

// How the second number of a .lin node line counts: from the root (the thesis' files) or from
// the leaves (height = levels - depth), for tools that write it that way.
enum class LevelConvention { Depth, Height };

// Unmapped space: an OctoMap's missing nodes, a ROS map's unknown pixels.
enum class UnknownSpace { Free, Occupied };

inline constexpr uint32_t kDefaultMargin = 1;

// How occupancy is decided in an OctoMap tree (file or live) and, for `unknown`, a ROS map
// (docs/cli.md, "OctoMap input").
struct OccupancyOptions {
  std::optional<UnknownSpace> unknown;        // none: free
  std::optional<double> occupiedThreshold;    // probability in (0, 1); none: the tree's own
  std::optional<uint32_t> margin;             // voxels around the occupied leaves' box; none: 1
  std::optional<std::array<double, 6>> bbox;  // xmin ymin zmin xmax ymax zmax, world units
};

// What a point cloud (a .pcd file) says is free: nothing (every voxel that is not occupied is
// unknown, and `OccupancyOptions::unknown` decides it), or the voxels that the rays from the
// sensor to each point pass through (docs/cli.md, "Point cloud input").
enum class FreeSpace { None, Rays };

// How a point cloud becomes voxels of `CompileOptions::resolution` (docs/cli.md, "Point cloud input").
struct PointCloudOptions {
  std::optional<uint32_t> minPoints;                 // a voxel holding this many points is occupied; none: 1
  std::optional<FreeSpace> freeSpace;                // none: FreeSpace::None
  std::optional<std::array<double, 3>> sensorOrigin; // the rays' origin; none: the cloud's VIEWPOINT
};

// The encoding; it applies to every source, and the file records it (format::BuildRecord).
struct BuildOptions {
  // White leaves whose candidate list (§6) has at most this many boxes store the list;
  // the others store face functions. 0 stores faces everywhere (tests use it to cover both).
  uint32_t maxListLength = 16;
  // A white leaf whose list is longer may be split into its children, this many levels deep,
  // where some child has short lists (UnitEncoder); the rest keeps face functions. 5 rather
  // than 3 made the real scans smaller and distance() at uniform points about twice as fast
  // (docs/benchmarks.md, "Compact maps").
  int maxSplitLevels = 5;
  // A leaf that no split turns into short lists may take a list of up to this many boxes
  // before it falls back to face functions. Off by default: on geb079.bt faces build in 7.4 s
  // instead of 5.6 s but give a smaller file (58 against 62 MB) and faster queries (distance
  // 382 against 462 ns).
  uint32_t maxLongListLength = 0;
  // A brick-sized white part whose list is still long may be stored as a brick without black
  // voxels: one list, the union of its voxels' far shorter lists, of up to this many boxes.
  uint32_t maxBrickListLength = 64;
  // A cell up to this many levels above a brick whose black voxels lie in at most
  // `maxMixedBricks` bricks (and in no larger black leaf) is stored as one node with one candidate
  // list where that list is short (maxListLength); the largest such cell wins. This is the sparse
  // obstacle of a point cloud, where the octree spends a brick and a dozen white leaves on one
  // voxel. Elsewhere bricks stay: their black bits and bounds answer collision checks without
  // reading a list. 0 for either: never.
  int maxMixedLevels = 3;
  uint32_t maxMixedBricks = 1;
  // Every list also stores the further boxes that may be nearest in L2 on its node, when there
  // are at most this many (docs/math.md §8): the Euclidean distance is then read from the lists
  // as the L1 one is, instead of a walk of the box tree. 0: never (every Euclidean query walks).
  uint32_t maxEuclideanListLength = 1024;
  // Worker threads for the per-node encoding; 0: one per core. The file is byte for byte the
  // same for any count.
  int threads = 0;
  // Called now and then from the building thread with the stage's name and the fraction done.
  std::function<void(const char* stage, double fraction)> progress;
};

struct CompileOptions {
  // A .lin file's node lines (--level-convention); none: depth.
  std::optional<LevelConvention> levelConvention;
  // .lin and MovingAI files are in voxels: world units per voxel (--resolution), and the world
  // coordinates of voxel corner 0 (--origin, X,Y or X,Y,Z; empty: not given). None: a .lin's
  // eodm-world line, else 1 and 0. A point cloud needs the resolution: its voxels' edge.
  std::optional<double> resolution;
  std::vector<double> origin;
  // OctoMap trees and ROS maps; `unknown`, `margin` and `bbox` point clouds too.
  OccupancyOptions occupancy;
  PointCloudOptions pointCloud;
  // Bytes the build may use, estimated up front from the input's size (memory_budget.hpp,
  // ~1 KiB per node); 0: no limit; none: half the physical memory.
  std::optional<uint64_t> maxMemory;
  BuildOptions build;
  // The file packed with zstd (compileFile, compileToFile; `eodmc unpack` restores the .eodm).
  bool zstd = false;
};

}  // namespace eodmc
