// The digest of what a tile's file is compiled from (TileRecord.sourceLo/sourceHi): an update
// compares it with the manifest's and recompiles only the tiles whose digest changed
// (docs/atlas.md, "Updates"). It covers everything the compiled bytes depend on:
//   - the tile's pieces (forEachPiece: each source node clipped to the tile's reach), as a
//     multiset of voxel boxes, so that it does not depend on the order the source lists them in;
//   - the tile's place (grid index, own part, reach, map extent) and the world's frame (dimension,
//     levels, origin, voxel size), the source's flags and occupancy threshold;
//   - the encoding options and the map format's version.
// Boxes combine by a sum of two 64-bit mixes each: O(1) per piece, no sort. Two inputs that
// describe one obstacle set by different boxes (a node split in two) get different digests: the
// tile is recompiled, to the same file.
#pragma once

#include <vector>

#include "atlas_tiling.hpp"
#include "eodm/content_hash.hpp"
#include "eodmc/compile_options.hpp"

namespace eodmc {

struct TileSummary {
  eodm::format::ContentHash source;  // the digest
  OwnBounds own;                     // the record's own-obstacle bounds
};

// One walk over the source: every tile's digest and own bounds.
std::vector<TileSummary> summarizeTiles(const NodeList& source, const TileGrid& g, const BuildOptions& build);

// Tile i's alone, from a source that holds (at least) all of that tile's pieces: what
// summarizeTiles gives tile i of the whole world, from the tile's own list.
TileSummary summarizeTile(const NodeList& source, const TileGrid& g, uint64_t i, const BuildOptions& build);

}  // namespace eodmc
