#include "atlas_directory.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "compiled_map.hpp"
#include "eodm/crc32c.hpp"

namespace eodmc {

namespace fmt = eodm::format;

namespace {

constexpr const char* kLockName = "writer.lock";
constexpr const char* kTemporaryMark = ".tmp.";  // TemporaryFile's names: DESTINATION.tmp.*

bool endsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// The decimal generation a generations/ entry is named for, else 0.
uint64_t generationOfName(const std::string& name) {
  if (!endsWith(name, fmt::kManifestSuffix)) return 0;
  const std::string digits = name.substr(0, name.size() - std::strlen(fmt::kManifestSuffix));
  if (digits.empty() || digits.size() > 19 || digits[0] == '0') return 0;
  uint64_t g = 0;
  for (char c : digits) {
    if (c < '0' || c > '9') return 0;
    g = g * 10 + static_cast<uint64_t>(c - '0');
  }
  return g;
}

}  // namespace

std::vector<std::string> directoryEntries(const std::string& dir) {
  std::vector<std::string> names;
  DIR* d = ::opendir(dir.c_str());
  if (d == nullptr) {
    if (errno == ENOENT) return names;
    throw std::runtime_error(dir + ": cannot list the directory: " + std::strerror(errno));
  }
  while (const dirent* e = ::readdir(d)) {
    const std::string name = e->d_name;
    if (name != "." && name != "..") names.push_back(name);
  }
  ::closedir(d);
  std::sort(names.begin(), names.end());
  return names;
}

std::optional<fmt::ContentHash> tileNameHash(const std::string& name) {
  if (name.size() != 37 || name.compare(32, 5, ".eodm") != 0) return std::nullopt;
  fmt::ContentHash hash;
  for (size_t i = 0; i < 32; ++i) {
    const char c = name[i];
    const int v = c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : -1;
    if (v < 0) return std::nullopt;
    uint64_t& half = i < 16 ? hash.hi : hash.lo;  // hi then lo, as toHex writes them
    half = half << 4 | static_cast<uint64_t>(v);
  }
  return hash;
}

namespace {

void makeDirectory(const std::string& path) {
  if (::mkdir(path.c_str(), 0755) != 0 && errno != EEXIST)
    throw std::runtime_error(path + ": cannot create the directory: " + std::strerror(errno));
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) throw std::runtime_error(path + ": not a directory");
}

void removeFile(const std::string& path, std::vector<std::string>& removed) {
  if (::unlink(path.c_str()) == 0) removed.push_back(path);
  else if (errno != ENOENT) throw std::runtime_error(path + ": cannot remove: " + std::strerror(errno));
}

}  // namespace

std::string manifestPath(const std::string& dir) { return dir + "/" + fmt::kManifestName; }

std::string tilePath(const std::string& dir, const fmt::ContentHash& hash) {
  return dir + "/" + fmt::kTilesDirectory + "/" + fmt::toHex(hash) + ".eodm";
}

std::string generationPath(const std::string& dir, uint64_t generation) {
  return dir + "/" + fmt::kGenerationsDirectory + "/" + std::to_string(generation) + fmt::kManifestSuffix;
}

AtlasWriterLock::AtlasWriterLock(const std::string& dir, bool create) {
  if (create) makeDirectory(dir);
  const std::string path = dir + "/" + kLockName;
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error(path + ": cannot open the lock: " + std::strerror(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int e = errno;
    ::close(fd_);
    fd_ = -1;
    if (e == EWOULDBLOCK)
      throw std::runtime_error(dir + ": another eodmc is writing this atlas (it holds " + path + "); try again once it ends");
    throw std::runtime_error(path + ": cannot lock: " + std::strerror(e));
  }
  makeDirectory(dir + "/" + fmt::kTilesDirectory);
  makeDirectory(dir + "/" + fmt::kGenerationsDirectory);
}

AtlasWriterLock::~AtlasWriterLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the flock
}

std::vector<uint64_t> storedGenerations(const std::string& dir) {
  std::vector<uint64_t> out;
  for (const std::string& name : directoryEntries(dir + "/" + fmt::kGenerationsDirectory))
    if (const uint64_t g = generationOfName(name)) out.push_back(g);
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::string> removeDebris(const std::string& dir, uint64_t current) {
  std::vector<std::string> removed;
  // A temporary is DESTINATION.tmp.*, beside a destination of the kind its directory holds.
  auto temporaries = [&](const std::string& where, auto isDestination) {
    for (const std::string& name : directoryEntries(where)) {
      const size_t mark = name.find(kTemporaryMark);
      if (mark != std::string::npos && isDestination(name.substr(0, mark))) removeFile(where + "/" + name, removed);
    }
  };
  temporaries(dir, [](const std::string& n) { return n == fmt::kManifestName; });
  temporaries(dir + "/" + fmt::kTilesDirectory, [](const std::string& n) { return endsWith(n, ".eodm"); });
  const std::string generations = dir + "/" + fmt::kGenerationsDirectory;
  temporaries(generations, [](const std::string& n) { return generationOfName(n) != 0; });
  if (current != 0)
    for (const uint64_t g : storedGenerations(dir))
      if (g > current) removeFile(generationPath(dir, g), removed);
  return removed;
}

uint64_t nextGeneration(const std::string& dir, uint64_t current) {
  const std::vector<uint64_t> stored = storedGenerations(dir);
  return std::max(current, stored.empty() ? 0 : stored.back()) + 1;
}

std::vector<unsigned char> manifestBytes(fmt::AtlasHeader h, const std::vector<fmt::TileRecord>& records) {
  h.fileSize = uint64_t{fmt::kAtlasHeaderSize} + records.size() * fmt::kTileRecordSize;
  h.recordsCrc = eodm::crc32c::compute(records.data(), records.size() * sizeof(fmt::TileRecord));
  h.headerCrc = 0;
  h.headerCrc = eodm::crc32c::compute(&h, sizeof h);
  std::vector<unsigned char> bytes(h.fileSize);
  std::memcpy(bytes.data(), &h, sizeof h);
  if (!records.empty()) std::memcpy(bytes.data() + sizeof h, records.data(), records.size() * sizeof(fmt::TileRecord));
  return bytes;
}

void syncDirectory(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error(path + ": cannot open the directory: " + std::strerror(errno));
  const int r = ::fsync(fd);
  const int e = errno;
  ::close(fd);
  if (r != 0 && e != EINVAL) throw std::runtime_error(path + ": cannot sync the directory: " + std::strerror(e));
}

void publishManifest(const std::string& dir, const std::vector<unsigned char>& bytes, uint64_t generation,
                     const AtlasStep& step) {
  writeRegularFileAtomically(generationPath(dir, generation), bytes.data(), bytes.size());
  syncDirectory(dir + "/" + fmt::kGenerationsDirectory);
  if (step) step("generation");
  writeRegularFileAtomically(manifestPath(dir), bytes.data(), bytes.size());
  syncDirectory(dir);
  if (step) step("manifest");
}

}  // namespace eodmc
