// The standard of correct: brute force over every black box.
//   dist(p) = min over black boxes of sum_a max(0, lo_a - p_a, p_a - hi_a)
// Test maps are made here from random boxes, chessboards and the like, in voxel units.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "eodm/morton.hpp"
#include "box_nodes.hpp"
#include "eodmc/node_list.hpp"
#include "octree.hpp"

namespace eodm::test {

struct OracleBox {
  double lo[3];
  double hi[3];
};

inline double l1ToBox(const double* p, const OracleBox& b, int d) {
  double s = 0;
  for (int a = 0; a < d; ++a) s += std::max({0.0, b.lo[a] - p[a], p[a] - b.hi[a]});
  return s;
}

inline double euclideanToBox(const double* p, const OracleBox& b, int d) {
  double s = 0;
  for (int a = 0; a < d; ++a) {
    const double gap = std::max({0.0, b.lo[a] - p[a], p[a] - b.hi[a]});
    s += gap * gap;
  }
  return std::sqrt(s);
}

struct Oracle {
  int d = 0;
  std::vector<OracleBox> boxes;

  double distance(const double* p) const {
    double best = std::numeric_limits<double>::infinity();
    for (const OracleBox& b : boxes) best = std::min(best, l1ToBox(p, b, d));
    return best;
  }

  double euclidean(const double* p) const {
    double best = std::numeric_limits<double>::infinity();
    for (const OracleBox& b : boxes) best = std::min(best, euclideanToBox(p, b, d));
    return best;
  }
};

// The oracle of a node list: every input node as a box (their union is the obstacle set).
inline Oracle oracleOf(const eodmc::NodeList& list) {
  Oracle o;
  o.d = list.dimension;
  for (const eodmc::BlackNode& n : list.nodes) {
    uint32_t base[3] = {0, 0, 0};
    if (list.dimension == 2) eodm::morton::decode<2>(n.morton, base);
    else eodm::morton::decode<3>(n.morton, base);
    const double size = std::ldexp(1.0, list.levels - n.depth);
    OracleBox b{};
    for (int a = 0; a < list.dimension; ++a) b.lo[a] = base[a], b.hi[a] = base[a] + size;
    o.boxes.push_back(b);
  }
  return o;
}

inline void addBox(eodmc::NodeList& list, const uint32_t* lo, const uint32_t* hi) {
  eodmc::appendBoxNodes(list, lo, hi);
}

inline eodmc::NodeList randomBoxes(int d, int levels, int count, int maxSide, std::mt19937& rng) {
  eodmc::NodeList list;
  list.dimension = d;
  list.levels = levels;
  const uint32_t n = 1u << levels;
  std::uniform_int_distribution<uint32_t> side(1, std::max(1, std::min<int>(maxSide, n)));
  for (int i = 0; i < count; ++i) {
    uint32_t lo[3], hi[3];
    for (int a = 0; a < d; ++a) {
      const uint32_t s = std::min(side(rng), n);
      lo[a] = std::uniform_int_distribution<uint32_t>(0, n - s)(rng);
      hi[a] = lo[a] + s;
    }
    addBox(list, lo, hi);
  }
  return list;
}

// Random nodes straight from the tree: overlapping, of every depth.
inline eodmc::NodeList randomNodes(int d, int levels, int count, std::mt19937& rng) {
  eodmc::NodeList list;
  list.dimension = d;
  list.levels = levels;
  for (int i = 0; i < count; ++i) {
    const int depth = std::uniform_int_distribution<int>(std::max(0, levels - 3), levels)(rng);
    const uint64_t cells = uint64_t{1} << (d * depth);
    const uint64_t idx = std::uniform_int_distribution<uint64_t>(0, cells - 1)(rng);
    list.nodes.push_back({idx << (d * (levels - depth)), depth});
  }
  return list;
}

inline eodmc::NodeList chessboard(int d, int levels, int cellHeight) {
  eodmc::NodeList list;
  list.dimension = d;
  list.levels = levels;
  const int depth = levels - cellHeight;
  const uint32_t cells = 1u << depth;
  const uint64_t total = uint64_t{1} << (d * depth);
  for (uint64_t i = 0; i < total; ++i) {
    uint32_t c[3] = {0, 0, 0};
    if (d == 2) eodm::morton::decode<2>(i, c);
    else eodm::morton::decode<3>(i, c);
    int parity = 0;
    for (int a = 0; a < d; ++a) parity += c[a];
    if (parity % 2 == 0) list.nodes.push_back({i << (d * cellHeight), depth});
  }
  (void)cells;
  return list;
}

// Query points of every kind: uniform, on grid lines, half-grid, leaf corners/edges/faces, the
// world boundary.
inline std::vector<std::array<double, 3>> queryPoints(const eodmc::LeafSet& leaves, int count, std::mt19937& rng) {
  const int d = leaves.dimension;
  const double n = std::ldexp(1.0, leaves.levels);
  std::vector<std::array<double, 3>> pts;
  std::uniform_real_distribution<double> u(0.0, n);
  std::uniform_int_distribution<int> kind(0, 5);
  std::uniform_int_distribution<size_t> pick(0, leaves.leaves.size() - 1);
  for (int i = 0; i < count; ++i) {
    std::array<double, 3> p{0, 0, 0};
    const int k = kind(rng);
    for (int a = 0; a < d; ++a) p[a] = u(rng);
    if (k == 1) {  // grid lines
      for (int a = 0; a < d; ++a)
        if (rng() % 2) p[a] = std::floor(p[a]);
    } else if (k == 2) {  // half-grid
      for (int a = 0; a < d; ++a) p[a] = std::floor(p[a]) + 0.5 * (rng() % 2);
    } else if (k == 3 || k == 4) {  // on a leaf: corner, edge, face or centre
      const eodmc::Leaf& l = leaves.leaves[pick(rng)];
      uint32_t base[3] = {0, 0, 0};
      if (d == 2) eodm::morton::decode<2>(l.morton, base);
      else eodm::morton::decode<3>(l.morton, base);
      const double s = std::ldexp(1.0, l.height);
      for (int a = 0; a < d; ++a) {
        const int choice = rng() % 4;
        p[a] = base[a] + (choice == 0 ? 0.0 : choice == 1 ? s : choice == 2 ? s / 2 : s * (rng() % 1000) / 1000.0);
      }
    } else if (k == 5) {  // world boundary
      const int a = rng() % d;
      p[a] = (rng() % 2) ? n : 0.0;
    }
    pts.push_back(p);
  }
  return pts;
}

}  // namespace eodm::test
