// What `eodmc view DIR` serves of an atlas directory (docs/viewer.md, "An atlas"): its manifest
// and the tile files the manifest names, under atlas/ by their names in the directory, and
// nothing else of it (no generation, no lock, no file the manifest does not name). Every one is
// checked before anything is served, as the atlas's queries and eodmc verify check it: the
// manifest as Atlas::open does, each tile as the atlas maps it (its size, content hash and frame
// against its record) and as Verify::Full does, with --full also rebuilt. A file that resolves
// out of the directory (a symbolic link to elsewhere) is refused, and so is anything that is not
// a regular file (eodm/regular_file.hpp). The bytes served are views into the mappings the checks
// read, which stay mapped (no cap) while it serves: a file swapped for another by a rename is not
// seen; one rewritten in place (eodmc never does, docs/atlas.md) is refused by the page's module,
// which checks every tile's hash again.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "eodm/atlas.hpp"
#include "map_proof.hpp"

namespace eodmc::cli {

struct AtlasFile {
  std::string name;  // "atlas/manifest.eodm-atlas", "atlas/tiles/<hash>.eodm"
  std::string_view bytes;
};

class ViewedAtlas {
 public:
  // The WebAssembly module's memory can grow to 2 GiB (wasm32, emscripten). The page loads the
  // tiles its view needs and unloads the least recently used past a cap on their bytes: 1 GiB
  // by default, at most 1.5 GiB, leaving the rest to the page's pictures and the module's own
  // allocations.
  static constexpr uint64_t kDefaultPageMemory = uint64_t{1} << 30;
  static constexpr uint64_t kMaxPageMemory = uint64_t{3} << 29;

  // Opens and checks DIR; throws naming the file at fault, or when a tile alone would take more
  // than `maxPageMemory` of the page's memory (tileMemory()).
  ViewedAtlas(const std::string& dir, uint64_t maxPageMemory, const MapProof& proof);

  const eodm::Atlas& atlas() const { return atlas_; }
  const std::vector<AtlasFile>& files() const { return files_; }
  const std::string& checked() const { return checked_; }  // the `checked` line
  uint64_t maxPageMemory() const { return maxPageMemory_; }

  // What the page's module takes for tile i: its record's file on its own (Atlas maps a tile per
  // record), read into 64-byte aligned memory (Map::open in WebAssembly, runtime/src/map_open.cpp).
  uint64_t tileMemory(size_t i) const;

  // The box the page shows first, lo[d] then hi[d] in world units: the whole extent when every
  // tile fits the page's cap, else the largest square (across the first two axes, all of the
  // third) around the extent's centre, in halvings of the tile grid, whose tiles take at most
  // half the cap, leaving the other half to the neighbours its queries consult.
  std::vector<double> firstView() const;

 private:
  // The tiles' memory whose cubes meet [lo, hi) across the first two axes.
  uint64_t memoryMeeting(const double* lo, const double* hi) const;

  eodm::Atlas atlas_;
  uint64_t maxPageMemory_;
  std::vector<AtlasFile> files_;
  std::string checked_;
};

}  // namespace eodmc::cli
