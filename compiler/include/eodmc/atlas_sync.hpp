// Atlases over time and across machines (docs/atlas.md, "Generations", "Fleet sync"): what one
// atlas lacks of another's current generation (diff), copying that generation over (pull: the
// tiles first, the manifest last, so that a reader of the copy sees one whole generation or the
// other), and removing the files that no kept generation names (gc).
//
// Each reads manifests with eodm::Atlas's checks and writes as the builder does: atomically,
// synced, under DIR/writer.lock. Errors are std::runtime_error (eodm::Error for a manifest that
// is not one) naming the file; a failed pull or gc leaves DIR's current generation readable.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "eodm/content_hash.hpp"

namespace eodmc {

struct AtlasTileChange {
  uint32_t index[3] = {0, 0, 0};  // the tile's grid position in B
  bool added = false;             // A has no tile at that position (or no atlas at all)
  eodm::format::ContentHash from, to;  // A's file there (zero when added) and B's
  uint64_t bytes = 0;             // B's file's size
  bool ship = false;              // B's file is not in A's tiles/: a pull copies it
};

struct AtlasDiff {
  uint64_t fromGeneration = 0;  // A's current generation; 0: A has no atlas
  uint64_t toGeneration = 0;
  int dimension = 0;
  size_t tileCount = 0;             // B's
  std::vector<AtlasTileChange> changed;  // B's tiles whose file differs from A's at that position
  size_t removedTiles = 0;          // A's positions that B's grid no longer has
  size_t shipFiles = 0;             // B's distinct files missing from A's tiles/ (any position)
  uint64_t shipBytes = 0;
  uint64_t manifestBytes = 0;       // B's manifest, which ships too unless `same`
  bool same = false;                // A's manifest already is B's: nothing ships
};

// B's current generation against A's (A may be missing or empty: everything ships).
AtlasDiff diffAtlases(const std::string& a, const std::string& b);

struct AtlasPullResult {
  uint64_t previousGeneration = 0;  // DST's before (0: none, or not a valid manifest)
  uint64_t generation = 0;          // SRC's, now DST's
  size_t copiedFiles = 0;
  uint64_t copiedBytes = 0;
  bool published = true;  // false: DST already was SRC's generation
};

// Makes SRC's current generation DST's: copies each tile file DST lacks (checked against its
// name's hash on the way), syncs them, then writes the generation file and the manifest. DST is
// created if missing. Refuses to take DST back to an older generation than it has.
// `step` as AtlasBuildOptions::step ("tile", "tiles", "generation", "manifest").
AtlasPullResult pullAtlas(const std::string& src, const std::string& dst,
                          const std::function<void(const char* step)>& step = {});

struct AtlasGcResult {
  std::vector<uint64_t> kept;               // generations kept, newest first
  std::vector<uint64_t> removedGenerations;
  size_t removedTiles = 0;
  uint64_t removedBytes = 0;
  size_t removedDebris = 0;  // temporaries and unpublished generation files of interrupted writers
};

// Keeps the current generation and the keep - 1 newest older ones in DIR/generations/, removes
// the other generation files, then every tile file that no kept generation names. Refuses
// (removing nothing) when a kept generation's manifest cannot be read. keep >= 1.
AtlasGcResult collectAtlas(const std::string& dir, size_t keep);

}  // namespace eodmc
