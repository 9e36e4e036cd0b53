// Benchmark worlds made of axis-aligned boxes in a 2^n world: the boxes (for the baselines and
// the oracle) and the octree nodes that tile them (for eodmc). randomBoxWorld is the query
// benchmark's world, deterministic in the seed; bench/standard_environments.hpp builds the
// thesis' worlds from the same pieces.
#pragma once

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

#include "box_nodes.hpp"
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

// The node list of a world of boxes: every box as the largest octree nodes inside it.
inline eodmc::NodeList nodesOfBoxes(int d, int levels, const std::vector<VoxelBox>& boxes) {
  eodmc::NodeList nodes;
  nodes.dimension = d;
  nodes.levels = levels;
  for (const VoxelBox& b : boxes) eodmc::appendBoxNodes(nodes, b.lo, b.hi);
  return nodes;
}

// `count` boxes with sides uniform in [minSide, maxSide], each coordinate multiplied by `scale`
// (scale 16 gives the same octree four levels deeper).
inline BoxWorld randomBoxWorld(int d, int levels, int count, uint32_t minSide, uint32_t maxSide, uint32_t seed,
                               uint32_t scale = 1) {
  BoxWorld w;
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
  }
  w.nodes = nodesOfBoxes(d, levels, w.boxes);
  return w;
}

}  // namespace eodm::bench
