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
  // The WebAssembly module's memory can grow to 2 GiB (wasm32, emscripten); the page loads every
  // tile into it. By default at most 1 GiB of it holds tiles, and at most 1.5 GiB when raised,
  // leaving the rest to the page's pictures and the module's own allocations.
  static constexpr uint64_t kDefaultPageMemory = uint64_t{1} << 30;
  static constexpr uint64_t kMaxPageMemory = uint64_t{3} << 29;

  // Opens and checks DIR; throws naming the file at fault, or when the tiles would take more
  // than `maxPageMemory` of the page's memory (pageMemory()).
  ViewedAtlas(const std::string& dir, uint64_t maxPageMemory, const MapProof& proof);

  const eodm::Atlas& atlas() const { return atlas_; }
  const std::vector<AtlasFile>& files() const { return files_; }
  const std::string& checked() const { return checked_; }  // the `checked` line

  // What the page's module takes for the manifest and the tiles: each record's file on its own
  // (Atlas maps a tile per record), read into 64-byte aligned memory (Map::open in WebAssembly,
  // runtime/src/map_open.cpp), and the manifest as emscripten's mmap copies a file, in whole
  // 64 KiB pages plus one page of alignment.
  static uint64_t pageMemory(const eodm::Atlas& atlas);

 private:
  eodm::Atlas atlas_;
  std::vector<AtlasFile> files_;
  std::string checked_;
};

}  // namespace eodmc::cli
