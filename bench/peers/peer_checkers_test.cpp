// The peer adapters against brute force on small random box worlds: the OcTree holds exactly
// the boxes' voxels (pruned, in both free-space modes, and after a .bt round trip); OctoMap's
// sphere test and FCL's collide agree with the Euclidean oracle on every query; FCL's distance
// is the oracle's; DynamicEDT3D's distance is the exact distance between voxel centres (so its
// collision answers are inexact by construction, within the bounds its header states).
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "dense_euclidean_map.hpp"
#include "peer_checkers.hpp"

namespace eodm::bench {
namespace {

constexpr int kLevels = 6;  // 64^3: every voxel can be checked

BoxWorld smallWorld(uint32_t seed) { return randomBoxWorld(3, kLevels, 40, 1, 12, seed); }

bool inBox(const VoxelBox& b, const uint32_t* v) {
  for (int a = 0; a < 3; ++a)
    if (v[a] < b.lo[a] || v[a] >= b.hi[a]) return false;
  return true;
}

bool voxelOccupied(const std::vector<VoxelBox>& boxes, const uint32_t* v) {
  return std::any_of(boxes.begin(), boxes.end(), [&](const VoxelBox& b) { return inBox(b, v); });
}

// Whether every voxel of the world reads as the boxes say (unknown = free), and no node of the
// tree has eight equal leaf children (the tree is pruned).
void expectHoldsBoxes(const octomap::OcTree& tree, const std::vector<VoxelBox>& boxes, bool freeKnown) {
  const uint32_t n = 1u << kLevels;
  size_t wrong = 0, unknownFree = 0;
  for (uint32_t z = 0; z < n; ++z)
    for (uint32_t y = 0; y < n; ++y)
      for (uint32_t x = 0; x < n; ++x) {
        const uint32_t v[3] = {x, y, z};
        const octomap::OcTreeNode* node = tree.search(x + 0.5, y + 0.5, z + 0.5);
        const bool occupied = node && tree.isNodeOccupied(node);
        wrong += occupied != voxelOccupied(boxes, v);
        unknownFree += node == nullptr;
      }
  EXPECT_EQ(wrong, 0u);
  if (freeKnown) EXPECT_EQ(unknownFree, 0u);
  else EXPECT_GT(unknownFree, 0u);

  size_t collapsible = 0;
  for (auto it = tree.begin_tree(), end = tree.end_tree(); it != end; ++it)
    if (tree.nodeHasChildren(&*it) && tree.isNodeCollapsible(&*it)) ++collapsible;
  EXPECT_EQ(collapsible, 0u);
}

TEST(BoxWorldOcTree, HoldsExactlyTheBoxesPruned) {
  for (uint32_t seed : {1u, 2u, 3u}) {
    SCOPED_TRACE(seed);
    const BoxWorld w = smallWorld(seed);
    expectHoldsBoxes(*buildBoxWorldOcTree(kLevels, w.boxes), w.boxes, true);
    expectHoldsBoxes(*buildBoxWorldOcTree(kLevels, w.boxes, FreeSpace::Unknown), w.boxes, false);
  }
}

TEST(BoxWorldOcTree, EdgeCases) {
  // No boxes: one free leaf for the world, or no tree at all.
  const auto empty = buildBoxWorldOcTree(kLevels, {});
  expectHoldsBoxes(*empty, {}, true);
  EXPECT_EQ(buildBoxWorldOcTree(kLevels, {}, FreeSpace::Unknown)->size(), 0u);
  // One box filling the world: one occupied leaf.
  const std::vector<VoxelBox> full = {{{0, 0, 0}, {64, 64, 64}}};
  const auto filled = buildBoxWorldOcTree(kLevels, full);
  expectHoldsBoxes(*filled, full, true);
  EXPECT_EQ(filled->getNumLeafNodes(), 1u);
  // Two boxes that together cover a cube merge into one leaf.
  const std::vector<VoxelBox> halves = {{{0, 0, 0}, {32, 64, 64}}, {{32, 0, 0}, {64, 64, 64}}};
  EXPECT_EQ(buildBoxWorldOcTree(kLevels, halves)->getNumLeafNodes(), 1u);
}

TEST(OctomapSphereChecker, BinaryRoundTripKeepsTheMap) {
  const BoxWorld w = smallWorld(4);
  const OctomapSphereChecker checker(buildBoxWorldOcTree(kLevels, w.boxes));
  const std::string path = ::testing::TempDir() + "eodm_peer_world.bt";
  ASSERT_TRUE(checker.writeBinary(path));
  octomap::OcTree read(1.0);
  ASSERT_TRUE(read.readBinary(path));
  std::remove(path.c_str());
  EXPECT_EQ(read.size(), checker.tree()->size());
  expectHoldsBoxes(read, w.boxes, true);
}

// Uniform points and points close to the obstacles (where discretisation shows), r in [0.5, 3].
std::vector<SphereQuery> sample(const EuclideanBoxOracle& oracle, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1u << kLevels), radius(0.5, 3);
  std::vector<SphereQuery> qs;
  size_t nearCount = 0;
  while (qs.size() < 40000) {
    SphereQuery q{{u(rng), u(rng), u(rng)}, radius(rng)};
    const double d2 = oracle.squaredDistance(q.p);
    const bool nearSurface = d2 > 0 && d2 < 9;
    if (qs.size() < 20000 || (nearSurface && nearCount++ < 20000)) qs.push_back(q);
  }
  return qs;
}

TEST(OctomapSphereChecker, MatchesTheEuclideanOracle) {
  const BoxWorld w = smallWorld(5);
  const EuclideanBoxOracle oracle(w.boxes);
  const OctomapSphereChecker checker(buildBoxWorldOcTree(kLevels, w.boxes));
  size_t sphereWrong = 0, pointWrong = 0;
  for (const SphereQuery& q : sample(oracle, 6)) {
    sphereWrong += checker.collides(q.p, q.r) != oracle.collides(q.p, q.r);
    pointWrong += checker.occupied(q.p) != (oracle.squaredDistance(q.p) == 0);
  }
  EXPECT_EQ(sphereWrong, 0u);
  EXPECT_EQ(pointWrong, 0u);
}

TEST(OctomapSphereChecker, ContactIsCollision) {
  const std::vector<VoxelBox> one = {{{10, 10, 10}, {20, 20, 20}}};
  const OctomapSphereChecker checker(buildBoxWorldOcTree(kLevels, one));
  // Distances with exact squares: 2 to a face, 3 = sqrt(2^2 + 2^2 + 1^2) to an edge's end.
  const double face[3] = {22, 15, 15}, corner[3] = {22, 22, 21}, inside[3] = {12.5, 19.99, 10};
  EXPECT_TRUE(checker.collides(face, 2.0));
  EXPECT_FALSE(checker.collides(face, 1.999));
  EXPECT_TRUE(checker.collides(corner, 3.0));
  EXPECT_FALSE(checker.collides(corner, 2.999));
  EXPECT_TRUE(checker.collides(inside, 0.0));
  EXPECT_TRUE(checker.occupied(inside));
}

#ifdef EODM_HAVE_FCL
TEST(FclSphereChecker, MatchesTheEuclideanOracle) {
  const BoxWorld w = smallWorld(7);
  const EuclideanBoxOracle oracle(w.boxes);
  const FclSphereChecker checker(buildBoxWorldOcTree(kLevels, w.boxes));
  size_t collideWrong = 0, distanceWrong = 0;
  double worst = 0;
  const std::vector<SphereQuery> qs = sample(oracle, 8);
  for (size_t i = 0; i < qs.size(); ++i) {
    const SphereQuery& q = qs[i];
    const bool truth = oracle.collides(q.p, q.r);
    collideWrong += checker.collides(q.p, q.r) != truth;
    if (i % 10) continue;  // distance() costs 100 times collide(): every tenth query
    const double c = checker.clearance(q.p, q.r);
    distanceWrong += (c <= 0) != truth;
    if (!truth) worst = std::max(worst, std::fabs(c + q.r - oracle.distance(q.p)));
  }
  EXPECT_EQ(collideWrong, 0u);
  EXPECT_EQ(distanceWrong, 0u);
  EXPECT_LT(worst, 1e-9);
}
#endif

// Brute force over voxel centres: the distance from the centre of p's voxel to the nearest centre
// of a voxel in a box (a box's nearest centre to a centre c is c clamped to its centre range).
// p's voxel as the library finds it, from p rounded to float.
double centreDistance(const std::vector<VoxelBox>& boxes, const double* p) {
  double best = std::numeric_limits<double>::infinity();
  for (const VoxelBox& b : boxes) {
    double s = 0;
    for (int a = 0; a < 3; ++a) {
      const double c = std::floor(static_cast<float>(p[a])) + 0.5;
      const double d = c - std::clamp(c, b.lo[a] + 0.5, b.hi[a] - 0.5);
      s += d * d;
    }
    best = std::min(best, s);
  }
  return std::sqrt(best);
}

// The dense Euclidean transform of the benchmarks: every voxel holds the exact distance between
// its centre and the nearest obstacle voxel's centre.
TEST(DenseEuclideanMap, IsTheVoxelCentreDistance) {
  for (const uint32_t seed : {3u, 4u}) {
    const BoxWorld w = smallWorld(seed);
    const DenseEuclideanMap<3> dense(kLevels, w.boxes);
    const uint32_t n = 1u << kLevels;
    size_t wrong = 0;
    for (uint32_t z = 0; z < n; ++z)
      for (uint32_t y = 0; y < n; ++y)
        for (uint32_t x = 0; x < n; ++x) {
          const double p[3] = {x + 0.25, y + 0.5, z + 0.75};
          wrong += std::fabs(dense.at(p) - centreDistance(w.boxes, p)) > 1e-5;
        }
    EXPECT_EQ(wrong, 0u) << "seed " << seed;
  }
}

#ifdef EODM_HAVE_DYNAMICEDT3D
TEST(DynamicEdtChecker, IsTheVoxelCentreDistance) {
  const BoxWorld w = smallWorld(9);
  const EuclideanBoxOracle oracle(w.boxes);
  const DynamicEdtChecker checker(buildBoxWorldOcTree(kLevels, w.boxes), kLevels);
  const double clamp = checker.clampDistance();
  EXPECT_EQ(clamp, 4.0);
  size_t wrong = 0, outsideBounds = 0;
  for (const SphereQuery& q : sample(oracle, 10)) {
    const double edt = checker.distance(q.p), exact = centreDistance(w.boxes, q.p), d = oracle.distance(q.p);
    wrong += std::fabs(edt - std::min(exact, clamp)) > 1e-5;
    if (edt < clamp) outsideBounds += !(edt - std::sqrt(3.0) - 1e-5 <= d && d <= edt + std::sqrt(3.0) / 2 + 1e-5);
  }
  EXPECT_EQ(wrong, 0u);
  EXPECT_EQ(outsideBounds, 0u);
}
#endif

}  // namespace
}  // namespace eodm::bench
