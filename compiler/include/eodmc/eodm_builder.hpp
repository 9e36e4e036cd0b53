// The EODM construction (thesis ch. 2-3, docs/math.md §1-7) over a normalised octree:
// per white leaf, the exact distance at its centre, a lower bound over it, and for each face
// the distance function of the obstacles beyond that face.
//
// Sparse by construction: a face only ever sees the obstacle boxes within the radius of §5
// around it, found in a bounding-volume hierarchy; no pass over empty space, so time and memory
// follow the number of leaves and the obstacle surface, not the world's volume.
#pragma once

#include <functional>

#include "eodmc/compiled_map.hpp"
#include "eodmc/node_list.hpp"
#include "eodmc/octree.hpp"

namespace eodmc {

struct BuildStats {
  uint64_t obstacleBoxes = 0;  // after merging black leaves
  uint64_t facesStored = 0;    // faces with a function (others are never the nearest)
  uint64_t facesPruned = 0;
  uint64_t listLeaves = 0;     // white leaves encoded by a candidate list (§6)
  uint64_t splitLeaves = 0;    // white octree leaves stored as several smaller ones
  uint64_t longListLeaves = 0; // of the list leaves, those with a long list (maxLongListLength)
  uint64_t bricks = 0;         // 64-voxel bricks replacing the leaves smaller than them
  uint64_t mixedCells = 0;     // cells of black and white leaves stored as one list node
  uint64_t brickListEntries = 0;  // boxes named by the bricks' lists, before lists are shared
  int threads = 1;             // worker threads the encoding used
  double octreeSeconds = 0, mergeSeconds = 0, facesSeconds = 0;
};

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
  // Worker threads for the per-node encoding; 0: one per core. The file is byte for byte the
  // same for any count.
  int threads = 0;
  // Called now and then from the building thread with the stage's name and the fraction done.
  std::function<void(const char* stage, double fraction)> progress;
};

// The options as the file records them (format::BuildRecord), and back: a rebuild with the
// recorded options reproduces the file (`eodmc verify`, map_rebuild.hpp).
eodm::format::BuildRecord buildRecordOf(const BuildOptions& options);
BuildOptions buildOptionsOf(const eodm::format::BuildRecord& record);

CompiledMap buildEodm(const NodeList& input, BuildStats* stats = nullptr, const BuildOptions& options = {});
CompiledMap buildEodm(const LeafSet& leaves, const NodeList& input, BuildStats* stats = nullptr,
                   const BuildOptions& options = {});

}  // namespace eodmc
