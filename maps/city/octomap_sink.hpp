// The city's points as an OctoMap tree (octomap::OcTree), for comparing a map's bytes with
// OctoMap's of the same world: each point's voxel is set occupied, at the clamping maximum a
// long run of hits converges to; nothing is ray cast, so free space stays unknown, as in a
// surface cloud's map built with `--free-space none`. The voxel is the one `eodmc build` bins
// the PCD's point into, floor(x / resolution) of the point as the cloud stores it (the floats
// point_sink.hpp makes), so the tree and the cloud give the same occupied voxels. The tree is pruned as it grows and
// its memory checked against a cap every 65536 points; it is written (pruned, binary, .bt)
// through a temporary renamed into place.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

namespace octomap {
class OcTree;
}

namespace city {

class TemporaryFile;

class OctomapSink {
 public:
  // `maxMemory`: bytes the tree may take (0: no cap), estimated from its nodes at
  // kBytesPerNode. `reach`: how far from 0 the points go along each axis (all are >= 0).
  // Throws std::invalid_argument for a resolution OctoMap cannot keep, or whose keys do not
  // reach that far.
  OctomapSink(const std::string& path, double resolution, uint64_t maxMemory, const double reach[3]);
  ~OctomapSink();
  OctomapSink(const OctomapSink&) = delete;
  OctomapSink& operator=(const OctomapSink&) = delete;

  void add(float x, float y, float z);

  // Prunes the tree and writes it to `out` (not finished: the caller finishes and publishes).
  void write(TemporaryFile& out);

  uint64_t nodes() const;
  uint64_t memoryUsage() const;  // the library's own count (OcTree::memoryUsage), O(nodes)

  // What a node costs on the heap, the estimate the cap uses: a leaf is a 16-byte node in a
  // 32-byte malloc chunk, an inner node that too and its 64-byte array of child pointers (80
  // bytes); about a quarter of a surface's nodes are inner ones (a plane crosses 4 of a cube's
  // 8 octants), so 32 + 80 / 4 = 52 on average (as measured at the peak of a 100 m and a 200 m
  // city at 0.1 m), rounded up.
  static constexpr uint64_t kBytesPerNode = 56;

 private:
  void checkMemory() const;

  std::string path_;
  double resolution_;
  uint64_t maxMemory_;
  std::unique_ptr<octomap::OcTree> tree_;
  float occupied_;  // the log-odds each point's voxel is set to
  uint64_t added_ = 0;
  uint32_t last_[3] = {~0u, ~0u, ~0u};  // the last key set: runs of points in one voxel skip the tree
};

}  // namespace city
