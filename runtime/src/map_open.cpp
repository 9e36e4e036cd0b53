// Opening a map: mmap the file, then validate the header and every section's bounds once, so
// that queries can read without checks beyond cheap index clamps (the FlatBuffers-verifier
// model). Validation is O(1) in the file's size: it reads the header, never the sections.
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>
#include <type_traits>
#include <utility>

#include "eodm/crc32c.hpp"
#include "eodm/eodm.hpp"
#include "eodm/format.hpp"
#include "eodm/regular_file.hpp"
#include "eodm/world_units.hpp"
#include "open_failure.hpp"

namespace eodm {

namespace fmt = eodm::format;

using detail::fail;
using detail::hex;

namespace {

#ifdef __EMSCRIPTEN__
// In WebAssembly (the viewer, web/build.sh) emscripten's mmap of a file is a copy into memory of
// its own, in whole 64 KiB pages at a 64 KiB boundary: 128 KiB for an atlas tile of a few
// hundred bytes. The same copy here, read into 64-byte aligned memory of the file's size.
void* mapFile(int fd, size_t size) {
  char* data = static_cast<char*>(std::aligned_alloc(64, (size + 63) / 64 * 64));
  if (data == nullptr) {
    errno = ENOMEM;
    return MAP_FAILED;
  }
  for (size_t done = 0; done < size;) {
    const ssize_t n = ::read(fd, data + done, size - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int e = n < 0 ? errno : EIO;  // shorter than its size said: changed under us
      std::free(data);
      errno = e;
      return MAP_FAILED;
    }
    done += static_cast<size_t>(n);
  }
  return data;
}
void unmapFile(const void* data, size_t) { std::free(const_cast<void*>(data)); }
#else
void* mapFile(int fd, size_t size) { return ::mmap(nullptr, size, PROT_READ, MAP_SHARED, fd, 0); }
void unmapFile(const void* data, size_t size) { ::munmap(const_cast<void*>(data), size); }
#endif

}  // namespace

namespace detail {

const char* sectionName(uint32_t id) {
  const char* name = fmt::sectionName(id);
  return name ? name : "unknown";
}

}  // namespace detail

const char* toString(Status s) {
  switch (s) {
    case Status::Free: return "free";
    case Status::Collision: return "collision";
    case Status::Outside: return "outside";
  }
  return "?";
}

Map Map::open(const std::string& path, const OpenOptions& options) {
  // Refused before a blocking open: a FIFO would hang here (eodm/regular_file.hpp).
  const RegularFile file = openRegularFile(path);
  if (file.fd < 0) throw Error(file.error);
  const int fd = file.fd;
  const size_t size = static_cast<size_t>(file.size);
  if (size < fmt::kHeaderSize) {
    ::close(fd);
    fail(path, 0, "file is " + std::to_string(size) + " bytes, shorter than the " +
                      std::to_string(fmt::kHeaderSize) + "-byte header");
  }
  void* data = mapFile(fd, size);
  int e = errno;
  ::close(fd);  // the mapping keeps the file alive
  if (data == MAP_FAILED) throw Error(path + ": cannot mmap: " + std::strerror(e));
  Map map;
  map.s_.data = data;
  map.s_.size = size;
  map.s_.mapped = true;
  map.bind(data, size, path, options);  // on throw, ~Map unmaps
  return map;
}

Map Map::view(const void* data, size_t size, const OpenOptions& options) {
  const std::string name = options.name ? options.name : "<memory>";
  if (data == nullptr || size < fmt::kHeaderSize)
    fail(name, 0, "buffer of " + std::to_string(size) + " bytes is shorter than the header");
  if (reinterpret_cast<uintptr_t>(data) % 8 != 0) fail(name, 0, "buffer is not 8-byte aligned");
  Map map;
  map.s_.data = data;
  map.s_.size = size;
  map.bind(data, size, name, options);
  return map;
}

void Map::checkHeader(const fmt::Header& h, size_t size, const std::string& name) {
  static const unsigned char kSwapped[8] = {'M', 'D', 'O', 'E', '\n', '\r', '\n', 0x1a};
  if (std::memcmp(h.magic, fmt::kMagic, 8) != 0) {
    if (std::memcmp(h.magic, kSwapped, 4) == 0) fail(name, 0, "byte-swapped magic: big-endian file");
    fail(name, 0, "not an .eodm file (bad magic)");
  }
  if (h.versionMajor != fmt::kVersionMajor) {
    std::string what = "format version " + std::to_string(h.versionMajor) + "." + std::to_string(h.versionMinor) +
                       " is not supported (this reader knows " + std::to_string(fmt::kVersionMajor) + ".x)";
    if (h.versionMajor < fmt::kVersionMajor) what += "; rebuild the map from its source with this eodmc";
    fail(name, offsetof(fmt::Header, versionMajor), what);
  }
  if (h.headerSize != fmt::kHeaderSize)
    fail(name, offsetof(fmt::Header, headerSize), "header size " + std::to_string(h.headerSize));
  if (h.fileSize != size)
    fail(name, offsetof(fmt::Header, fileSize),
         "header declares " + std::to_string(h.fileSize) + " bytes but the file has " + std::to_string(size) +
             " (truncated or appended)");
  if (h.dimension != 2 && h.dimension != 3)
    fail(name, offsetof(fmt::Header, dimension), "dimension " + std::to_string(h.dimension));
  if (h.levels < 1 || h.levels > fmt::kMaxLevels)
    fail(name, offsetof(fmt::Header, levels), "levels " + std::to_string(h.levels));
  if (h.topLevels > h.levels || h.topLevels * h.dimension > fmt::kMaxGridBits)
    fail(name, offsetof(fmt::Header, topLevels), "top table levels " + std::to_string(h.topLevels));
  if (h.boundShift > 16) fail(name, offsetof(fmt::Header, boundShift), "bound shift " + std::to_string(h.boundShift));
  if (h.topLowerLevels > h.levels - h.topLevels || (h.topLevels + h.topLowerLevels) * h.dimension > fmt::kMaxGridBits)
    fail(name, offsetof(fmt::Header, topLowerLevels), "lower grid levels " + std::to_string(h.topLowerLevels));
  // A later minor version may append sections; this reader knows the first kSectionCount and
  // needs the first kRequiredSections (a 2.0 file has no Build section).
  if (h.sectionCount < fmt::kRequiredSections || h.sectionCount > fmt::kMaxSections)
    fail(name, offsetof(fmt::Header, sectionCount), "section count " + std::to_string(h.sectionCount));
  // The units every reader of them accepts (eodm/world_units.hpp); unused axes only finite.
  if (const char* why = voxelSizeProblem(h.voxelSize)) fail(name, offsetof(fmt::Header, voxelSize), why);
  for (int a = 0; a < 3; ++a) {
    const char* why = a < h.dimension ? originProblem(h.voxelSize, h.origin[a])
                                      : std::isfinite(h.origin[a]) ? nullptr : "origin is not finite";
    if (why) fail(name, offsetof(fmt::Header, origin) + 8 * a, why);
  }
  // The extent lies in the world, the top grid in the world and around the extent.
  const uint64_t edge = uint64_t{1} << h.levels;
  const int shift = h.levels - h.topLevels;
  for (int a = 0; a < 3; ++a) {
    const bool used = a < h.dimension;
    const uint64_t lo = h.extentLo[a], hi = h.extentHi[a], topLo = h.topLo[a], dims = h.topDims[a];
    if (used ? !(lo < hi && hi <= edge) : (lo != 0 || hi != 0))
      fail(name, offsetof(fmt::Header, extentLo) + 4 * a,
           "extent [" + std::to_string(lo) + ", " + std::to_string(hi) + ") along axis " + std::to_string(a));
    const bool gridFits = used ? dims >= 1 && (topLo + dims) << shift <= edge && topLo <= lo >> shift &&
                                     ((hi - 1) >> shift) < topLo + dims
                               : topLo == 0 && dims == 1;
    if (!gridFits)
      fail(name, offsetof(fmt::Header, topLo) + 4 * a,
           "top grid [" + std::to_string(topLo) + ", " + std::to_string(topLo + dims) + ") along axis " +
               std::to_string(a) + " does not fit the world and the extent");
  }
  const uint64_t worldCodes = uint64_t{1} << (h.dimension * h.levels);
  if (h.leafCount < 1 || h.leafCount > worldCodes)
    fail(name, offsetof(fmt::Header, leafCount), "leaf count " + std::to_string(h.leafCount));
  if (h.whiteCount > h.leafCount || h.blackCount > h.leafCount || h.whiteCount + h.blackCount != h.leafCount)
    fail(name, offsetof(fmt::Header, whiteCount), "white and black counts do not add up to the leaf count");
  // Split white leaves can make more nodes than leaves, never more than the world has voxels.
  if (h.nodeCount < 1 || h.nodeCount > worldCodes || h.nodeCount > fmt::kMaxNodes)
    fail(name, offsetof(fmt::Header, nodeCount), "node count " + std::to_string(h.nodeCount));
}

void Map::checkHeaderCrc(const fmt::Header& h, const std::string& name) {
  fmt::Header zeroed = h;
  zeroed.headerCrc = 0;
  const uint32_t crc = crc32c::compute(&zeroed, sizeof zeroed);
  if (crc != h.headerCrc)
    fail(name, offsetof(fmt::Header, headerCrc),
         "header checksum mismatch (stored " + hex(h.headerCrc) + ", computed " + hex(crc) + "): the header is damaged");
}

Map::Tables Map::checkSections(const fmt::Header& h, const void* data, size_t size, const std::string& name) {
  // In id order, aligned, inside the file, not overlapping each other or the header.
  const uint64_t topEntries = uint64_t{h.topDims[0]} * h.topDims[1] * h.topDims[2];
  const unsigned char* base = static_cast<const unsigned char*>(data);
  uint64_t previousEnd = fmt::kHeaderSize;
  const void* ptr[fmt::kSectionCount + 1] = {};
  uint64_t count[fmt::kSectionCount + 1] = {};
  for (uint32_t i = 0; i < h.sectionCount; ++i) {
    const fmt::SectionEntry& s = h.sections[i];
    const uint64_t at = offsetof(fmt::Header, sections) + i * sizeof(fmt::SectionEntry);
    if (s.id != i + 1) fail(name, at, "section " + std::to_string(i) + " has id " + std::to_string(s.id));
    const std::string what = std::string("section ") + detail::sectionName(s.id);
    if (s.offset % fmt::kSectionAlignment != 0) fail(name, at + 8, what + " is not 64-byte aligned");
    if (s.offset < previousEnd) fail(name, at + 8, what + " overlaps the header or the previous section");
    if (s.offset > size || s.size > size - s.offset) fail(name, at + 16, what + " extends past the end of the file");
    previousEnd = s.offset + s.size;
    if (i >= fmt::kSectionCount) continue;  // unknown to this reader: skipped
    using Id = fmt::SectionId;
    const uint64_t elem = fmt::kSections[i].recordSize(h.dimension);
    uint64_t expected = UINT64_MAX;
    switch (static_cast<Id>(s.id)) {
      case Id::Nodes: expected = h.nodeCount; break;
      case Id::TopCells: expected = topEntries; break;
      case Id::Bricks: expected = h.brickCount; break;
      case Id::Faces: expected = h.faceCount; break;
      case Id::Boxes: expected = h.boxCount; break;
      case Id::BoxTree: expected = fmt::boxTreeNodes(h.boxCount); break;
      case Id::Build: expected = 1; break;
      case Id::TopLower: expected = topEntries << (h.dimension * h.topLowerLevels); break;
      default: break;
    }
    if (s.size % elem != 0) fail(name, at + 16, what + " size is not a whole number of records");
    count[s.id] = s.size / elem;
    if (expected != UINT64_MAX && count[s.id] != expected)
      fail(name, at + 16, what + " holds " + std::to_string(count[s.id]) + " records, expected " + std::to_string(expected));
    if (count[s.id] >= fmt::kInnerBit) fail(name, at + 16, what + " has too many records");
    ptr[s.id] = base + s.offset;
  }
  using Id = fmt::SectionId;
  auto records = [&](Id id) { return count[static_cast<uint32_t>(id)]; };
  if (h.dimension == 2 && (records(Id::Cell2) != 0 || records(Id::Inner2) != 0))
    fail(name, offsetof(fmt::Header, sections), "a 2D map has 2D cell sections");
  Tables t;
  // Binds a table of the file to its pointer and, where given, its record count.
  auto bind = [&](Id id, auto& pointer, uint64_t* recordCount = nullptr) {
    pointer = static_cast<std::remove_reference_t<decltype(pointer)>>(ptr[static_cast<uint32_t>(id)]);
    if (recordCount != nullptr) *recordCount = records(id);
  };
  bind(Id::Nodes, t.nodes, &t.nodeCount);
  bind(Id::TopCells, t.topCells);
  bind(Id::IndexBlocks, t.indexBlocks, &t.indexBlockCount);
  bind(Id::Bricks, t.bricks, &t.brickCount);
  bind(Id::Faces, t.faces, &t.faceCount);
  bind(Id::Lists, t.lists, &t.listCount);
  bind(Id::Boxes, t.boxes, &t.boxCount);
  bind(Id::Cell1, t.cell1, &t.cell1Count);
  bind(Id::Inner1, t.inner1, &t.inner1Count);
  bind(Id::Cell2, t.cell2, &t.cell2Count);
  bind(Id::Inner2, t.inner2, &t.inner2Count);
  bind(Id::BoxTree, t.boxTree);
  static const uint8_t kNoTopLower = 0;
  if (h.sectionCount > static_cast<uint32_t>(Id::TopLower) - 1) {
    bind(Id::TopLower, t.topLower);
    t.topLowerMask = ~uint64_t{0};
  } else {
    t.topLower = &kNoTopLower;
  }
  return t;
}

void Map::bind(const void* data, size_t size, const std::string& name, const OpenOptions& options) {
  fmt::Header h;
  std::memcpy(&h, data, sizeof h);
  checkHeader(h, size, name);
  s_.t = checkSections(h, data, size, name);
  // Last: the field checks name what is wrong; the checksum catches damage that still looks valid.
  checkHeaderCrc(h, name);
  s_.dimension = h.dimension;
  s_.levels = h.levels;
  s_.topLevels = h.topLevels;
  for (int a = 0; a < 3; ++a) {
    s_.extentLo[a] = h.extentLo[a];
    s_.extentHi[a] = h.extentHi[a];
    s_.topLo[a] = h.topLo[a];
    s_.topDims[a] = h.topDims[a];
    s_.gridLo[a] = h.topLo[a] << (h.levels - h.topLevels);
    s_.gridHi[a] = (h.topLo[a] + h.topDims[a]) << (h.levels - h.topLevels);
    const bool used = a < h.dimension;
    s_.lowerLo[a] = used ? h.topLo[a] << h.topLowerLevels : 0;
    s_.lowerDims[a] = used ? h.topDims[a] << h.topLowerLevels : 1;
  }
  s_.lowerShift = h.levels - h.topLevels - h.topLowerLevels;
  for (int a = 0; a < 3; ++a) s_.origin[a] = h.origin[a];
  s_.voxelSize = h.voxelSize;
  s_.invVoxelSize = 1.0 / h.voxelSize;
  s_.boundShift = h.boundShift;
  for (int k = 0; k < 64; ++k) {
    const fmt::NodeCountPair pair = fmt::boxTreeNodePair(uint64_t{h.boxCount} >> k);
    s_.boxTreeNodesAt[k][0] = pair.of;
    s_.boxTreeNodesAt[k][1] = pair.ofNext;
  }
  s_.leafCount = h.leafCount;
  s_.whiteCount = h.whiteCount;
  s_.euclideanLists = h.versionMinor >= fmt::kEuclideanListsMinor;
  if (options.verify == Verify::Full) verifyContents(name);
}

const fmt::Header& Map::header() const { return *static_cast<const fmt::Header*>(s_.data); }

void Map::release() {
  if (s_.mapped && s_.data != nullptr) unmapFile(s_.data, s_.size);
  s_ = State{};
}

Map::~Map() { release(); }

Map::Map(Map&& other) noexcept : s_(std::exchange(other.s_, State{})) {}

Map& Map::operator=(Map&& other) noexcept {
  if (this != &other) {
    release();
    s_ = std::exchange(other.s_, State{});
  }
  return *this;
}

}  // namespace eodm
