// The baseline every figure is measured against: the thesis' dense distance map (DM), one
// uint16 per voxel holding the L1 distance from that voxel to the nearest obstacle voxel, and
// a collision query that is one array lookup and one comparison. It is fast and large, and
// inexact between voxel centres (it answers for the voxel, not the point).
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "random_box_world.hpp"

namespace eodm::bench {

template <int D>
class DenseDistanceMap {
 public:
  DenseDistanceMap(int levels, const std::vector<VoxelBox>& boxes) : n_(1u << levels), v_(size_t(1) << (D * levels)) {
    const uint16_t far = 0xFFFF;
    std::fill(v_.begin(), v_.end(), far);
    for (const VoxelBox& b : boxes) {
      if constexpr (D == 2) {
        for (uint32_t y = b.lo[1]; y < b.hi[1]; ++y)
          for (uint32_t x = b.lo[0]; x < b.hi[0]; ++x) v_[index(x, y, 0)] = 0;
      } else {
        for (uint32_t z = b.lo[2]; z < b.hi[2]; ++z)
          for (uint32_t y = b.lo[1]; y < b.hi[1]; ++y)
            for (uint32_t x = b.lo[0]; x < b.hi[0]; ++x) v_[index(x, y, z)] = 0;
      }
    }
    // L1 distance transform: separable, one forward and one backward pass per axis.
    for (int a = 0; a < D; ++a) {
      const size_t stride = size_t(1) << (a * log2(n_));
      for (size_t start = 0; start < v_.size(); ++start) {
        if ((start / stride) % n_ != 0) continue;  // start of a line along axis a
        uint32_t carry = far;
        for (uint32_t i = 0; i < n_; ++i) {
          uint16_t& c = v_[start + i * stride];
          carry = std::min<uint32_t>(carry + 1, c);
          c = static_cast<uint16_t>(std::min<uint32_t>(carry, far));
        }
        carry = far;
        for (uint32_t i = n_; i-- > 0;) {
          uint16_t& c = v_[start + i * stride];
          carry = std::min<uint32_t>(carry + 1, c);
          c = static_cast<uint16_t>(std::min<uint32_t>(carry, far));
        }
      }
    }
  }

  // The DM's collision test: the value of the voxel holding p against r.
  bool collides(const double* p, double r) const {
    uint32_t c[3] = {0, 0, 0};
    for (int a = 0; a < D; ++a) c[a] = std::min(static_cast<uint32_t>(p[a]), n_ - 1);
    return r >= v_[index(c[0], c[1], c[2])];
  }

  uint16_t at(const double* p) const {
    uint32_t c[3] = {0, 0, 0};
    for (int a = 0; a < D; ++a) c[a] = std::min(static_cast<uint32_t>(p[a]), n_ - 1);
    return v_[index(c[0], c[1], c[2])];
  }

  size_t bytes() const { return v_.size() * sizeof(uint16_t); }

 private:
  static int log2(uint32_t v) { return 31 - __builtin_clz(v); }
  size_t index(uint32_t x, uint32_t y, uint32_t z) const {
    return (size_t(z) * n_ + y) * n_ + x;
  }
  uint32_t n_;
  std::vector<uint16_t> v_;
};

}  // namespace eodm::bench
