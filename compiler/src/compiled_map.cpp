#include "compiled_map.hpp"

#include "temporary_file.hpp"

#include "eodm/crc32c.hpp"
#include "eodm/eodm.hpp"
#include "eodm/regular_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>
#include <stdexcept>

namespace eodmc {

namespace fmt = eodm::format;

std::vector<SectionBytes> sectionBytes(const CompiledMap& m) {
  using Id = fmt::SectionId;
  auto of = [](const auto& v) { return std::make_pair(static_cast<const void*>(v.data()), uint64_t{v.size() * sizeof v[0]}); };
  std::vector<SectionBytes> out;
  for (const fmt::SectionInfo& info : fmt::kSections) {
    std::pair<const void*, uint64_t> p;
    switch (info.id) {
      case Id::Nodes: p = of(m.nodes); break;
      case Id::TopCells: p = of(m.topCells); break;
      case Id::IndexBlocks: p = of(m.indexBlocks); break;
      case Id::Bricks: p = of(m.bricks); break;
      case Id::Faces: p = of(m.faces); break;
      case Id::Lists: p = of(m.lists); break;
      case Id::Boxes: p = of(m.boxes); break;
      case Id::Cell1: p = of(m.cell1); break;
      case Id::Inner1: p = of(m.inner1); break;
      case Id::Cell2: p = of(m.cell2); break;
      case Id::Inner2: p = of(m.inner2); break;
      case Id::BoxTree: p = of(m.boxTree); break;
      case Id::Build: p = {&m.build, sizeof m.build}; break;
      case Id::TopLower: p = of(m.topLower); break;
    }
    out.push_back({&info, p.first, p.second});
  }
  return out;
}

AlignedBytes serialize(const CompiledMap& m) {
  const std::vector<SectionBytes> p = sectionBytes(m);
  fmt::Header h;
  std::memset(&h, 0, sizeof h);
  std::memcpy(h.magic, fmt::kMagic, 8);
  h.versionMajor = fmt::kVersionMajor;
  h.versionMinor = fmt::kVersionMinor;
  h.dimension = static_cast<uint8_t>(m.dimension);
  h.levels = static_cast<uint8_t>(m.levels);
  h.topLevels = static_cast<uint8_t>(m.topLevels);
  h.boundShift = static_cast<uint8_t>(m.boundShift);
  h.topLowerLevels = static_cast<uint8_t>(m.topLowerLevels);
  h.headerSize = fmt::kHeaderSize;
  h.sectionCount = fmt::kSectionCount;
  for (int a = 0; a < 3; ++a) h.origin[a] = m.origin[a];
  h.voxelSize = m.voxelSize;
  h.sourceFlags = m.sourceFlags;
  h.occupiedThreshold = m.occupiedThreshold;
  for (int a = 0; a < 3; ++a) {
    const bool used = a < m.dimension;
    h.extentLo[a] = used ? m.extentLo[a] : 0;
    h.extentHi[a] = used ? m.extentHi[a] : 0;
    h.topLo[a] = used ? m.topLo[a] : 0;
    h.topDims[a] = used ? m.topDims[a] : 1;
  }
  h.leafCount = m.leafCount;
  h.whiteCount = m.whiteCount();
  h.blackCount = m.blackCount;
  h.nodeCount = m.nodes.size();
  h.faceCount = static_cast<uint32_t>(m.faces.size());
  h.boxCount = static_cast<uint32_t>(m.boxes.size() / (2 * m.dimension));
  h.brickCount = static_cast<uint32_t>(m.bricks.size());
  uint64_t offset = fmt::alignUp(fmt::kHeaderSize);
  for (uint32_t i = 0; i < fmt::kSectionCount; ++i) {
    h.sections[i] = {i + 1, eodm::crc32c::compute(p[i].data, p[i].bytes), offset, p[i].bytes};
    offset = fmt::alignUp(offset + p[i].bytes);
  }
  h.fileSize = offset;
  h.headerCrc = 0;
  h.headerCrc = eodm::crc32c::compute(&h, sizeof h);
  AlignedBytes out(offset);
  std::memset(out.data(), 0, offset);
  std::memcpy(out.data(), &h, sizeof h);
  for (uint32_t i = 0; i < fmt::kSectionCount; ++i)
    if (p[i].bytes) std::memcpy(out.data() + h.sections[i].offset, p[i].data, p[i].bytes);
  // The writer never hands on bytes its reader refuses: the header's rules, as Map::open checks
  // them (O(1)), are checked here, so a gap between the two fails the build that made the map,
  // not the first query of a tile an atlas maps hours later.
  eodm::OpenOptions written;
  written.name = "the map being written";
  eodm::Map::view(out.data(), out.size(), written);
  return out;
}

namespace {

void writeAll(int fd, const unsigned char* data, size_t size, const std::string& path) {
  size_t done = 0;
  while (done < size) {
    const ssize_t n = ::write(fd, data + done, size - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(path + ": write failed: " + std::strerror(errno));
    }
    done += static_cast<size_t>(n);
  }
}

}  // namespace

void writeFileAtomically(const std::string& path, const unsigned char* data, size_t size) {
  if (writesInPlace(path)) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd < 0) throw std::runtime_error(path + ": cannot open for writing: " + std::strerror(errno));
    try {
      writeAll(fd, data, size, path);
    } catch (...) {
      ::close(fd);
      throw;
    }
    if (::close(fd) != 0) throw std::runtime_error(path + ": write failed: " + std::strerror(errno));
    return;
  }
  TemporaryFile tmp(path);
  writeAll(tmp.fd(), data, size, path);
  tmp.commit();
}

void writeRegularFileAtomically(const std::string& path, const unsigned char* data, size_t size) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode))
    throw std::runtime_error(S_ISDIR(st.st_mode) ? eodm::isADirectory(path)
                                                 : path + ": not a regular file (" + eodm::nonRegularKind(st.st_mode) +
                                                       "), where this directory keeps a regular file: remove it");
  TemporaryFile tmp(path);
  writeAll(tmp.fd(), data, size, path);
  tmp.commit();
}

}  // namespace eodmc
