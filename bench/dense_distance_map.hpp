// The baseline every figure is measured against: the thesis' dense distance map (DM, §1.2), one
// uint16 per voxel holding the L1 distance from that voxel to the nearest obstacle voxel, and
// a collision query that is one array lookup and one comparison. It is fast and large, and
// inexact between voxel centres (it answers for the voxel, not the point): the benchmarks
// report how often it disagrees with the exact answer. (The thesis' DM took one byte a voxel;
// L1 distances in a 256^3 world reach 765, so this one takes two.)
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "eodm/morton.hpp"
#include "octree.hpp"
#include "random_box_world.hpp"

namespace eodm::bench {

template <int D>
class DenseDistanceMap {
 public:
  // From obstacle boxes, or from the black leaves of an octree.
  DenseDistanceMap(int levels, const std::vector<VoxelBox>& boxes) : DenseDistanceMap(levels) {
    for (const VoxelBox& b : boxes) fill(b.lo, b.hi);
    transform();
  }

  explicit DenseDistanceMap(const eodmc::LeafSet& leaves) : DenseDistanceMap(leaves.levels) {
    for (const eodmc::Leaf& l : leaves.leaves) {
      if (!l.black) continue;
      uint32_t lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
      eodm::morton::decode<D>(l.morton, lo);
      for (int a = 0; a < D; ++a) hi[a] = lo[a] + (1u << l.height);
      fill(lo, hi);
    }
    transform();
  }

  // The DM's collision test: the value of the voxel holding p against r.
  bool collides(const double* p, double r) const { return r >= at(p); }

  uint16_t at(const double* p) const {
    uint32_t c[3] = {0, 0, 0};
    for (int a = 0; a < D; ++a) c[a] = std::min(static_cast<uint32_t>(p[a]), n_ - 1);
    return v_[index(c[0], c[1], c[2])];
  }

  size_t bytes() const { return v_.size() * sizeof(uint16_t); }

 private:
  static constexpr uint16_t kFar = 0xFFFF;

  explicit DenseDistanceMap(int levels) : n_(1u << levels), v_(size_t(1) << (D * levels), kFar) {}

  void fill(const uint32_t* lo, const uint32_t* hi) {
    const uint32_t zlo = D == 3 ? lo[2] : 0, zhi = D == 3 ? hi[2] : 1;
    for (uint32_t z = zlo; z < zhi; ++z)
      for (uint32_t y = lo[1]; y < hi[1]; ++y)
        std::fill(v_.begin() + index(lo[0], y, z), v_.begin() + index(hi[0], y, z), uint16_t{0});
  }

  // L1 distance transform: separable, one forward and one backward pass per axis. Along y and z
  // a pass updates whole rows of x from the previous row, so the inner loop is contiguous.
  void transform() {
    for (size_t start = 0; start < v_.size(); start += n_) {  // along x: a chain within each row
      uint16_t* row = v_.data() + start;
      for (uint32_t i = 1; i < n_; ++i) row[i] = std::min(row[i], step(row[i - 1]));
      for (uint32_t i = n_ - 1; i-- > 0;) row[i] = std::min(row[i], step(row[i + 1]));
    }
    for (int a = 1; a < D; ++a) {
      const size_t stride = size_t(1) << (a * log2(n_)), block = stride * n_;
      for (size_t start = 0; start < v_.size(); start += block) {
        uint16_t* line = v_.data() + start;
        for (uint32_t i = 1; i < n_; ++i) relax(line + i * stride, line + (i - 1) * stride, stride);
        for (uint32_t i = n_ - 1; i-- > 0;) relax(line + i * stride, line + (i + 1) * stride, stride);
      }
    }
  }

  static uint16_t step(uint16_t v) { return static_cast<uint16_t>(v + (v != kFar)); }  // saturating + 1

  // to[j] = min(to[j], from[j] + 1).
  static void relax(uint16_t* to, const uint16_t* from, size_t count) {
    for (size_t j = 0; j < count; ++j) to[j] = std::min(to[j], step(from[j]));
  }

  static int log2(uint32_t v) { return 31 - __builtin_clz(v); }
  size_t index(uint32_t x, uint32_t y, uint32_t z) const { return (size_t(z) * n_ + y) * n_ + x; }

  uint32_t n_;
  std::vector<uint16_t> v_;
};

}  // namespace eodm::bench
