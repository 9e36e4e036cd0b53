// Atlas::open: the manifest mapped and validated in full (it is small: one record per tile);
// refresh(): the same for the directory's newest manifest, keeping the tiles it shares.
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>

#include "atlas_impl.hpp"
#include "atlas_manifest.hpp"
#include "eodm/content_hash.hpp"
#include "eodm/crc32c.hpp"
#include "eodm/format.hpp"
#include "eodm/regular_file.hpp"
#include "eodm/world_units.hpp"
#include "open_failure.hpp"

namespace eodm {

namespace fmt = eodm::format;
using detail::fail;

namespace {

constexpr size_t kAt(size_t offset) { return offset; }
#define EODM_AT(field) kAt(offsetof(fmt::AtlasHeader, field))

// Every field of the header that the rest of the reader relies on, in file order.
void checkHeader(const fmt::AtlasHeader& h, size_t size, const std::string& name) {
  if (std::memcmp(h.magic, fmt::kAtlasMagic, 8) != 0) {
    if (std::memcmp(h.magic, fmt::kMagic, 8) == 0)
      fail(name, 0, "this is a .eodm map, not an atlas manifest (open it with eodm::Map)");
    fail(name, 0, "bad magic: not an EODM atlas manifest");
  }
  if (h.versionMajor != fmt::kAtlasVersionMajor)
    fail(name, EODM_AT(versionMajor), "atlas version " + std::to_string(h.versionMajor) + " is not supported (this reader knows " +
                                          std::to_string(fmt::kAtlasVersionMajor) + ")");
  if (h.dimension != 2 && h.dimension != 3) fail(name, EODM_AT(dimension), "dimension " + std::to_string(h.dimension) + " is not 2 or 3");
  if (h.levels < 1 || h.levels > fmt::kMaxLevels) fail(name, EODM_AT(levels), "levels " + std::to_string(h.levels) + " is outside 1..16");
  if (h.tileLevels > h.levels)
    fail(name, EODM_AT(tileLevels), "tileLevels " + std::to_string(h.tileLevels) + " exceeds levels " + std::to_string(h.levels));
  if (h.headerSize != fmt::kAtlasHeaderSize) fail(name, EODM_AT(headerSize), "headerSize " + std::to_string(h.headerSize) + " is not 192");
  if (h.recordSize != fmt::kTileRecordSize) fail(name, EODM_AT(recordSize), "recordSize " + std::to_string(h.recordSize) + " is not " +
                                                                                std::to_string(fmt::kTileRecordSize));
  if (h.fileSize != size)
    fail(name, EODM_AT(fileSize), "fileSize " + std::to_string(h.fileSize) + " but the file is " + std::to_string(size) + " bytes");
  // The units every reader of them accepts, as a map's header (eodm/world_units.hpp); unused
  // axes only finite.
  if (const char* why = voxelSizeProblem(h.voxelSize)) fail(name, EODM_AT(voxelSize), why);
  for (int a = 0; a < 3; ++a) {
    const char* why = a < h.dimension ? originProblem(h.voxelSize, h.origin[a])
                                      : std::isfinite(h.origin[a]) ? nullptr : "origin is not finite";
    if (why) fail(name, EODM_AT(origin) + 8 * a, why);
  }
  const uint32_t world = uint32_t{1} << h.levels;
  uint64_t count = 1;
  for (int a = 0; a < 3; ++a) {
    const bool used = a < h.dimension;
    if (used ? !(h.extentLo[a] < h.extentHi[a] && h.extentHi[a] <= world) : (h.extentLo[a] || h.extentHi[a]))
      fail(name, EODM_AT(extentLo) + 4 * a, "the extent along axis " + std::to_string(a) + " is empty or leaves the world");
    // The grid is exactly the tiles meeting the extent: the lookup relies on it.
    const uint32_t lo = used ? h.extentLo[a] >> h.tileLevels : 0;
    const uint32_t dims = used ? ((h.extentHi[a] - 1) >> h.tileLevels) - lo + 1 : 1;
    if (h.tileLo[a] != lo || h.tileDims[a] != dims)
      fail(name, EODM_AT(tileLo) + 4 * a, "the tile grid along axis " + std::to_string(a) + " is not the tiles meeting the extent");
    count *= dims;
  }
  if (h.halo > world) fail(name, EODM_AT(halo), "halo " + std::to_string(h.halo) + " exceeds the world");
  if (h.tileCount != count)
    fail(name, EODM_AT(tileCount), "tileCount " + std::to_string(h.tileCount) + " but the grid has " + std::to_string(count) + " tiles");
  if (h.fileSize != uint64_t{h.headerSize} + count * h.recordSize)
    fail(name, EODM_AT(fileSize), "fileSize " + std::to_string(h.fileSize) + " is not the header plus " + std::to_string(count) + " records");
  fmt::AtlasHeader copy = h;
  copy.headerCrc = 0;
  const uint32_t crc = crc32c::compute(&copy, sizeof copy);
  if (crc != h.headerCrc) fail(name, EODM_AT(headerCrc), "header checksum " + detail::hex(h.headerCrc) + ", computed " + detail::hex(crc));
}

void checkRecords(const fmt::AtlasHeader& h, const fmt::TileRecord* records, const std::string& name) {
  const uint32_t crc = crc32c::compute(records, size_t{h.tileCount} * sizeof(fmt::TileRecord));
  if (crc != h.recordsCrc)
    fail(name, EODM_AT(recordsCrc), "record table checksum " + detail::hex(h.recordsCrc) + ", computed " + detail::hex(crc));
  const uint64_t world = uint64_t{1} << h.levels;
  for (uint64_t i = 0; i < h.tileCount; ++i) {
    const fmt::TileRecord& r = records[i];
    const uint64_t at = h.headerSize + i * sizeof(fmt::TileRecord);
    uint64_t rest = i;
    for (int a = 0; a < 3; ++a) {
      const uint32_t want = a < h.dimension ? h.tileLo[a] + static_cast<uint32_t>(rest % h.tileDims[a]) : 0;
      if (a < h.dimension) rest /= h.tileDims[a];
      if (r.index[a] != want) fail(name, at + offsetof(fmt::TileRecord, index), "tile record " + std::to_string(i) + " is not in grid order");
    }
    if (r.byteSize < fmt::kHeaderSize)
      fail(name, at + offsetof(fmt::TileRecord, byteSize), "tile record " + std::to_string(i) + ": byteSize is smaller than a map header");
    if (r.flags & ~fmt::kTileHasObstacles) fail(name, at + offsetof(fmt::TileRecord, flags), "tile record " + std::to_string(i) + ": unknown flags");
    for (int a = 0; a < 3; ++a) {
      const bool ok = (r.flags & fmt::kTileHasObstacles) && a < h.dimension ? r.ownLo[a] < r.ownHi[a] && r.ownHi[a] <= world
                                                                             : r.ownLo[a] == 0 && r.ownHi[a] == 0;
      if (!ok) fail(name, at + offsetof(fmt::TileRecord, ownLo) + 4 * a, "tile record " + std::to_string(i) + ": bad obstacle bounds");
    }
  }
}

#undef EODM_AT

void checkSize(size_t size, const std::string& name) {
  if (size < fmt::kAtlasHeaderSize)
    fail(name, 0, "file is " + std::to_string(size) + " bytes, shorter than the 192-byte manifest header");
}

}  // namespace

void detail::checkAtlasManifest(const void* data, size_t size, const std::string& name) {
  checkSize(size, name);
  const auto* h = static_cast<const fmt::AtlasHeader*>(data);
  checkHeader(*h, size, name);
  checkRecords(*h, reinterpret_cast<const fmt::TileRecord*>(static_cast<const unsigned char*>(data) + h->headerSize), name);
}

std::unique_ptr<Atlas::Impl> Atlas::Impl::openManifest(const std::string& dir, const std::string& path,
                                                     const AtlasOptions& options) {
  auto impl = std::make_unique<Impl>();
  impl->dir = dir;
  impl->options = options;
  impl->manifestPath = path;
  // Refused before a blocking open, as Map::open refuses one (eodm/regular_file.hpp): a FIFO as
  // the manifest would hang every reader of the atlas, and every writer that opens it first.
  const RegularFile file = openRegularFile(path);
  if (file.fd < 0) throw Error(file.error);
  const int fd = file.fd;
  impl->device = file.device;
  impl->inode = file.inode;
  const size_t size = static_cast<size_t>(file.size);
  if (size < fmt::kAtlasHeaderSize) {
    ::close(fd);
    checkSize(size, path);
  }
  void* data = ::mmap(nullptr, size, PROT_READ, MAP_SHARED, fd, 0);
  const int e = errno;
  ::close(fd);
  if (data == MAP_FAILED) throw Error(path + ": cannot mmap: " + std::strerror(e));
  impl->data = data;
  impl->size = size;
  detail::checkAtlasManifest(data, size, path);
  const auto* h = static_cast<const fmt::AtlasHeader*>(data);
  const auto* records = reinterpret_cast<const fmt::TileRecord*>(static_cast<const unsigned char*>(data) + h->headerSize);
  if (options.generation != 0 && h->generation != options.generation)
    fail(path, offsetof(fmt::AtlasHeader, generation),
         "generation " + std::to_string(h->generation) + ", but the file is named for generation " + std::to_string(options.generation));

  Impl& m = *impl;
  m.header = h;
  m.records = records;
  m.d = h->dimension;
  m.levels = h->levels;
  m.tileLevels = h->tileLevels;
  m.world = uint32_t{1} << h->levels;
  m.halo = h->halo;
  m.voxelSize = h->voxelSize;
  m.invVoxelSize = 1.0 / h->voxelSize;
  for (int a = 0; a < 3; ++a) {
    m.origin[a] = h->origin[a];
    m.extentLo[a] = h->extentLo[a], m.extentHi[a] = h->extentHi[a];
    m.tileLo[a] = h->tileLo[a], m.tileDims[a] = h->tileDims[a];
  }
  m.tileCount = h->tileCount;
  m.slots.reset(new TileSlot[m.tileCount]);
  m.capped = options.maxMappedBytes > 0;
  m.owners.resize(m.tileCount);
  return impl;
}

namespace {

std::string manifestPathOf(const std::string& dir, const AtlasOptions& options) {
  if (options.generation == 0) return dir + "/" + fmt::kManifestName;
  return dir + "/" + fmt::kGenerationsDirectory + "/" + std::to_string(options.generation) + fmt::kManifestSuffix;
}

}  // namespace

Atlas Atlas::open(const std::string& dir, const AtlasOptions& options) {
  return Atlas(Impl::openManifest(dir, manifestPathOf(dir, options), options));
}

bool Atlas::refresh() {
  Impl& now = *impl_;
  if (now.options.generation != 0) return false;  // a kept generation never changes
  struct stat st {};
  if (::stat(now.manifestPath.c_str(), &st) != 0) throw Error(now.manifestPath + ": cannot open for reading: " + std::strerror(errno));
  // A manifest is only ever replaced by a rename, and the one mapped here keeps its inode while
  // it is mapped: the same inode is the same bytes.
  if (static_cast<uint64_t>(st.st_dev) == now.device && static_cast<uint64_t>(st.st_ino) == now.inode) return false;
  std::unique_ptr<Impl> fresh = Impl::openManifest(now.dir, now.manifestPath, now.options);
  if (fresh->size == now.size && std::memcmp(fresh->data, now.data, now.size) == 0) {
    now.device = fresh->device, now.inode = fresh->inode;  // the same generation written again
    return false;
  }
  fresh->carryTilesFrom(now);
  impl_ = std::move(fresh);
  return true;
}

void Atlas::Impl::tileExtent(size_t i, uint32_t* lo, uint32_t* hi) const {
  const int64_t edge = int64_t{1} << tileLevels;
  for (int a = 0; a < d; ++a) {
    const int64_t t = records[i].index[a];
    lo[a] = static_cast<uint32_t>(std::max<int64_t>(extentLo[a], t * edge - halo));
    hi[a] = static_cast<uint32_t>(std::min<int64_t>(extentHi[a], (t + 1) * edge + halo));
  }
}

std::string Atlas::Impl::tilePath(size_t i) const {
  return dir + "/" + fmt::kTilesDirectory + "/" + fmt::toHex({records[i].hashLo, records[i].hashHi}) + ".eodm";
}

std::string Atlas::Impl::tileName(size_t i) const {
  const fmt::TileRecord& r = records[i];
  return manifestPath + " tile " + std::to_string(i) + " (" + std::to_string(r.index[0]) + "," + std::to_string(r.index[1]) +
         (d == 3 ? "," + std::to_string(r.index[2]) : "") + ")";
}

Atlas::Atlas(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Atlas::Atlas(Atlas&& other) noexcept = default;
Atlas& Atlas::operator=(Atlas&& other) noexcept = default;
Atlas::~Atlas() = default;

int Atlas::dimension() const { return impl_->d; }
int Atlas::levels() const { return impl_->levels; }
double Atlas::voxelSize() const { return impl_->voxelSize; }
const double* Atlas::origin() const { return impl_->origin; }
void Atlas::extent(double* lo, double* hi) const {
  for (int a = 0; a < impl_->d; ++a) {
    lo[a] = impl_->origin[a] + impl_->extentLo[a] * impl_->voxelSize;
    hi[a] = impl_->origin[a] + impl_->extentHi[a] * impl_->voxelSize;
  }
}
const format::AtlasHeader& Atlas::header() const { return *impl_->header; }
uint64_t Atlas::generation() const { return impl_->header->generation; }
size_t Atlas::tileCount() const { return impl_->tileCount; }
const format::TileRecord& Atlas::tile(size_t i) const { return impl_->records[i]; }

}  // namespace eodm
