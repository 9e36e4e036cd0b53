// The peers' standard of correct: brute force over every box, in the Euclidean metric the peers
// use (EODM's L1 oracle is tests/support/oracle.hpp):
//   dist(p)^2 = min over boxes of sum_a max(0, lo_a - p_a, p_a - hi_a)^2
// Boxes are closed, so contact counts as collision: collides(p, r) is dist(p)^2 <= r^2,
// compared squared so that no square root rounds a contact away.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "random_box_world.hpp"

namespace eodm::bench {

class EuclideanBoxOracle {
 public:
  explicit EuclideanBoxOracle(std::vector<VoxelBox> boxes) : boxes_(std::move(boxes)) {}

  double squaredDistance(const double* p) const {
    double best = std::numeric_limits<double>::infinity();
    for (const VoxelBox& b : boxes_) {
      double s = 0;
      for (int a = 0; a < 3; ++a) {
        const double d = std::max({0.0, b.lo[a] - p[a], p[a] - b.hi[a]});
        s += d * d;
      }
      best = std::min(best, s);
    }
    return best;
  }

  double distance(const double* p) const { return std::sqrt(squaredDistance(p)); }
  bool collides(const double* p, double r) const { return squaredDistance(p) <= r * r; }

 private:
  std::vector<VoxelBox> boxes_;
};

}  // namespace eodm::bench
