// buildOctree against brute force on small worlds: the leaves are the canonical tree of the
// union of the input nodes. The rasters here index voxels by coordinates, not Morton codes, so
// they check the code-range construction rather than repeat it.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "eodm/morton.hpp"
#include "eodmc/node_list.hpp"
#include "octree.hpp"
#include "oracle.hpp"

namespace {

using eodmc::LeafSet;
using eodmc::NodeList;

struct Cube {
  uint32_t base[3] = {0, 0, 0};
  uint32_t size = 0;
};

Cube cubeOf(int d, uint64_t morton, int height) {
  Cube c;
  if (d == 2) eodm::morton::decode<2>(morton, c.base);
  else eodm::morton::decode<3>(morton, c.base);
  c.size = 1u << height;
  return c;
}

// One byte per voxel, x fastest.
class Raster {
 public:
  Raster(int d, int levels) : d_(d), n_(1u << levels), cells_(size_t{1} << (d * levels), 0) {}

  uint8_t& at(uint32_t x, uint32_t y, uint32_t z) { return cells_[x + n_ * (y + size_t{n_} * z)]; }

  template <class F>
  void forEach(const Cube& c, F&& f) {
    const uint32_t zs = d_ == 3 ? c.size : 1;
    for (uint32_t z = 0; z < zs; ++z)
      for (uint32_t y = 0; y < c.size; ++y)
        for (uint32_t x = 0; x < c.size; ++x) f(at(c.base[0] + x, c.base[1] + y, c.base[2] + z));
  }

  const std::vector<uint8_t>& cells() const { return cells_; }

 private:
  int d_;
  uint32_t n_;
  std::vector<uint8_t> cells_;
};

Raster rasterOf(const NodeList& list) {
  Raster r(list.dimension, list.levels);
  for (const eodmc::BlackNode& node : list.nodes)
    r.forEach(cubeOf(list.dimension, node.morton, list.levels - node.depth), [](uint8_t& v) { v = 1; });
  return r;
}

// Checks every property of the canonical tree of `list`; `what` names the case in failures.
void checkCanonical(const NodeList& list, const std::string& what) {
  SCOPED_TRACE(what);
  const int d = list.dimension;
  const LeafSet leaves = eodmc::buildOctree(list);
  ASSERT_EQ(leaves.dimension, d);
  ASSERT_EQ(leaves.levels, list.levels);
  ASSERT_FALSE(leaves.leaves.empty());

  // Sorted by Morton code, aligned, contiguous, covering the world exactly once.
  uint64_t next = 0, volume = 0, black = 0;
  for (const eodmc::Leaf& leaf : leaves.leaves) {
    const uint64_t span = uint64_t{1} << (d * leaf.height);
    ASSERT_LE(leaf.height, list.levels);
    ASSERT_EQ(leaf.morton, next) << "gap or overlap";
    ASSERT_EQ(leaf.morton % span, 0u) << "leaf not aligned to its size";
    next += span;
    volume += span;
    black += leaf.black;
  }
  EXPECT_EQ(volume, uint64_t{1} << (d * list.levels));
  EXPECT_EQ(black, leaves.blackCount);
  EXPECT_EQ(leaves.whiteCount(), leaves.leaves.size() - black);

  // The leaves' colours are the union of the input nodes, voxel by voxel.
  Raster expected = rasterOf(list);
  Raster got(d, list.levels);
  for (const eodmc::Leaf& leaf : leaves.leaves)
    got.forEach(cubeOf(d, leaf.morton, leaf.height), [&](uint8_t& v) { v = leaf.black ? 1 : 0; });
  ASSERT_EQ(got.cells(), expected.cells()) << "leaves are not the union of the nodes";

  // Canonical: no leaf's parent is uniform, or the parent would be the leaf.
  for (const eodmc::Leaf& leaf : leaves.leaves) {
    if (leaf.height == list.levels) continue;
    const uint64_t parentSpan = uint64_t{1} << (d * (leaf.height + 1));
    const Cube parent = cubeOf(d, leaf.morton / parentSpan * parentSpan, leaf.height + 1);
    bool seen[2] = {false, false};
    expected.forEach(parent, [&](uint8_t& v) { seen[v] = true; });
    EXPECT_TRUE(seen[0] && seen[1]) << "leaf at code " << leaf.morton << " height " << int{leaf.height}
                                    << " has a uniform parent";
  }
}

NodeList emptyList(int d, int levels) {
  NodeList list;
  list.dimension = d;
  list.levels = levels;
  return list;
}

TEST(Octree, EmptyListIsTheWhiteRoot) {
  for (int d : {2, 3}) {
    const LeafSet leaves = eodmc::buildOctree(emptyList(d, 4));
    ASSERT_EQ(leaves.leaves.size(), 1u);
    EXPECT_FALSE(leaves.leaves[0].black);
    EXPECT_EQ(leaves.leaves[0].height, 4);
    EXPECT_EQ(leaves.blackCount, 0u);
  }
}

TEST(Octree, FullListIsTheBlackRoot) {
  for (int d : {2, 3}) {
    NodeList root = emptyList(d, 3);
    root.nodes.push_back({0, 0});
    // The same world as every single voxel: they merge all the way up.
    NodeList voxels = emptyList(d, 3);
    for (uint64_t code = 0; code < (uint64_t{1} << (3 * d)); ++code) voxels.nodes.push_back({code, 3});
    for (const NodeList* list : {&root, &voxels}) {
      const LeafSet leaves = eodmc::buildOctree(*list);
      ASSERT_EQ(leaves.leaves.size(), 1u);
      EXPECT_TRUE(leaves.leaves[0].black);
      EXPECT_EQ(leaves.leaves[0].height, 3);
      EXPECT_EQ(leaves.blackCount, 1u);
    }
  }
}

TEST(Octree, BlackSiblingsMergeIntoTheirParent) {
  for (int d : {2, 3}) {
    // The 2^d children of the depth-1 node with digit 1, given in a shuffled order.
    NodeList list = emptyList(d, 3);
    const uint64_t parent = uint64_t{1} << (d * 2);
    for (int c = (1 << d) - 1; c >= 0; --c) list.nodes.push_back({parent + (uint64_t(c) << d), 2});
    const LeafSet leaves = eodmc::buildOctree(list);
    ASSERT_EQ(leaves.blackCount, 1u);
    ASSERT_EQ(leaves.leaves.size(), size_t{1} << d);  // the merged node and its 2^d - 1 white siblings
    for (const eodmc::Leaf& leaf : leaves.leaves) {
      EXPECT_EQ(leaf.height, 2);
      EXPECT_EQ(leaf.black, leaf.morton == parent);
    }
    checkCanonical(list, std::to_string(d) + "D siblings");
  }
}

TEST(Octree, AllButOneSiblingDoNotMerge) {
  NodeList list = emptyList(2, 2);
  for (uint64_t c = 0; c < 3; ++c) list.nodes.push_back({c, 2});
  const LeafSet leaves = eodmc::buildOctree(list);
  // Three black voxels, one white voxel, three white quadrants.
  EXPECT_EQ(leaves.blackCount, 3u);
  EXPECT_EQ(leaves.leaves.size(), 7u);
  checkCanonical(list, "three of four");
}

TEST(Octree, OverlappingAndRepeatedNodesGiveTheUnion) {
  for (int d : {2, 3}) {
    NodeList list = emptyList(d, 4);
    const uint64_t quarter = uint64_t{1} << (d * 3);  // span of a depth-1 node
    list.nodes.push_back({quarter, 1});               // a depth-1 node
    list.nodes.push_back({quarter, 1});               // the same again
    list.nodes.push_back({quarter + 3, 4});           // a voxel inside it
    list.nodes.push_back({quarter, 2});               // a depth-2 node inside it
    list.nodes.push_back({2 * quarter - 1, 4});       // its last voxel
    list.nodes.push_back({2 * quarter, 4});           // the voxel just after it
    const LeafSet leaves = eodmc::buildOctree(list);
    uint64_t blackVolume = 0;
    for (const eodmc::Leaf& leaf : leaves.leaves)
      if (leaf.black) blackVolume += uint64_t{1} << (d * leaf.height);
    EXPECT_EQ(blackVolume, quarter + 1);
    checkCanonical(list, std::to_string(d) + "D overlaps");
  }
}

TEST(Octree, RandomNodeListsAreCanonicalUnions) {
  std::mt19937 rng(12345);
  for (int trial = 0; trial < 300; ++trial) {
    const int d = trial % 2 ? 3 : 2;
    const int levels = 1 + trial % (d == 2 ? 5 : 4);
    const int count = static_cast<int>(rng() % 40);
    const NodeList list = eodm::test::randomNodes(d, levels, count, rng);
    checkCanonical(list, "trial " + std::to_string(trial) + ": " + std::to_string(d) + "D, levels " +
                             std::to_string(levels) + ", " + std::to_string(count) + " nodes");
    if (HasFatalFailure() || HasNonfatalFailure()) return;
  }
}

TEST(Octree, RandomBoxesAreCanonicalUnions) {
  std::mt19937 rng(777);
  for (int trial = 0; trial < 100; ++trial) {
    const int d = trial % 2 ? 3 : 2;
    const int levels = d == 2 ? 5 : 4;
    const NodeList list = eodm::test::randomBoxes(d, levels, 1 + static_cast<int>(rng() % 6), 7, rng);
    checkCanonical(list, "boxes trial " + std::to_string(trial));
    if (HasFatalFailure() || HasNonfatalFailure()) return;
  }
}

}  // namespace
