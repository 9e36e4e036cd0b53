// ViewedAtlas (view_atlas.hpp): an atlas directory opened and checked for `eodmc view`, and the
// files of it that the server offers.
#include "view_atlas.hpp"

#include <algorithm>
#include <cstdlib>
#include <memory>
#include <set>
#include <stdexcept>

#include "eodm/atlas_format.hpp"
#include "eodm/eodm.hpp"
#include "memory_budget.hpp"

namespace eodmc::cli {

namespace {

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

uint64_t ViewedAtlas::tileMemory(size_t i) const { return (atlas_.tile(i).byteSize + 63) / 64 * 64; }

uint64_t ViewedAtlas::memoryMeeting(const double* lo, const double* hi) const {
  uint64_t total = 0;
  for (size_t i = 0; i < atlas_.tileCount(); ++i) {
    bool meets = true;
    for (int a = 0; a < 2; ++a) {
      double tlo, thi;
      eodm::format::ownPartAlong(atlas_.header(), atlas_.tile(i), a, tlo, thi);
      meets &= tlo < hi[a] && lo[a] < thi;
    }
    if (meets) total += tileMemory(i);
  }
  return total;
}

std::vector<double> ViewedAtlas::firstView() const {
  const int d = atlas_.dimension();
  double lo[3], hi[3];
  atlas_.extent(lo, hi);
  uint64_t all = 0;
  for (size_t i = 0; i < atlas_.tileCount(); ++i) all += tileMemory(i);
  if (all > maxPageMemory_) {
    const eodm::format::AtlasHeader& h = atlas_.header();
    const double edge = static_cast<double>(uint64_t{1} << h.tileLevels) * atlas_.voxelSize();
    const double centre[2] = {(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2};
    double half = std::max(h.tileDims[0], h.tileDims[1]) * edge / 2, viewLo[2], viewHi[2];
    do {
      half /= 2;
      for (int a = 0; a < 2; ++a) viewLo[a] = std::max(lo[a], centre[a] - half), viewHi[a] = std::min(hi[a], centre[a] + half);
    } while (half > edge / 2 && memoryMeeting(viewLo, viewHi) > maxPageMemory_ / 2);
    for (int a = 0; a < 2; ++a) lo[a] = viewLo[a], hi[a] = viewHi[a];
  }
  std::vector<double> view(lo, lo + d);
  view.insert(view.end(), hi, hi + d);
  return view;
}

ViewedAtlas::ViewedAtlas(const std::string& dir, uint64_t maxPageMemory, const MapProof& proof)
    : atlas_(openChecked(dir, realPath(dir))), maxPageMemory_(maxPageMemory) {
  const std::string realDir = realPath(dir);
  for (size_t i = 0; i < atlas_.tileCount(); ++i)
    if (tileMemory(i) > maxPageMemory)
      throw std::runtime_error(atlas_.tilePath(i) + ": needs " + formatBytes(tileMemory(i)) +
                               " of the page's WebAssembly memory, where --max-page-memory lets it hold " +
                               formatBytes(maxPageMemory) + " of tiles at once; eodmc render " + dir + " draws it without a browser");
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
