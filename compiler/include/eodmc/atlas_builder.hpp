// Cutting a source map into an atlas (docs/atlas.md): tiles of 2^tileLevels voxels on the
// source's own grid, each compiled into an ordinary .eodm map of the obstacles within the tile's
// reach (the tile grown by the halo), written under DIR/tiles/ by content hash, then the
// manifest DIR/manifest.eodm-atlas (atlas_format.hpp) last. Both kinds of file are replaced
// atomically: a reader sees the old atlas or the new one.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "eodm/atlas_format.hpp"
#include "eodmc/eodmc.hpp"
#include "eodmc/node_list.hpp"

namespace eodmc {

struct AtlasBuildOptions {
  int tileLevels = 6;  // tiles of 2^tileLevels voxels per axis, clamped to the world
  uint32_t halo = 0;   // voxels
  int jobs = 1;        // tiles compiled at once; the files are the same for any count
  BuildOptions build;  // each tile's encoding
  // Called from the calling thread as tiles finish: how many of how many.
  std::function<void(size_t done, size_t total)> progress;
};

// The metres of `eodmc atlas build --tile-size` as tile levels: the nearest power of two voxels
// (ties up), at least one voxel and at most the world. Throws InputError for a size that is
// not a positive number.
int tileLevelsFor(double tileSize, double voxelSize, int levels);
// --halo METRES as voxels, rounded up; 0 for 0. Throws InputError for a negative or NaN halo.
uint32_t haloVoxelsFor(double halo, double voxelSize, int levels);

struct AtlasResult {
  eodm::format::AtlasHeader header;
  std::vector<eodm::format::TileRecord> records;
  uint64_t tileBytes = 0;  // the tile files' bytes, each distinct file once
  size_t distinctFiles = 0;
};

// Builds the atlas of `source` into `dir` (created if absent, with dir/tiles). The generation
// is one more than that of a valid manifest already in `dir`, else 1. Throws InputError for
// input it cannot compile, std::runtime_error when a file cannot be written; the manifest is
// written only once every tile is.
AtlasResult buildAtlas(const NodeList& source, const std::string& dir, const AtlasBuildOptions& options);

}  // namespace eodmc
