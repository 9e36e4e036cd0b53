// What an eodm::Atlas holds: the mapped manifest, the tile grid it describes, and a slot per
// tile that its Map is published through once mapped. Shared by atlas_open.cpp (the manifest,
// mapping tiles) and atlas_query.cpp (the queries). Private: included only by runtime/src.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "eodm/atlas.hpp"
#include "eodm/atlas_format.hpp"
#include "eodm/eodm.hpp"

namespace eodm {

struct Atlas::Impl {
  std::string dir, manifestPath;
  AtlasOptions options;
  const void* data = nullptr;  // the manifest's mapping
  size_t size = 0;
  const format::AtlasHeader* header = nullptr;
  const format::TileRecord* records = nullptr;

  int d = 0, levels = 0, tileLevels = 0;
  uint32_t world = 0;  // 2^levels voxels per axis
  uint32_t halo = 0;
  double origin[3] = {0, 0, 0};
  double voxelSize = 1, invVoxelSize = 1;
  uint32_t extentLo[3] = {0, 0, 0}, extentHi[3] = {0, 0, 0};
  uint32_t tileLo[3] = {0, 0, 0}, tileDims[3] = {1, 1, 1};
  size_t tileCount = 0;

  // A tile's Map, published with release once mapped and checked: a query that finds it
  // non-null reads it without the lock.
  std::unique_ptr<std::atomic<const Map*>[]> slots;
  mutable std::mutex mapping;
  mutable std::vector<std::unique_ptr<Map>> owned;  // under `mapping`

  ~Impl();

  // The record of the tile at grid position `cell` (relative to tileLo), row-major.
  size_t tileIndex(const uint32_t* cell) const {
    size_t i = 0;
    for (int a = d - 1; a >= 0; --a) i = i * tileDims[a] + cell[a];
    return i;
  }

  // The voxel box a tile's obstacles are complete in (its "reach"): the tile, the first and
  // last along an axis reaching on to the world's edge, grown by the halo and clipped to the
  // world. `own` without the halo: the tiles' own boxes partition the world.
  void ownBox(size_t i, int64_t* lo, int64_t* hi) const;
  void reachBox(size_t i, int64_t* lo, int64_t* hi) const;
  // The extent a tile's map must have: the tile grown by the halo, clipped to the extent.
  void tileExtent(size_t i, uint32_t* lo, uint32_t* hi) const;

  const Map& tileMap(size_t i) const;
  std::string tilePath(size_t i) const;
};

}  // namespace eodm
