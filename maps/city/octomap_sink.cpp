#include "octomap_sink.hpp"

#include <fcntl.h>
#include <octomap/OcTree.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include "stderr_silence.hpp"
#include "temporary_file.hpp"

namespace city {

namespace {

constexpr int64_t kKeyCentre = 32768;  // OctoMap's key of the voxel [0, resolution): 16-bit keys
constexpr int64_t kKeySpace = 65536;

// v as %g prints it, with more digits when 6 do not read back as v.
std::string text(double v) {
  char s[32];
  for (int digits = 6; digits <= 17; ++digits) {
    std::snprintf(s, sizeof s, "%.*g", digits, v);
    if (std::strtod(s, nullptr) == v) break;
  }
  return s;
}

std::string mebibytes(uint64_t bytes) {
  char s[32];
  std::snprintf(s, sizeof s, "%.0f MiB", static_cast<double>(bytes) / (1 << 20));
  return s;
}

}  // namespace

OctomapSink::OctomapSink(const std::string& path, double resolution, uint64_t maxMemory, const double reach[3])
    : path_(path), resolution_(resolution), maxMemory_(maxMemory) {
  if (!(resolution > 0) || !std::isfinite(resolution))
    throw std::invalid_argument("--resolution must be a positive number of metres");
  for (int a = 0; a < 3; ++a)
    if (!(std::floor(reach[a] / resolution) < kKeyCentre))
      throw std::invalid_argument(path + ": the city reaches " + text(reach[a]) + " m from 0 along " + "xyz"[a] +
                                  ", past the 32768 voxels of " + text(resolution) +
                                  " m an OctoMap's 16-bit keys hold each way: give a coarser --resolution");
  // The file's header keeps the resolution as the library prints it, with 6 significant digits:
  // a resolution that does not survive that would be read back as another one.
  std::ostringstream printed;
  printed << resolution;
  if (std::strtod(printed.str().c_str(), nullptr) != resolution)
    throw std::invalid_argument("--resolution " + text(resolution) +
                                ": a .bt file keeps 6 significant digits of it (" + printed.str() +
                                "); give one that has at most 6");
  tree_ = std::make_unique<octomap::OcTree>(resolution);
  occupied_ = tree_->getClampingThresMaxLog();
}

OctomapSink::~OctomapSink() = default;

void OctomapSink::add(float x, float y, float z) {
  // As eodmc bins the cloud's point (not the library's coordToKey, which multiplies by
  // 1 / resolution and may round the other way near a voxel's face).
  const double p[3] = {x, y, z};
  octomap::OcTreeKey key;
  bool same = true;
  for (int a = 0; a < 3; ++a) {
    const int64_t k = static_cast<int64_t>(std::floor(p[a] / resolution_)) + kKeyCentre;
    if (k < 0 || k >= kKeySpace)
      throw std::runtime_error(path_ + ": a point lies outside OctoMap's 16-bit keys (32768 voxels of " +
                               text(resolution_) + " m each way from 0): give a coarser --resolution");
    key[a] = static_cast<octomap::key_type>(k);
    same &= last_[a] == key[a];
  }
  if (++added_ % 65536 == 0) checkMemory();
  if (same) return;
  for (int a = 0; a < 3; ++a) last_[a] = key[a];
  // Prunes on the way back up; a voxel already at the maximum returns at once.
  tree_->updateNode(key, occupied_);
}

void OctomapSink::checkMemory() const {
  if (maxMemory_ && tree_->size() > maxMemory_ / kBytesPerNode)
    throw std::runtime_error(path_ + ": the OctoMap tree passed " + std::to_string(tree_->size()) + " nodes, about " +
                             mebibytes(tree_->size() * kBytesPerNode) + " at ~" + std::to_string(kBytesPerNode) +
                             " bytes each, more than --max-memory " + mebibytes(maxMemory_) +
                             ": give a smaller --size, a coarser --resolution or a larger --max-memory");
}

void OctomapSink::write(TemporaryFile& out) {
  // writeBinary prunes and sets every node to its maximum likelihood first (here a no-op: every
  // voxel is at the clamping maximum already). The encoding is 2 bits per child: the file is a
  // small fraction of the tree, held once in memory.
  std::ostringstream bytes;
  bool written;
  {
    eodmc::StderrSilence quiet;
    written = tree_->writeBinary(bytes);
  }
  if (!written || !bytes) throw std::runtime_error(path_ + ": liboctomap could not write the tree");
  const std::string s = bytes.str();
  out.write(s.data(), s.size());
}

uint64_t OctomapSink::nodes() const { return tree_->size(); }

uint64_t OctomapSink::memoryUsage() const { return tree_->memoryUsage(); }

}  // namespace city
