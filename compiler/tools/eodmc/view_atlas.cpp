// ViewedAtlas (view_atlas.hpp): an atlas directory opened and checked for `eodmc view`, and the
// files of it that the server offers.
#include "view_atlas.hpp"

#include <cstdlib>
#include <memory>
#include <set>
#include <stdexcept>

#include "eodm/atlas_format.hpp"
#include "eodm/eodm.hpp"
#include "memory_budget.hpp"

namespace eodmc::cli {

namespace {

constexpr uint64_t kWasmPage = 65536;

std::string realPath(const std::string& path) {
  const std::unique_ptr<char, void (*)(void*)> real(::realpath(path.c_str(), nullptr), std::free);
  return real ? std::string(real.get()) : std::string();
}

// A file the server offers lies in the directory, itself or what its symbolic links resolve to:
// the page gets the atlas's own files, never one from elsewhere that a link points at. A file
// that does not resolve at all is left to the open that follows, which names what is wrong.
void refuseOutside(const std::string& path, const std::string& dir, const std::string& realDir) {
  const std::string real = realPath(path);
  if (!real.empty() && real.rfind(realDir + "/", 0) != 0)
    throw std::runtime_error(path + ": resolves to " + real + ", outside the atlas directory " + dir +
                             ": eodmc view serves only the atlas's own files");
}

eodm::Atlas openChecked(const std::string& dir, const std::string& realDir) {
  refuseOutside(dir + "/" + eodm::format::kManifestName, dir, realDir);
  eodm::AtlasOptions options;
  options.checkTileHashes = true;  // every tile mapped below is the file its record names
  return eodm::Atlas::open(dir, options);
}

}  // namespace

uint64_t ViewedAtlas::pageMemory(const eodm::Atlas& atlas) {
  uint64_t total = (atlas.header().fileSize + kWasmPage - 1) / kWasmPage * kWasmPage + kWasmPage;
  for (size_t i = 0; i < atlas.tileCount(); ++i) total += (atlas.tile(i).byteSize + 63) / 64 * 64;
  return total;
}

ViewedAtlas::ViewedAtlas(const std::string& dir, uint64_t maxPageMemory, const MapProof& proof)
    : atlas_(openChecked(dir, realPath(dir))) {
  const std::string realDir = realPath(dir);
  const uint64_t memory = pageMemory(atlas_);
  if (memory > maxPageMemory)
    throw std::runtime_error(dir + ": its " + std::to_string(atlas_.tileCount()) + " tiles take " + formatBytes(memory) +
                             " of the page's WebAssembly memory, which loads them all, more than --max-page-memory " +
                             formatBytes(maxPageMemory) + " allows; eodmc render " + dir + " draws it without a browser");
  files_.push_back({std::string("atlas/") + eodm::format::kManifestName,
                    std::string_view(reinterpret_cast<const char*>(&atlas_.header()), atlas_.header().fileSize)});
  std::set<std::string> served;
  for (size_t i = 0; i < atlas_.tileCount(); ++i) {
    const std::string path = atlas_.tilePath(i);  // DIR/tiles/<hash>.eodm: the manifest's name for it
    const std::string name = "atlas/" + path.substr(dir.size() + 1);
    if (served.count(name)) {
      (void)atlas_.tileMap(i);  // the same file, in this record's frame too
      continue;
    }
    refuseOutside(path, dir, realDir);
    const eodm::Map& map = atlas_.tileMap(i);  // size, content hash and frame; throws naming the file
    (void)proof.prove(static_cast<const unsigned char*>(map.data()), map.byteSize(), path);  // Verify::Full, --full's rebuild
    served.insert(name);
    files_.push_back({name, std::string_view(static_cast<const char*>(map.data()), map.byteSize())});
  }
  const std::string count = std::to_string(files_.size() - 1) + (files_.size() == 2 ? " tile file" : " tile files");
  checked_ = proof.rebuilds()
                 ? "checked     the manifest and every tile as eodmc verify " + dir +
                       " does: its size, content hash and frame as its record says; header, checksums, indices, "
                       "geometry and rebuild (" + count + ", each rebuilt identical)"
                 : "checked     the manifest and every tile: its size, content hash and frame as its record says; header, "
                   "checksums, indices and geometry (Verify::Full, as eodmc verify --quick " + dir + ", " + count +
                       "); rebuild not run: --full runs it, as eodmc verify does";
}

}  // namespace eodmc::cli
