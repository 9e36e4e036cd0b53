// diff, pull and gc of atlases (eodmc/atlas_sync.hpp): manifests read by eodm::Atlas, files
// written as atlas_directory.hpp says.
#include "eodmc/atlas_sync.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>

#include "atlas_directory.hpp"
#include "compiled_map.hpp"
#include "map_file_io.hpp"
#include "eodm/atlas.hpp"
#include "eodm/atlas_format.hpp"

namespace eodmc {

namespace fmt = eodm::format;

namespace {

using Key = std::pair<uint64_t, uint64_t>;
using Index = std::array<uint32_t, 3>;

eodm::AtlasOptions manifestOnly(uint64_t generation = 0) {
  eodm::AtlasOptions o;
  o.checkTileHashes = false;
  o.generation = generation;
  return o;
}

bool exists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;
}

bool fileHasSize(const std::string& path, uint64_t size) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && static_cast<uint64_t>(st.st_size) == size;
}

// The atlas in `dir` if it has a manifest; one that is there but is not a manifest throws.
std::optional<eodm::Atlas> openIfPresent(const std::string& dir) {
  if (!exists(manifestPath(dir))) return std::nullopt;
  return eodm::Atlas::open(dir, manifestOnly());
}

const unsigned char* manifestData(const eodm::Atlas& atlas) {
  // The header is the start of the manifest's one flat mapping, header().fileSize bytes long.
  return reinterpret_cast<const unsigned char*>(&atlas.header());
}

bool sameDirectory(const std::string& a, const std::string& b) {
  struct stat sa {}, sb {};
  return ::stat(a.c_str(), &sa) == 0 && ::stat(b.c_str(), &sb) == 0 && sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

}  // namespace

AtlasDiff diffAtlases(const std::string& a, const std::string& b) {
  const eodm::Atlas to = eodm::Atlas::open(b, manifestOnly());
  const std::optional<eodm::Atlas> from = openIfPresent(a);
  AtlasDiff diff;
  diff.toGeneration = to.generation();
  diff.dimension = to.dimension();
  diff.tileCount = to.tileCount();
  diff.manifestBytes = to.header().fileSize;
  std::map<Index, Key> before;
  if (from) {
    diff.fromGeneration = from->generation();
    diff.same = from->header().fileSize == to.header().fileSize &&
                std::memcmp(manifestData(*from), manifestData(to), to.header().fileSize) == 0;
    for (size_t i = 0; i < from->tileCount(); ++i) {
      const fmt::TileRecord& r = from->tile(i);
      before[{r.index[0], r.index[1], r.index[2]}] = {r.hashLo, r.hashHi};
    }
  }
  std::set<Key> shipped;
  std::set<Index> positions;
  for (size_t i = 0; i < to.tileCount(); ++i) {
    const fmt::TileRecord& r = to.tile(i);
    const Index at{r.index[0], r.index[1], r.index[2]};
    positions.insert(at);
    const Key file{r.hashLo, r.hashHi};
    // A file A's tiles/ lacks ships once, whichever position names it.
    const bool ship = !fileHasSize(tilePath(a, {r.hashLo, r.hashHi}), r.byteSize) && shipped.insert(file).second;
    if (ship) ++diff.shipFiles, diff.shipBytes += r.byteSize;
    const auto was = before.find(at);
    if (was != before.end() && was->second == file) continue;
    AtlasTileChange c;
    std::copy(r.index, r.index + 3, c.index);
    c.added = was == before.end();
    if (!c.added) c.from = {was->second.first, was->second.second};
    c.to = {r.hashLo, r.hashHi};
    c.bytes = r.byteSize;
    c.ship = ship || shipped.count(file) > 0;
    diff.changed.push_back(c);
  }
  for (const auto& [at, file] : before) diff.removedTiles += positions.count(at) == 0;
  return diff;
}

AtlasPullResult pullAtlas(const std::string& src, const std::string& dst, const std::function<void(const char*)>& step) {
  const eodm::Atlas source = eodm::Atlas::open(src, manifestOnly());
  if (sameDirectory(src, dst)) throw std::runtime_error(dst + ": is " + src + " itself; pull into another directory");
  AtlasWriterLock lock(dst, true);
  AtlasPullResult result;
  result.generation = source.generation();
  std::optional<eodm::Atlas> current;
  try {
    current = openIfPresent(dst);
  } catch (const eodm::Error&) {
    // A damaged manifest in DST is what the pull replaces; a FIFO or device there is not, and is
    // refused before anything is copied (as its writer would refuse it last).
    struct stat st {};
    if (::stat(manifestPath(dst).c_str(), &st) == 0 && !S_ISREG(st.st_mode)) throw;
  }
  if (current) {
    result.previousGeneration = current->generation();
    if (current->generation() > source.generation())
      throw std::runtime_error(dst + ": has generation " + std::to_string(current->generation()) + ", newer than " + src +
                               "'s " + std::to_string(source.generation()) + "; a pull does not take an atlas back");
    if (current->header().fileSize == source.header().fileSize &&
        std::memcmp(manifestData(*current), manifestData(source), source.header().fileSize) == 0) {
      result.published = false;
      return result;
    }
  }
  removeDebris(dst, result.previousGeneration);
  std::set<Key> done;
  for (size_t i = 0; i < source.tileCount(); ++i) {
    const fmt::TileRecord& r = source.tile(i);
    const fmt::ContentHash hash{r.hashLo, r.hashHi};
    if (!done.insert({r.hashLo, r.hashHi}).second) continue;
    const std::string to = tilePath(dst, hash);
    if (fileHasSize(to, r.byteSize)) continue;  // named by its content: already these bytes
    const std::string from = source.tilePath(i);
    const AlignedBytes bytes = readWholeFile(from);  // a regular file only: a FIFO is refused, never waited on
    if (bytes.size() != r.byteSize || fmt::contentHash(bytes.data(), bytes.size()) != hash)
      throw std::runtime_error(from + ": is not the tile " + manifestPath(src) + " names (its size or content hash differs); " +
                               dst + " keeps generation " + std::to_string(result.previousGeneration));
    writeRegularFileAtomically(to, bytes.data(), bytes.size());
    ++result.copiedFiles;
    result.copiedBytes += bytes.size();
    if (step) step("tile");
  }
  syncDirectory(dst + "/" + fmt::kTilesDirectory);
  if (step) step("tiles");
  const unsigned char* manifest = manifestData(source);
  publishManifest(dst, std::vector<unsigned char>(manifest, manifest + source.header().fileSize), source.generation(), step);
  return result;
}

AtlasGcResult collectAtlas(const std::string& dir, size_t keep) {
  if (keep < 1) throw std::invalid_argument("gc: --keep must be at least 1 (the current generation)");
  if (!exists(manifestPath(dir)))
    throw std::runtime_error(dir + ": no atlas here (" + manifestPath(dir) + " is missing)");
  AtlasWriterLock lock(dir, false);
  const eodm::Atlas current = eodm::Atlas::open(dir, manifestOnly());
  AtlasGcResult result;
  result.removedDebris = removeDebris(dir, current.generation()).size();
  // Which generations stay, and every file they name; any that cannot be read stops the gc
  // before anything is removed.
  std::vector<uint64_t> stored = storedGenerations(dir);
  std::set<Key> named;
  auto name = [&](const eodm::Atlas& atlas) {
    for (size_t i = 0; i < atlas.tileCount(); ++i) named.insert({atlas.tile(i).hashLo, atlas.tile(i).hashHi});
  };
  name(current);
  result.kept.push_back(current.generation());
  std::vector<uint64_t> older;
  for (const uint64_t g : stored)
    if (g < current.generation()) older.push_back(g);
  std::sort(older.rbegin(), older.rend());
  for (size_t k = 0; k < older.size() && result.kept.size() < keep; ++k) {
    name(eodm::Atlas::open(dir, manifestOnly(older[k])));
    result.kept.push_back(older[k]);
  }
  // The current generation's own file, should it be missing, so that later gcs know it.
  if (!exists(generationPath(dir, current.generation()))) {
    const unsigned char* bytes = manifestData(current);
    writeRegularFileAtomically(generationPath(dir, current.generation()), bytes, current.header().fileSize);
  }
  // Generation files first: a gc stopped between the two steps leaves tiles no generation
  // names (the next gc removes them), never a generation without its tiles.
  std::vector<std::string> removed;
  for (const uint64_t g : stored) {
    if (std::find(result.kept.begin(), result.kept.end(), g) != result.kept.end()) continue;
    if (::unlink(generationPath(dir, g).c_str()) != 0 && errno != ENOENT)
      throw std::runtime_error(generationPath(dir, g) + ": cannot remove: " + std::strerror(errno));
    result.removedGenerations.push_back(g);
  }
  syncDirectory(dir + "/" + fmt::kGenerationsDirectory);
  const std::string tiles = dir + "/" + fmt::kTilesDirectory;
  for (const std::string& n : directoryEntries(tiles)) {
    const std::optional<fmt::ContentHash> hash = tileNameHash(n);  // anything else is left alone
    if (!hash || named.count({hash->lo, hash->hi})) continue;
    const std::string path = tiles + "/" + n;
    struct stat st {};
    const uint64_t bytes = ::stat(path.c_str(), &st) == 0 ? static_cast<uint64_t>(st.st_size) : 0;
    if (::unlink(path.c_str()) != 0) {
      if (errno == ENOENT) continue;
      throw std::runtime_error(path + ": cannot remove: " + std::strerror(errno));
    }
    ++result.removedTiles;
    result.removedBytes += bytes;
  }
  syncDirectory(tiles);
  return result;
}

}  // namespace eodmc
