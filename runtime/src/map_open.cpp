// Opening a map: mmap the file, then validate the header and every section's bounds once, so
// that queries can read without checks beyond cheap index clamps (the FlatBuffers-verifier
// model). Validation is O(1) in the file's size: it reads the header, never the sections.
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <string>

#include "eodm/crc32c.hpp"
#include "eodm/eodm.hpp"
#include "eodm/format.hpp"
#include "open_failure.hpp"

namespace eodm {

namespace fmt = eodm::format;

using detail::fail;
using detail::hex;

namespace detail {

const char* sectionName(uint32_t id) {
  switch (static_cast<fmt::SectionId>(id)) {
    case fmt::SectionId::Leaves: return "Leaves";
    case fmt::SectionId::TopCells: return "TopCells";
    case fmt::SectionId::IndexBlocks: return "IndexBlocks";
    case fmt::SectionId::Faces: return "Faces";
    case fmt::SectionId::Lists: return "Lists";
    case fmt::SectionId::Boxes: return "Boxes";
    case fmt::SectionId::Cell1: return "Cell1";
    case fmt::SectionId::Inner1: return "Inner1";
    case fmt::SectionId::Cell2: return "Cell2";
    case fmt::SectionId::Inner2: return "Inner2";
  }
  return "unknown";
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
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw Error(path + ": cannot open: " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    int e = errno;
    ::close(fd);
    throw Error(path + ": cannot stat: " + std::strerror(e));
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    throw Error(path + ": not a regular file");
  }
  const size_t size = static_cast<size_t>(st.st_size);
  if (size < fmt::kHeaderSize) {
    ::close(fd);
    fail(path, 0, "file is " + std::to_string(size) + " bytes, shorter than the " +
                      std::to_string(fmt::kHeaderSize) + "-byte header");
  }
  void* data = ::mmap(nullptr, size, PROT_READ, MAP_SHARED, fd, 0);
  int e = errno;
  ::close(fd);  // the mapping keeps the file alive
  if (data == MAP_FAILED) throw Error(path + ": cannot mmap: " + std::strerror(e));
  Map map;
  map.data_ = data;
  map.size_ = size;
  map.mapped_ = true;
  map.bind(data, size, path, options);  // on throw, ~Map unmaps
  return map;
}

Map Map::view(const void* data, size_t size, const OpenOptions& options) {
  const std::string name = options.name ? options.name : "<memory>";
  if (data == nullptr || size < fmt::kHeaderSize)
    fail(name, 0, "buffer of " + std::to_string(size) + " bytes is shorter than the header");
  if (reinterpret_cast<uintptr_t>(data) % 8 != 0) fail(name, 0, "buffer is not 8-byte aligned");
  Map map;
  map.data_ = data;
  map.size_ = size;
  map.bind(data, size, name, options);
  return map;
}

void Map::bind(const void* data, size_t size, const std::string& name, const OpenOptions& options) {
  fmt::Header h;
  std::memcpy(&h, data, sizeof h);
  static const unsigned char kSwapped[8] = {'M', 'D', 'O', 'E', '\n', '\r', '\n', 0x1a};
  if (std::memcmp(h.magic, fmt::kMagic, 8) != 0) {
    if (std::memcmp(h.magic, kSwapped, 4) == 0) fail(name, 0, "byte-swapped magic: big-endian file");
    fail(name, 0, "not an .eodm file (bad magic)");
  }
  if (h.versionMajor != fmt::kVersionMajor)
    fail(name, offsetof(fmt::Header, versionMajor),
         "format version " + std::to_string(h.versionMajor) + "." + std::to_string(h.versionMinor) +
             " is not supported (this reader knows " + std::to_string(fmt::kVersionMajor) + ".x)");
  if (h.headerSize != fmt::kHeaderSize)
    fail(name, offsetof(fmt::Header, headerSize), "header size " + std::to_string(h.headerSize));
  if (h.fileSize != size)
    fail(name, offsetof(fmt::Header, fileSize),
         "header declares " + std::to_string(h.fileSize) + " bytes but the file has " +
             std::to_string(size) + " (truncated or appended)");
  if (h.dimension != 2 && h.dimension != 3)
    fail(name, offsetof(fmt::Header, dimension), "dimension " + std::to_string(h.dimension));
  if (h.levels < 1 || h.levels > fmt::kMaxLevels)
    fail(name, offsetof(fmt::Header, levels), "levels " + std::to_string(h.levels));
  if (h.topLevels > h.levels || h.topLevels * h.dimension > 27)
    fail(name, offsetof(fmt::Header, topLevels), "top table levels " + std::to_string(h.topLevels));
  if (h.boundShift > 16)
    fail(name, offsetof(fmt::Header, boundShift), "bound shift " + std::to_string(h.boundShift));
  if (h.sectionCount != fmt::kSectionCount)
    fail(name, offsetof(fmt::Header, sectionCount), "section count " + std::to_string(h.sectionCount));
  if (!(h.voxelSize > 0) || !std::isfinite(h.voxelSize))
    fail(name, offsetof(fmt::Header, voxelSize), "voxel size is not a positive number");
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(h.origin[a])) fail(name, offsetof(fmt::Header, origin) + 8 * a, "origin is not finite");

  const uint64_t worldCodes = uint64_t{1} << (h.dimension * h.levels);
  if (h.leafCount < 1 || h.leafCount > worldCodes)
    fail(name, offsetof(fmt::Header, leafCount), "leaf count " + std::to_string(h.leafCount));
  if (h.whiteCount > h.leafCount || h.blackCount > h.leafCount || h.whiteCount + h.blackCount != h.leafCount)
    fail(name, offsetof(fmt::Header, whiteCount), "white and black counts do not add up to the leaf count");

  // Sections: in id order, aligned, inside the file, not overlapping each other or the header.
  const uint64_t topEntries = uint64_t{1} << (h.dimension * h.topLevels);
  uint64_t previousEnd = fmt::kHeaderSize;
  const unsigned char* base = static_cast<const unsigned char*>(data);
  const void* ptr[fmt::kSectionCount + 1] = {};
  uint64_t count[fmt::kSectionCount + 1] = {};
  for (uint32_t i = 0; i < fmt::kSectionCount; ++i) {
    const fmt::SectionEntry& s = h.sections[i];
    const uint64_t at = offsetof(fmt::Header, sections) + i * sizeof(fmt::SectionEntry);
    if (s.id != i + 1) fail(name, at, "section " + std::to_string(i) + " has id " + std::to_string(s.id));
    const std::string what = std::string("section ") + detail::sectionName(s.id);
    if (s.offset % fmt::kSectionAlignment != 0) fail(name, at + 8, what + " is not 64-byte aligned");
    if (s.offset < previousEnd) fail(name, at + 8, what + " overlaps the header or the previous section");
    if (s.offset > size || s.size > size - s.offset)
      fail(name, at + 16, what + " extends past the end of the file");
    previousEnd = s.offset + s.size;
    uint64_t elem = 1, expected = UINT64_MAX;
    switch (static_cast<fmt::SectionId>(s.id)) {
      case fmt::SectionId::Leaves: elem = sizeof(fmt::LeafEntry); expected = h.leafCount; break;
      case fmt::SectionId::TopCells: elem = sizeof(fmt::TopCell); expected = topEntries; break;
      case fmt::SectionId::IndexBlocks: elem = 4u << h.dimension; break;
      case fmt::SectionId::Faces: elem = sizeof(fmt::FaceEntry); expected = h.faceCount; break;
      case fmt::SectionId::Lists: elem = 4; break;
      case fmt::SectionId::Boxes: elem = 8 * h.dimension; expected = h.boxCount; break;
      case fmt::SectionId::Cell1: elem = sizeof(fmt::Cell1); break;
      case fmt::SectionId::Inner1: elem = sizeof(fmt::Inner1); break;
      case fmt::SectionId::Cell2: elem = sizeof(fmt::Cell2); break;
      case fmt::SectionId::Inner2: elem = sizeof(fmt::Inner2); break;
    }
    if (s.size % elem != 0) fail(name, at + 16, what + " size is not a whole number of records");
    count[s.id] = s.size / elem;
    if (expected != UINT64_MAX && count[s.id] != expected)
      fail(name, at + 16, what + " holds " + std::to_string(count[s.id]) + " records, expected " +
                              std::to_string(expected));
    if (count[s.id] >= fmt::kInnerBit) fail(name, at + 16, what + " has too many records");
    ptr[s.id] = base + s.offset;
  }
  // Last: the field checks above name what is wrong; this catches damage that still looks valid.
  {
    fmt::Header zeroed = h;
    zeroed.headerCrc = 0;
    const uint32_t crc = crc32c::compute(&zeroed, sizeof zeroed);
    if (crc != h.headerCrc)
      fail(name, offsetof(fmt::Header, headerCrc),
           "header checksum mismatch (stored " + hex(h.headerCrc) + ", computed " + hex(crc) + "): the header is damaged");
  }

  using Id = fmt::SectionId;
  auto at = [&](Id id) { return ptr[static_cast<uint32_t>(id)]; };
  auto records = [&](Id id) { return count[static_cast<uint32_t>(id)]; };
  if (h.dimension == 2 && (records(Id::Cell2) != 0 || records(Id::Inner2) != 0))
    fail(name, offsetof(fmt::Header, sections), "a 2D map has 2D cell sections");

  dimension_ = h.dimension;
  levels_ = h.levels;
  topLevels_ = h.topLevels;
  for (int a = 0; a < 3; ++a) origin_[a] = h.origin[a];
  voxelSize_ = h.voxelSize;
  invVoxelSize_ = 1.0 / h.voxelSize;
  boundShift_ = h.boundShift;
  leafCount_ = h.leafCount;
  whiteCount_ = h.whiteCount;
  leaves_ = at(Id::Leaves);
  topCells_ = at(Id::TopCells);
  indexBlocks_ = static_cast<const uint32_t*>(at(Id::IndexBlocks));
  indexBlockCount_ = records(Id::IndexBlocks);
  faces_ = at(Id::Faces);
  faceCount_ = records(Id::Faces);
  lists_ = static_cast<const uint32_t*>(at(Id::Lists));
  listCount_ = records(Id::Lists);
  boxes_ = static_cast<const int32_t*>(at(Id::Boxes));
  boxCount_ = records(Id::Boxes);
  cell1_ = at(Id::Cell1);
  cell1Count_ = records(Id::Cell1);
  inner1_ = at(Id::Inner1);
  inner1Count_ = records(Id::Inner1);
  cell2_ = at(Id::Cell2);
  cell2Count_ = records(Id::Cell2);
  inner2_ = at(Id::Inner2);
  inner2Count_ = records(Id::Inner2);
  if (options.verify == Verify::Full) verifyContents(name);
}

void Map::release() {
  if (mapped_ && data_ != nullptr) ::munmap(const_cast<void*>(data_), size_);
  data_ = nullptr;
  mapped_ = false;
}

Map::~Map() { release(); }

Map::Map(Map&& other) noexcept { *this = std::move(other); }

Map& Map::operator=(Map&& other) noexcept {
  if (this != &other) {
    release();
    std::memcpy(static_cast<void*>(this), &other, sizeof(Map));
    other.data_ = nullptr;
    other.mapped_ = false;
  }
  return *this;
}

}  // namespace eodm
