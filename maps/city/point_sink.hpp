// Where the sampled points go: the PCD stream, the OctoMap tree, or both, each point to each.
// A point is rounded to float here, once, and both get those floats: the tree bins exactly the
// point the cloud stores. (A first version rounded a second time inside the tree's code; its
// tree missed 21 of the 60 m city's 2.2 million voxels at 0.1 m. One rounding leaves no room for
// the two to differ.)
#pragma once

#include <cstdint>

#include "octomap_sink.hpp"
#include "pcd_stream.hpp"

namespace city {

class PointSink {
 public:
  PointSink(PcdStream* cloud, OctomapSink* tree) : cloud_(cloud), tree_(tree) {}

  void add(double x, double y, double z) {
    ++points_;
    const float fx = static_cast<float>(x), fy = static_cast<float>(y), fz = static_cast<float>(z);
    if (cloud_) cloud_->add(fx, fy, fz);
    if (tree_) tree_->add(fx, fy, fz);
  }

  uint64_t points() const { return points_; }

 private:
  PcdStream* cloud_;
  OctomapSink* tree_;
  uint64_t points_ = 0;
};

}  // namespace city
