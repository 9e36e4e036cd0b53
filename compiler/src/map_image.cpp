#include "eodmc/map_image.hpp"

#include "eodm/crc32c.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace eodmc {

namespace fmt = eodm::format;

namespace {

struct Part {
  const void* data;
  uint64_t bytes;
};

std::vector<Part> parts(const MapImage& m) {
  return {{m.leaves.data(), m.leaves.size() * sizeof(fmt::LeafEntry)},
          {m.topCells.data(), m.topCells.size() * sizeof(fmt::TopCell)},
          {m.indexBlocks.data(), m.indexBlocks.size() * sizeof(uint32_t)},
          {m.faces.data(), m.faces.size() * sizeof(fmt::FaceEntry)},
          {m.lists.data(), m.lists.size() * sizeof(uint32_t)},
          {m.boxes.data(), m.boxes.size() * sizeof(int32_t)},
          {m.cell1.data(), m.cell1.size() * sizeof(fmt::Cell1)},
          {m.inner1.data(), m.inner1.size() * sizeof(fmt::Inner1)},
          {m.cell2.data(), m.cell2.size() * sizeof(fmt::Cell2)},
          {m.inner2.data(), m.inner2.size() * sizeof(fmt::Inner2)}};
}

}  // namespace

std::vector<SectionSize> sectionSizes(const MapImage& m) {
  static const char* names[] = {"Leaves", "TopCells", "IndexBlocks", "Faces", "Lists", "Boxes", "Cell1", "Inner1", "Cell2", "Inner2"};
  std::vector<SectionSize> out;
  const std::vector<Part> p = parts(m);
  for (size_t i = 0; i < p.size(); ++i) out.push_back({names[i], p[i].bytes});
  return out;
}

AlignedBytes serialize(const MapImage& m) {
  static_assert(fmt::kSectionCount == 10);
  const std::vector<Part> p = parts(m);
  fmt::Header h;
  std::memset(&h, 0, sizeof h);
  std::memcpy(h.magic, fmt::kMagic, 8);
  h.versionMajor = fmt::kVersionMajor;
  h.versionMinor = fmt::kVersionMinor;
  h.dimension = static_cast<uint8_t>(m.dimension);
  h.levels = static_cast<uint8_t>(m.levels);
  h.topLevels = static_cast<uint8_t>(m.topLevels);
  h.boundShift = static_cast<uint8_t>(m.boundShift);
  h.headerSize = fmt::kHeaderSize;
  h.sectionCount = fmt::kSectionCount;
  for (int a = 0; a < 3; ++a) h.origin[a] = m.origin[a];
  h.voxelSize = m.voxelSize;
  h.sourceFlags = m.sourceFlags;
  h.occupiedThreshold = m.occupiedThreshold;
  h.leafCount = m.leaves.size();
  h.faceCount = static_cast<uint32_t>(m.faces.size());
  h.boxCount = static_cast<uint32_t>(m.boxes.size() / (2 * m.dimension));
  h.whiteCount = m.whiteCount();
  h.blackCount = m.blackCount;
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
  return out;
}

namespace {

void writeAll(int fd, const unsigned char* data, size_t size, const std::string& path, const std::string& tmp) {
  size_t done = 0;
  while (done < size) {
    const ssize_t n = ::write(fd, data + done, size - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int e = errno;
      ::close(fd);
      if (!tmp.empty()) ::unlink(tmp.c_str());
      throw std::runtime_error(path + ": write failed: " + std::strerror(e));
    }
    done += static_cast<size_t>(n);
  }
}

}  // namespace

void writeFileAtomically(const std::string& path, const unsigned char* data, size_t size) {
  // A device, FIFO or terminal is written in place: renaming over it would replace the device
  // itself with a regular file (as root, even /dev/null).
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    if (S_ISDIR(st.st_mode)) throw std::runtime_error(path + ": is a directory");
    const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd < 0) throw std::runtime_error(path + ": cannot open for writing: " + std::strerror(errno));
    writeAll(fd, data, size, path, "");
    if (::close(fd) != 0) throw std::runtime_error(path + ": write failed: " + std::strerror(errno));
    return;
  }
  std::string tmp = path + ".tmp.XXXXXX";
  int fd = ::mkstemp(tmp.data());
  if (fd < 0) throw std::runtime_error(path + ": cannot create a temporary file: " + std::strerror(errno));
  writeAll(fd, data, size, path, tmp);
  const bool synced = ::fchmod(fd, 0644) == 0 && ::fsync(fd) == 0;
  const int syncError = errno;
  if (::close(fd) != 0 || !synced) {
    const int e = synced ? errno : syncError;
    ::unlink(tmp.c_str());
    throw std::runtime_error(path + ": cannot finish writing: " + std::strerror(e));
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int e = errno;
    ::unlink(tmp.c_str());
    throw std::runtime_error(path + ": cannot rename the temporary file into place: " + std::strerror(e));
  }
}

}  // namespace eodmc
