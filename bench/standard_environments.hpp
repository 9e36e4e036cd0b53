// The standard environments of the thesis' experiments (chapter 4), rebuilt: five
// 256^2 and five 256^3 worlds in the spirit of the thesis' five (one large obstacle; a few; many;
// cluttered; a chessboard, its environment 5), and the 3D scale series for the memory- and
// time-against-size curves. Every world is a list of boxes drawn from a fixed seed; the draws
// use only std::mt19937's output (its sequence is fixed by the C++ standard, unlike
// std::uniform_int_distribution's), so every platform generates the same worlds.
// bench/eodm_environments writes them as .lin files; docs/benchmarks.md describes them.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "random_box_world.hpp"

namespace eodm::bench {

struct Environment {
  std::string name;         // "3d-4-cluttered", "3d-density-512", ...
  std::string description;  // one line, for the tables
  int dimension = 0;
  int levels = 0;           // 2^levels voxels per axis
  std::vector<VoxelBox> boxes;

  eodmc::NodeList nodes() const { return nodesOfBoxes(dimension, levels, boxes); }
};

namespace environment_detail {

// Uniform in [lo, hi] from one 32-bit draw (multiply-shift): portable, unlike the standard
// distributions.
inline uint32_t draw(std::mt19937& rng, uint32_t lo, uint32_t hi) {
  return lo + static_cast<uint32_t>((uint64_t{rng()} * (uint64_t{hi} - lo + 1)) >> 32);
}

// Uniform in [0, 1) from two 32-bit draws (53 bits), equally portable: for query points.
inline double uniform01(std::mt19937& rng) {
  const uint64_t hi = rng() >> 5, lo = rng() >> 6;  // 27 + 26 bits
  return static_cast<double>((hi << 26) | lo) * 0x1p-53;
}

// `count` boxes with every side uniform in [minSide, maxSide], placed uniformly inside
// [0, extent)^d and then shifted by `offset` along every axis.
inline std::vector<VoxelBox> randomBoxes(int d, uint32_t extent, int count, uint32_t minSide, uint32_t maxSide,
                                         uint32_t seed, uint32_t offset = 0) {
  std::mt19937 rng(seed);
  std::vector<VoxelBox> boxes;
  for (int i = 0; i < count; ++i) {
    VoxelBox b{{0, 0, 0}, {1, 1, 1}};
    for (int a = 0; a < d; ++a) {
      const uint32_t s = draw(rng, minSide, maxSide);
      b.lo[a] = offset + draw(rng, 0, extent - s);
      b.hi[a] = b.lo[a] + s;
    }
    boxes.push_back(b);
  }
  return boxes;
}

// A chessboard of cells of `cell` voxels: the cells whose coordinates sum to an even number.
inline std::vector<VoxelBox> chessboard(int d, uint32_t extent, uint32_t cell) {
  std::vector<VoxelBox> boxes;
  const uint32_t cells = extent / cell;
  const uint32_t zCells = d == 3 ? cells : 1;
  for (uint32_t z = 0; z < zCells; ++z)
    for (uint32_t y = 0; y < cells; ++y)
      for (uint32_t x = 0; x < cells; ++x) {
        if ((x + y + z) % 2) continue;
        const uint32_t c[3] = {x, y, z};
        VoxelBox b{{0, 0, 0}, {1, 1, 1}};
        for (int a = 0; a < d; ++a) b.lo[a] = c[a] * cell, b.hi[a] = b.lo[a] + cell;
        boxes.push_back(b);
      }
  return boxes;
}

inline Environment make(std::string name, std::string description, int d, int levels, std::vector<VoxelBox> boxes) {
  Environment e;
  e.name = std::move(name);
  e.description = std::move(description);
  e.dimension = d;
  e.levels = levels;
  e.boxes = std::move(boxes);
  return e;
}

}  // namespace environment_detail

// The five 256^d worlds of thesis Tables 4.1-4.4, numbered as the thesis numbers its
// environments (5 is the chessboard). The single obstacle is deliberately off the octree grid
// (every face at a coordinate that is not a multiple of 64), as any real obstacle is.
inline std::vector<Environment> standardEnvironments(int d) {
  namespace ed = environment_detail;
  const std::string p = d == 2 ? "2d-" : "3d-";
  const uint32_t n = 256;
  VoxelBox one{{70, 60, 50}, {186, 180, 170}};
  if (d == 2) one.lo[2] = 0, one.hi[2] = 1;
  const bool flat = d == 2;
  return {
      ed::make(p + "1-one", "one large box, off the octree grid", d, 8, {one}),
      ed::make(p + "2-few", flat ? "6 boxes, sides 24-64 (seed 2)" : "8 boxes, sides 24-64 (seed 2)", d, 8,
               ed::randomBoxes(d, n, flat ? 6 : 8, 24, 64, 2)),
      ed::make(p + "3-many", flat ? "48 boxes, sides 8-32 (seed 3)" : "128 boxes, sides 8-32 (seed 3)", d, 8,
               ed::randomBoxes(d, n, flat ? 48 : 128, 8, 32, 3)),
      ed::make(p + "4-cluttered", flat ? "600 boxes, sides 1-8 (seed 4)" : "4000 boxes, sides 1-8 (seed 4)", d, 8,
               ed::randomBoxes(d, n, flat ? 600 : 4000, 1, 8, 4)),
      ed::make(p + "5-chessboard", flat ? "chessboard of 32 x 32 cells of 8 voxels" : "chessboard of 32^3 cells of 8 voxels",
               d, 8, ed::chessboard(d, n, 8)),
  };
}

// The 3D scale series. "density": worlds of 64^3 to 1024^3 voxels at constant obstacle density
// (one box of sides 2-8 per 32^3 voxels, seed 6), so the obstacle surface grows with the
// volume. "fixed": the boxes of 3d-density-1024 at the centre of worlds of 2048^3 to 65536^3
// (3d-density-1024 is the series' first point), so only the empty space grows.
inline std::vector<Environment> scaleSeries() {
  namespace ed = environment_detail;
  std::vector<Environment> series;
  for (int levels = 6; levels <= 10; ++levels) {
    const uint32_t n = 1u << levels;
    const int count = 1 << (3 * (levels - 5));
    series.push_back(ed::make("3d-density-" + std::to_string(n),
                              std::to_string(count) + " boxes, sides 2-8 (seed 6)", 3, levels,
                              ed::randomBoxes(3, n, count, 2, 8, 6)));
  }
  for (int levels = 11; levels <= 16; ++levels) {
    const uint32_t n = 1u << levels;
    series.push_back(ed::make("3d-fixed-" + std::to_string(n),
                              "the 32768 boxes of 3d-density-1024, centred", 3, levels,
                              ed::randomBoxes(3, 1024, 32768, 2, 8, 6, n / 2 - 512)));
  }
  return series;
}

}  // namespace eodm::bench
