// The steps of an atlas build that a planned build (atlas_plan.hpp: a tile at a time, then the
// commit) shares with the in-memory one (atlas_builder.cpp), so that both write the same bytes.
#pragma once

#include <cstdint>
#include <string>

#include "atlas_tile_digest.hpp"
#include "atlas_tiling.hpp"
#include "eodm/atlas_format.hpp"
#include "eodmc/aligned_bytes.hpp"
#include "eodmc/atlas_builder.hpp"
#include "eodmc/node_list.hpp"

namespace eodmc {

// A tile's record before its file is known: place, flags, own bounds and source digest.
eodm::format::TileRecord recordOf(const TileGrid& g, uint64_t i, const TileSummary& s);

// The manifest's header for the world `source` frames (its nodes are not read).
eodm::format::AtlasHeader headerOf(const NodeList& source, const TileGrid& g, uint64_t generation);

bool fileHasSize(const std::string& path, uint64_t size);

// Whether the file at `path` holds exactly these bytes (it was not damaged): a read of one tile.
bool holdsBytes(const std::string& path, const AlignedBytes& bytes);

// The generation of a manifest already in place whose header is sound, else 0 (a build
// replaces whatever is there).
uint64_t currentGeneration(const std::string& dir);

// The result's tileBytes and distinctFiles from its records.
void countFiles(AtlasResult& result);

}  // namespace eodmc
