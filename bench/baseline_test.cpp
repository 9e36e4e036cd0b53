// The thesis' baselines of bench/ against the brute-force oracle: the octree's
// depth-first search and Jung's ODM must agree with r >= dist(p) everywhere, contact included;
// the dense distance map must hold the exact voxel-to-voxel L1 transform (its answers for
// points are inexact by design: the benchmarks report that rate). Also the octree's obstacle
// surface, and the standard environments themselves.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "dense_distance_map.hpp"
#include "flat_octree.hpp"
#include "octree_distance_map.hpp"
#include "oracle.hpp"
#include "standard_environments.hpp"

namespace {

using eodm::bench::DenseDistanceMap;
using eodm::bench::FlatOctree;
using eodm::bench::OctreeDistanceMap;
using eodm::test::Oracle;

// Coordinates on a 1/1024 grid: every distance to an integer box is then computed exactly, so
// contact (r == dist) can be tested as such.
bool dyadic(const std::array<double, 3>& p, int d) {
  for (int a = 0; a < d; ++a)
    if (std::ldexp(p[a], 10) != std::floor(std::ldexp(p[a], 10))) return false;
  return true;
}

// Every probe at `count` points of every kind: just below and just above the oracle's distance,
// at contact where that is exact, and at radii of the benchmarks' range [1, 2].
template <int D, class Method>
int disagreements(const Method& m, const Oracle& oracle, const eodmc::LeafSet& leaves, int count, uint32_t seed,
                  const std::string& what) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> radius(1, 2);
  int failures = 0;
  for (const auto& p : eodm::test::queryPoints(leaves, count, rng)) {
    const double expect = oracle.distance(p.data());
    std::vector<std::pair<double, bool>> probes = {{expect * (1 - 1e-9) - 1e-9, false},
                                                   {expect * (1 + 1e-9) + 1e-9, true}};
    if (dyadic(p, D)) probes.push_back({expect, true});
    const double r = radius(rng);
    probes.push_back({r, r >= expect});
    for (const auto& [rr, hit] : probes) {
      if (std::isinf(rr) || rr < 0) continue;
      if (m.collides(p.data(), rr) != hit && ++failures <= 5)
        ADD_FAILURE() << what << ": collides(p, " << rr << ") at (" << p[0] << ", " << p[1] << ", " << p[2]
                      << ") should be " << hit << " (distance " << expect << ")";
    }
  }
  return failures;
}

Oracle oracleOfBoxes(int d, const std::vector<eodm::bench::VoxelBox>& boxes) {
  Oracle o;
  o.d = d;
  for (const auto& b : boxes) {
    eodm::test::OracleBox ob{};
    for (int a = 0; a < d; ++a) ob.lo[a] = b.lo[a], ob.hi[a] = b.hi[a];
    o.boxes.push_back(ob);
  }
  return o;
}

// A dense 0/1 voxel grid of a leaf set, for the brute-force checks below.
std::vector<uint8_t> voxels(const eodmc::LeafSet& leaves) {
  const int d = leaves.dimension;
  const uint32_t n = 1u << leaves.levels;
  std::vector<uint8_t> v(size_t(1) << (d * leaves.levels), 0);
  for (const eodmc::Leaf& l : leaves.leaves) {
    if (!l.black) continue;
    uint32_t b[3] = {0, 0, 0};
    if (d == 2) eodm::morton::decode<2>(l.morton, b);
    else eodm::morton::decode<3>(l.morton, b);
    const uint32_t s = 1u << l.height;
    for (uint32_t z = b[2]; z < (d == 3 ? b[2] + s : 1); ++z)
      for (uint32_t y = b[1]; y < b[1] + s; ++y)
        for (uint32_t x = b[0]; x < b[0] + s; ++x) v[(size_t(z) * n + y) * n + x] = 1;
  }
  return v;
}

template <int D>
void checkMap(const eodmc::NodeList& nodes, const Oracle& oracle, int count, uint32_t seed, const std::string& what) {
  const eodmc::LeafSet leaves = eodmc::buildOctree(nodes);
  const FlatOctree<D> octree(leaves);
  const OctreeDistanceMap<D> odm(leaves);
  EXPECT_EQ(disagreements<D>(octree, oracle, leaves, count, seed, what + " octree"), 0);
  EXPECT_EQ(disagreements<D>(odm, oracle, leaves, count, seed, what + " ODM"), 0);
}

template <int D>
void randomMaps(int maps, uint32_t seed) {
  std::mt19937 rng(seed);
  for (int i = 0; i < maps; ++i) {
    const int levels = std::uniform_int_distribution<int>(2, D == 2 ? 7 : 6)(rng);
    const int boxes = std::uniform_int_distribution<int>(0, 40)(rng);
    const int side = std::uniform_int_distribution<int>(1, 1 << levels)(rng);
    const eodmc::NodeList nodes = i % 4 == 3 ? eodm::test::randomNodes(D, levels, boxes, rng)
                                             : eodm::test::randomBoxes(D, levels, boxes, side, rng);
    checkMap<D>(nodes, eodm::test::oracleOf(nodes), 300, seed + i, "map " + std::to_string(i));
    if (::testing::Test::HasFailure()) return;
  }
}

TEST(Baselines, OctreeAndOdmAreExactOnRandomMaps2D) { randomMaps<2>(120, 11); }
TEST(Baselines, OctreeAndOdmAreExactOnRandomMaps3D) { randomMaps<3>(80, 12); }

TEST(Baselines, OctreeAndOdmAreExactOnChessboards) {
  for (int cell = 0; cell <= 2; ++cell) {
    const auto board2 = eodm::test::chessboard(2, 5, cell);
    checkMap<2>(board2, eodm::test::oracleOf(board2), 500, 20 + cell, "2D chessboard");
    const auto board3 = eodm::test::chessboard(3, 4, cell);
    checkMap<3>(board3, eodm::test::oracleOf(board3), 500, 30 + cell, "3D chessboard");
  }
}

TEST(Baselines, OctreeAndOdmAreExactOnTheStandardEnvironments) {
  for (const auto& env : eodm::bench::standardEnvironments(2))
    checkMap<2>(env.nodes(), oracleOfBoxes(2, env.boxes), 2000, 40, env.name);
  for (const auto& env : eodm::bench::standardEnvironments(3))
    checkMap<3>(env.nodes(), oracleOfBoxes(3, env.boxes), 1000, 41, env.name);
}

// The map with no obstacle and the map that is all obstacle.
TEST(Baselines, EmptyAndFullWorlds) {
  for (const bool full : {false, true}) {
    eodmc::NodeList nodes;
    nodes.dimension = 3;
    nodes.levels = 4;
    if (full) nodes.nodes.push_back({0, 0});
    const eodmc::LeafSet leaves = eodmc::buildOctree(nodes);
    const OctreeDistanceMap<3> odm(leaves);
    const double p[3] = {3.5, 16, 0};
    EXPECT_EQ(odm.collides(p, 1e6), full);
    EXPECT_EQ(odm.tree().collides(p, 1e6), full);
    EXPECT_EQ(odm.tree().obstacleSurface(), 0u);
  }
}

// The min NSI is the exact least distance over the node; the max NSI is at least the greatest.
template <int D>
void nsiBounds(const eodmc::NodeList& nodes) {
  const eodmc::LeafSet leaves = eodmc::buildOctree(nodes);
  const Oracle oracle = eodm::test::oracleOf(nodes);
  const OctreeDistanceMap<D> odm(leaves);
  uint32_t white = 0;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  // White ordinals follow the octree's depth-first order, which is Morton order.
  for (const eodmc::Leaf& l : leaves.leaves) {
    if (l.black) continue;
    uint32_t base[3] = {0, 0, 0};
    eodm::morton::decode<D>(l.morton, base);
    const double s = std::ldexp(1.0, l.height);
    double least = INFINITY;
    for (const auto& b : oracle.boxes) {
      double g = 0;
      for (int a = 0; a < D; ++a) g += std::max({0.0, b.lo[a] - (base[a] + s), base[a] - b.hi[a]});
      least = std::min(least, g);
    }
    const auto nsi = odm.nsi(white++);
    EXPECT_EQ(nsi.min, std::min(least, 65535.0));
    for (int i = 0; i < 50; ++i) {
      double p[3] = {0, 0, 0};
      for (int a = 0; a < D; ++a) p[a] = base[a] + s * u(rng);
      ASSERT_LE(oracle.distance(p), nsi.max) << "max NSI below the distance inside the node";
    }
  }
  EXPECT_EQ(white, leaves.whiteCount());
}

TEST(Baselines, NsiBounds) {
  std::mt19937 rng(3);
  for (int i = 0; i < 20; ++i) {
    nsiBounds<2>(eodm::test::randomBoxes(2, 6, 1 + i, 12, rng));
    nsiBounds<3>(eodm::test::randomBoxes(3, 5, 1 + i, 8, rng));
  }
}

// The dense map holds, per voxel, the least number of axis steps to an obstacle voxel.
template <int D>
void denseTransform(const eodmc::NodeList& nodes) {
  const eodmc::LeafSet leaves = eodmc::buildOctree(nodes);
  const DenseDistanceMap<D> dm(leaves);
  const uint32_t n = 1u << nodes.levels, nz = D == 3 ? n : 1;
  const std::vector<uint8_t> v = voxels(leaves);
  for (uint32_t z = 0; z < nz; ++z)
    for (uint32_t y = 0; y < n; ++y)
      for (uint32_t x = 0; x < n; ++x) {
        uint32_t best = 0xFFFF;
        for (uint32_t w = 0; w < nz; ++w)
          for (uint32_t j = 0; j < n; ++j)
            for (uint32_t i = 0; i < n; ++i)
              if (v[(size_t(w) * n + j) * n + i])
                best = std::min<uint32_t>(best, std::abs(int(i) - int(x)) + std::abs(int(j) - int(y)) +
                                                    std::abs(int(w) - int(z)));
        const double p[3] = {x + 0.5, y + 0.5, z + 0.5};
        ASSERT_EQ(dm.at(p), best) << "voxel " << x << " " << y << " " << z;
      }
}

TEST(Baselines, DenseDistanceMapIsTheVoxelTransform) {
  std::mt19937 rng(4);
  for (int i = 0; i < 6; ++i) {
    denseTransform<2>(eodm::test::randomBoxes(2, 5, i, 6, rng));
    denseTransform<3>(eodm::test::randomBoxes(3, 3, i, 3, rng));
  }
}

// The black/white boundary area, against a count of unit faces on the voxel grid.
template <int D>
void surface(const eodmc::NodeList& nodes) {
  const eodmc::LeafSet leaves = eodmc::buildOctree(nodes);
  const uint32_t n = 1u << nodes.levels, nz = D == 3 ? n : 1;
  const std::vector<uint8_t> v = voxels(leaves);
  const auto at = [&](uint32_t x, uint32_t y, uint32_t z) { return v[(size_t(z) * n + y) * n + x]; };
  uint64_t faces = 0;
  for (uint32_t z = 0; z < nz; ++z)
    for (uint32_t y = 0; y < n; ++y)
      for (uint32_t x = 0; x < n; ++x) {
        if (x + 1 < n) faces += at(x, y, z) != at(x + 1, y, z);
        if (y + 1 < n) faces += at(x, y, z) != at(x, y + 1, z);
        if (D == 3 && z + 1 < n) faces += at(x, y, z) != at(x, y, z + 1);
      }
  EXPECT_EQ(FlatOctree<D>(leaves).obstacleSurface(), faces);
}

TEST(Baselines, ObstacleSurface) {
  std::mt19937 rng(6);
  for (int i = 0; i < 20; ++i) {
    surface<2>(eodm::test::randomBoxes(2, 6, i, 20, rng));
    surface<3>(eodm::test::randomBoxes(3, 5, i, 12, rng));
    surface<3>(eodm::test::randomNodes(3, 5, i, rng));
  }
  surface<3>(eodm::test::chessboard(3, 4, 1));
}

// The generator is part of the experiment's definition: fixed counts, inside the world, and
// the same boxes on every run.
TEST(StandardEnvironments, AreWhatTheDocsSay) {
  for (int d : {2, 3}) {
    const auto envs = eodm::bench::standardEnvironments(d);
    ASSERT_EQ(envs.size(), 5u);
    for (const auto& e : envs) {
      EXPECT_EQ(e.levels, 8) << e.name;
      for (const auto& b : e.boxes)
        for (int a = 0; a < d; ++a) ASSERT_TRUE(b.lo[a] < b.hi[a] && b.hi[a] <= 256u) << e.name;
    }
    EXPECT_EQ(envs[0].boxes.size(), 1u);
    EXPECT_EQ(envs[4].boxes.size(), d == 2 ? 512u : 16384u);
  }
  const auto a = eodm::bench::standardEnvironments(3), b = eodm::bench::standardEnvironments(3);
  for (size_t i = 0; i < a.size(); ++i)
    for (size_t k = 0; k < a[i].boxes.size(); ++k)
      for (int c = 0; c < 3; ++c) ASSERT_EQ(a[i].boxes[k].lo[c], b[i].boxes[k].lo[c]);
  // The draws use only mt19937's output, whose sequence the standard fixes: these boxes are
  // the same on every platform (std::uniform_int_distribution's are not).
  const auto& first = a[1].boxes[0];
  EXPECT_EQ(std::vector<uint32_t>(first.lo, first.lo + 3), (std::vector<uint32_t>{39, 216, 199}));
  EXPECT_EQ(std::vector<uint32_t>(first.hi, first.hi + 3), (std::vector<uint32_t>{80, 241, 245}));
  const auto series = eodm::bench::scaleSeries();
  ASSERT_EQ(series.size(), 11u);
  const auto& last = series.back().boxes.back();
  EXPECT_EQ(std::vector<uint32_t>(last.lo, last.lo + 3), (std::vector<uint32_t>{32295, 32623, 32256}));
  for (const auto& e : series)
    for (const auto& box : e.boxes)
      for (int c = 0; c < 3; ++c) ASSERT_LE(box.hi[c], 1u << e.levels) << e.name;
}

}  // namespace
