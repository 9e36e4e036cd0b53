// The Euclidean speed reference: a dense Euclidean distance transform at voxel centres, one float
// per voxel holding the distance from that voxel's centre to the nearest obstacle voxel's centre
// (0 inside), what a voxel-grid distance field (MoveIt's, voxblox's) stores. A sphere check is one
// lookup and one comparison. It is inexact between voxel centres: a point near a voxel's corner
// can be up to sqrt(3)/2 voxels nearer an obstacle than its voxel's centre, so it misses
// collisions; the peer benchmark counts them against the exact Euclidean oracle.
//
// The transform is the separable exact one of Felzenszwalb and Huttenlocher (lower envelope of
// parabolas along each axis in turn), O(voxels).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "random_box_world.hpp"

namespace eodm::bench {

template <int D>
class DenseEuclideanMap {
 public:
  DenseEuclideanMap(int levels, const std::vector<VoxelBox>& boxes)
      : n_(1u << levels), v_(size_t(1) << (D * levels), kFar) {
    for (const VoxelBox& b : boxes) {
      const uint32_t zlo = D == 3 ? b.lo[2] : 0, zhi = D == 3 ? b.hi[2] : 1;
      for (uint32_t z = zlo; z < zhi; ++z)
        for (uint32_t y = b.lo[1]; y < b.hi[1]; ++y)
          for (uint32_t x = b.lo[0]; x < b.hi[0]; ++x) v_[index(x, y, z)] = 0;
    }
    std::vector<double> line(n_), out(n_), z(n_ + 1);
    std::vector<uint32_t> at(n_);
    for (int a = 0; a < D; ++a) {
      const size_t stride = size_t(1) << (a * levels);
      for (size_t start = 0; start < v_.size(); ++start) {
        if ((start / stride) % n_ != 0) continue;  // one line per start on this axis
        for (uint32_t i = 0; i < n_; ++i) line[i] = v_[start + i * stride];
        envelope(line, out, at, z);
        for (uint32_t i = 0; i < n_; ++i) v_[start + i * stride] = static_cast<float>(out[i]);
      }
    }
    for (float& f : v_) f = std::sqrt(f);
  }

  // The voxel's value against r: contact counts, as in the runtime.
  bool collides(const double* p, double r) const { return r >= at(p); }

  float at(const double* p) const {
    uint32_t c[3] = {0, 0, 0};
    for (int a = 0; a < D; ++a) c[a] = std::min(static_cast<uint32_t>(p[a]), n_ - 1);
    return v_[index(c[0], c[1], c[2])];
  }

  size_t bytes() const { return v_.size() * sizeof(float); }

 private:
  // Squared; beyond any squared distance in a 2^16 world, and exact with p^2 added in double.
  static constexpr float kFar = 1e12f;

  // 1D squared distance transform of f into d (Felzenszwalb & Huttenlocher 2012, fig. 2): the
  // lower envelope of the parabolas (x - p)^2 + f[p], in double (kFar + p^2 stays exact).
  void envelope(const std::vector<double>& f, std::vector<double>& d, std::vector<uint32_t>& v,
                std::vector<double>& z) const {
    auto meet = [&](uint32_t q, uint32_t p) {
      return ((f[q] + double(q) * q) - (f[p] + double(p) * p)) / (2.0 * (double(q) - double(p)));
    };
    int k = 0;
    v[0] = 0;
    z[0] = -std::numeric_limits<double>::infinity();
    z[1] = std::numeric_limits<double>::infinity();
    for (uint32_t q = 1; q < n_; ++q) {
      double s = meet(q, v[k]);
      while (s <= z[k]) s = meet(q, v[--k]);  // z[0] = -inf ends it
      ++k;
      v[k] = q;
      z[k] = s;
      z[k + 1] = std::numeric_limits<double>::infinity();
    }
    k = 0;
    for (uint32_t q = 0; q < n_; ++q) {
      while (z[k + 1] < double(q)) ++k;
      const double dq = double(q) - double(v[k]);
      d[q] = dq * dq + f[v[k]];
    }
  }

  size_t index(uint32_t x, uint32_t y, uint32_t z) const { return (size_t(z) * n_ + y) * n_ + x; }

  uint32_t n_;
  std::vector<float> v_;
};

}  // namespace eodm::bench
