// Cutting a source map into an atlas (docs/atlas.md): tiles of 2^tileLevels voxels on the
// source's own grid, each compiled into an ordinary .eodm map of the obstacles within the tile's
// reach (the tile grown by the halo), written under DIR/tiles/ by content hash, then the new
// generation's manifest, DIR/generations/<g>.eodm-atlas and DIR/manifest.eodm-atlas
// (atlas_format.hpp), last. Every file is written atomically and no file is ever rewritten: a
// reader sees the old generation or the new one. An update recompiles only the tiles whose
// source changed.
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
  // Called with each step's name as it completes: "tile" after each tile file, "tiles" once
  // they are all synced, "generation" after the generation file, "manifest" once published.
  // For tests that interrupt a writer at each step.
  std::function<void(const char* step)> step;
};

// The metres of `eodmc atlas build --tile-size` as tile levels: the nearest power of two voxels
// (ties up), at least one voxel and at most the world. Throws InputError for a size that is
// not a positive number.
int tileLevelsFor(double tileSize, double voxelSize, int levels);
// --halo METRES as voxels, rounded up; 0 for 0. Throws InputError for a negative or NaN halo.
uint32_t haloVoxelsFor(double halo, double voxelSize, int levels);

struct AtlasResult {
  eodm::format::AtlasHeader header{};
  std::vector<eodm::format::TileRecord> records;
  uint64_t tileBytes = 0;  // the tile files' bytes, each distinct file once
  size_t distinctFiles = 0;
  // An update: the previous generation (0: none), the tiles compiled and the files and bytes
  // they added; `published` false when no tile changed and the generation stayed.
  uint64_t previousGeneration = 0;
  size_t compiledTiles = 0;
  size_t newFiles = 0;
  uint64_t newBytes = 0;
  bool published = true;
  // Seconds: cutting the source and comparing digests, compiling and writing the tiles,
  // publishing the manifest.
  double digestSeconds = 0, compileSeconds = 0, publishSeconds = 0;
};

// Builds the atlas of `source` into `dir` (created if absent, with dir/tiles and
// dir/generations), compiling every tile. The generation is one more than any `dir` has had,
// else 1. Throws InputError for input it cannot compile, std::runtime_error when a file cannot
// be written or another eodmc writes `dir`; the manifest is written only once every tile is.
AtlasResult buildAtlas(const NodeList& source, const std::string& dir, const AtlasBuildOptions& options);

// Makes the atlas in `dir` the atlas of `source`, recompiling only the tiles whose digest
// (TileRecord.sourceLo/Hi: the source within the tile's reach) changed; the others keep their
// files. The tile size and halo are the atlas's (options.tileLevels and halo are not read);
// the source must have the atlas's dimension and voxel size (InputError otherwise). A new
// generation is published only when some tile changed. What an interrupted writer left in
// `dir` (temporaries, unpublished generation files) is removed first.
AtlasResult updateAtlas(const NodeList& source, const std::string& dir, const AtlasBuildOptions& options);

}  // namespace eodmc
