// Where the sampled points go: the PCD stream, the OctoMap tree, or both, each point to each.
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
    if (cloud_) cloud_->add(x, y, z);
    if (tree_) tree_->add(x, y, z);
  }

  uint64_t points() const { return points_; }

 private:
  PcdStream* cloud_;
  OctomapSink* tree_;
  uint64_t points_ = 0;
};

}  // namespace city
