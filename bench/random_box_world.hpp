// The benchmark worlds of issue #2: random axis-aligned boxes in a 2^n world, deterministic in
// the seed. Returns both the node list (for eodmc) and the boxes (for the baselines).
#pragma once

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

#include "eodmc/box_nodes.hpp"
#include "eodmc/node_list.hpp"

namespace eodm::bench {

struct VoxelBox {
  uint32_t lo[3];
  uint32_t hi[3];  // exclusive
};

struct BoxWorld {
  eodmc::NodeList nodes;
  std::vector<VoxelBox> boxes;
};

// `count` boxes with sides uniform in [minSide, maxSide], each coordinate multiplied by `scale`
// (scale 16 gives the same octree four levels deeper).
inline BoxWorld randomBoxWorld(int d, int levels, int count, uint32_t minSide, uint32_t maxSide, uint32_t seed,
                               uint32_t scale = 1) {
  BoxWorld w;
  w.nodes.dimension = d;
  w.nodes.levels = levels;
  std::mt19937 rng(seed);
  const uint32_t n = (1u << levels) / scale;
  std::uniform_int_distribution<uint32_t> side(minSide, maxSide);
  for (int i = 0; i < count; ++i) {
    VoxelBox b{{0, 0, 0}, {1, 1, 1}};
    for (int a = 0; a < d; ++a) {
      const uint32_t s = std::min(side(rng), n);
      b.lo[a] = std::uniform_int_distribution<uint32_t>(0, n - s)(rng) * scale;
      b.hi[a] = b.lo[a] + s * scale;
    }
    w.boxes.push_back(b);
    eodmc::appendBoxNodes(w.nodes, b.lo, b.hi);
  }
  return w;
}

}  // namespace eodm::bench
