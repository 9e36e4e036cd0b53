// Verify::Full on lying maps built to make it slow: every node a list node naming one list of all
// the boxes, its bounds exact against them and every checksum right, so that only the boxes'
// arrangement decides. The boxes' disjointness is checked once over them all
// (runtime/src/box_disjointness.hpp); a check of every pair a node holds cost ~5e9 pair tests on
// the shapes below. docs/fuzzing.md ("Verify's cost is bounded by the file") has their times at
// scale: EODM_VERIFY_COST_SLABS=PATH writes the 3D slab map there and EODM_VERIFY_COST_VOXELS=PATH
// the voxel map, for `eodmc verify --quick`; EODM_VERIFY_COST_CELL_LEVELS (13) and
// EODM_VERIFY_COST_SIDE (47) scale them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "compiled_map.hpp"
#include "eodm/eodm.hpp"
#include "eodm/format.hpp"
#include "eodm/morton.hpp"
#include "eodm_builder.hpp"
#include "map_verify.hpp"
#include "obstacle_verifier.hpp"

namespace {

namespace fmt = eodm::format;

// An honest map with one voxel in each cell of side 2^cellLevels, each cell one mixed node.
eodmc::CompiledMap mixedCells(int d, int levels, int cellLevels) {
  eodmc::NodeList list;
  list.dimension = d;
  list.levels = levels;
  const uint32_t cells = 1u << (levels - cellLevels);
  const uint64_t count = d == 2 ? uint64_t{cells} * cells : uint64_t{cells} * cells * cells;
  for (uint64_t c = 0; c < count; ++c) {
    uint32_t at[3] = {static_cast<uint32_t>(c % cells) << cellLevels, static_cast<uint32_t>(c / cells % cells) << cellLevels,
                      static_cast<uint32_t>(c / cells / cells) << cellLevels};
    list.nodes.push_back({d == 2 ? eodm::morton::encode<2>(at) : eodm::morton::encode<3>(at), levels});
  }
  eodmc::BuildOptions options;
  options.maxMixedLevels = cellLevels - fmt::brickLevels(d);
  options.maxMixedBricks = 1;
  options.maxListLength = 64;
  options.threads = 1;
  return eodmc::buildEodm(list, nullptr, options);
}

// The box tree of image.boxes in their order, as the format lays it out (docs/format.md,
// "BoxTree"): each node the bounding box of its boxes, split in halves down to the leaves.
void layBoxTree(eodmc::CompiledMap& image) {
  const int d = image.dimension;
  const uint64_t count = image.boxes.size() / (2 * d);
  const std::vector<int32_t>& boxes = image.boxes;
  image.boxTree.assign(2 * d * fmt::boxTreeNodes(count), 0);
  std::function<void(uint64_t, uint64_t, uint64_t)> bound = [&](uint64_t node, uint64_t first, uint64_t n) {
    int32_t* t = &image.boxTree[2 * d * node];
    for (int a = 0; a < d; ++a) t[a] = INT32_MAX, t[d + a] = INT32_MIN;
    for (uint64_t i = first; i < first + n; ++i)
      for (int a = 0; a < d; ++a) t[a] = std::min(t[a], boxes[2 * d * i + a]), t[d + a] = std::max(t[d + a], boxes[2 * d * i + d + a]);
    if (n <= fmt::kBoxTreeLeafBoxes) return;
    bound(node + 1, first, n / 2);
    bound(node + 1 + fmt::boxTreeNodes(n / 2), first + n / 2, n - n / 2);
  };
  if (count > 0) bound(0, 0, count);
}

// `image` with `boxes` (lo[d], hi[d] each) for its boxes, its box tree their bounds, and every node
// that is not outside a list node naming the one list of them all with exact bounds
// (docs/math.md §4: the centre's distance rounded up to the unit; 0 bounds every node from below).
eodmc::AlignedBytes lyingMap(eodmc::CompiledMap image, const std::vector<int32_t>& boxes) {
  const int d = image.dimension;
  const uint64_t count = boxes.size() / (2 * d);
  image.boxes = boxes;
  layBoxTree(image);
  image.lists = {static_cast<uint32_t>(count)};
  for (uint64_t i = 0; i < count; ++i) image.lists.push_back(static_cast<uint32_t>(i));
  image.lists.push_back(fmt::kNoEuclideanList);
  const int64_t unit = int64_t{1} << image.boundShift;
  for (size_t i = 0; i < image.nodes.size(); ++i) {
    if (image.nodes[i].kind() == fmt::NodeKind::Outside) continue;
    uint32_t base[3] = {0, 0, 0};
    if (d == 2) eodm::morton::decode<2>(image.places[i].code, base);
    else eodm::morton::decode<3>(image.places[i].code, base);
    int64_t nearest = INT64_MAX;  // half voxels, from the node's centre
    for (uint64_t b = 0; b < count; ++b) {
      int64_t gap = 0;
      for (int a = 0; a < d; ++a) {
        const int64_t c = 2 * int64_t{base[a]} + (int64_t{1} << image.places[i].height);
        gap += std::max<int64_t>({0, 2 * int64_t{boxes[2 * d * b + a]} - c, c - 2 * int64_t{boxes[2 * d * b + d + a]}});
      }
      nearest = std::min(nearest, gap);
    }
    image.nodes[i] = fmt::NodeRecord::make(fmt::NodeKind::List, 0, static_cast<uint16_t>((nearest + unit - 1) / unit), 0);
  }
  for (fmt::TopCell& c : image.topCells) c.lower = 0, c.flags = 0;
  std::fill(image.topLower.begin(), image.topLower.end(), 0);
  for (fmt::Brick& b : image.bricks) b.list = 0;
  return eodmc::serialize(image);
}

// An honest map of one voxel at every multiple of 2^spacing along each axis of a world of 2^levels,
// built with the compiler's defaults: as many boxes, each with its octree of white nodes around it.
eodmc::CompiledMap voxelLattice(int d, int levels, int spacing, uint32_t side) {
  eodmc::NodeList list;
  list.dimension = d;
  list.levels = levels;
  const uint64_t count = d == 2 ? uint64_t{side} * side : uint64_t{side} * side * side;
  for (uint64_t c = 0; c < count; ++c) {
    uint32_t at[3] = {static_cast<uint32_t>(c % side) << spacing, static_cast<uint32_t>(c / side % side) << spacing,
                      static_cast<uint32_t>(c / side / side) << spacing};
    list.nodes.push_back({d == 2 ? eodm::morton::encode<2>(at) : eodm::morton::encode<3>(at), levels});
  }
  eodmc::BuildOptions options;
  options.threads = 1;
  return eodmc::buildEodm(list, nullptr, options);
}

// `image` with its boxes stored in the bit-reversed order of their index (the van der Corput
// sequence), every reference to a box renamed and the box tree bounding the new order: the
// writer's order is spatially coherent, so every run of consecutive boxes in the new one is
// spread over the whole world, and so is every box tree node's bounding box. No walk of the tree
// can prune: a query visits every node. Self-consistent (Verify::Full's checks hold, every
// checksum is right); only the rebuild, which stores the boxes in its own order, differs.
eodmc::CompiledMap withUnprunedBoxTree(eodmc::CompiledMap image) {
  const int d = image.dimension;
  const uint64_t count = image.boxes.size() / (2 * d);
  int bits = 0;
  while ((uint64_t{1} << bits) < count) ++bits;
  auto reversed = [&](uint64_t i) {
    uint64_t r = 0;
    for (int b = 0; b < bits; ++b) r |= ((i >> b) & 1) << (bits - 1 - b);
    return r;
  };
  std::vector<uint32_t> order(count);  // order[new] = old
  for (uint64_t i = 0; i < count; ++i) order[i] = static_cast<uint32_t>(i);
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return reversed(a) < reversed(b); });
  std::vector<uint32_t> renamed(count);  // renamed[old] = new
  std::vector<int32_t> boxes(image.boxes.size());
  for (uint64_t i = 0; i < count; ++i) {
    renamed[order[i]] = static_cast<uint32_t>(i);
    std::copy_n(&image.boxes[2 * d * order[i]], 2 * d, &boxes[2 * d * i]);
  }
  image.boxes = boxes;
  for (fmt::NodeRecord& r : image.nodes)
    if (r.kind() == fmt::NodeKind::Box) r = fmt::NodeRecord::make(r.kind(), renamed[r.item()], r.centre, r.lower);
  std::vector<uint32_t>& l = image.lists;
  for (uint64_t at = 0; at < l.size();) {
    const uint64_t words = fmt::listWords(l.data(), l.size(), at, true);
    for (uint64_t k = at + 1; k < at + words; ++k)
      if (k != at + 1 + l[at]) l[k] = renamed[l[k]];  // all but the Euclidean part's count
    at += words;
  }
  layBoxTree(image);
  return image;
}

// The error Verify::Full gives, or "".
std::string fullError(const eodmc::AlignedBytes& bytes) {
  try {
    eodm::Map::view(bytes.data(), bytes.size(), eodm::OpenOptions{eodm::Verify::Full, "lying"});
  } catch (const eodm::Error& e) {
    return e.what();
  }
  return "";
}

// Verify::Full's content checks with `stepsPerByte` for the geometry's budget (map_verify.hpp):
// the steps taken, or the error.
struct Checked {
  uint64_t steps = 0;
  std::string error;
};
Checked withBudget(const eodmc::AlignedBytes& bytes, uint64_t stepsPerByte) {
  Checked c;
  try {
    const eodm::Map map = eodm::Map::view(bytes.data(), bytes.size(), eodm::OpenOptions{eodm::Verify::Header, "lying"});
    c.steps = eodm::detail::verifyContents(map, "lying", stepsPerByte);
  } catch (const eodm::Error& e) {
    c.error = e.what();
  }
  return c;
}
constexpr uint64_t kUnlimited = UINT64_MAX;

int scale(const char* variable, int otherwise) {
  const char* v = std::getenv(variable);
  return v ? std::atoi(v) : otherwise;
}

void writeIfAsked(const char* variable, const eodmc::AlignedBytes& bytes) {
  if (const char* out = std::getenv(variable))
    std::ofstream(out, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

bool overlap(const std::vector<int32_t>& boxes, int d, uint64_t i, uint64_t j) {
  for (int a = 0; a < d; ++a)
    if (std::max(boxes[2 * d * i + a], boxes[2 * d * j + a]) >= std::min(boxes[2 * d * i + d + a], boxes[2 * d * j + d + a]))
      return false;
  return true;
}

// Random small boxes in a small world, touching often: Verify::Full refuses exactly the sets
// that a pairwise check finds overlapping, and names two boxes that do overlap.
TEST(VerifyCost, DisjointnessAgreesWithAPairwiseCheck) {
  for (int d : {2, 3}) {
    const eodmc::CompiledMap base = mixedCells(d, 5, 4);
    std::mt19937 rng(static_cast<unsigned>(17 + d));
    int refused = 0;
    for (int trial = 0; trial < 600; ++trial) {
      const int wanted = std::uniform_int_distribution<int>(1, 40)(rng);
      const bool keepDisjoint = trial % 3 != 0;  // a third of the sets may overlap anywhere
      std::vector<int32_t> boxes;
      for (int tries = 0; tries < 400 && static_cast<int>(boxes.size()) < 2 * d * wanted; ++tries) {
        int32_t box[6];
        for (int a = 0; a < d; ++a) {
          const int32_t side = std::uniform_int_distribution<int32_t>(1, trial % 2 ? 3 : 12)(rng);
          box[a] = std::uniform_int_distribution<int32_t>(0, 32 - side)(rng), box[d + a] = box[a] + side;
        }
        std::vector<int32_t> with = boxes;
        with.insert(with.end(), box, box + 2 * d);
        const uint64_t last = with.size() / (2 * d) - 1;
        bool meets = false;
        for (uint64_t j = 0; j < last && !meets; ++j) meets = overlap(with, d, j, last);
        if (!meets || !keepDisjoint) boxes = with;
      }
      // Now and then one box more, over another one's corner.
      if (trial % 5 == 1 && !boxes.empty()) {
        std::vector<int32_t> box(boxes.begin(), boxes.begin() + 2 * d);
        for (int a = 0; a < d; ++a) box[a] = box[d + a] - 1, box[d + a] = std::min(32, box[d + a] + 1);
        boxes.insert(boxes.end(), box.begin(), box.end());
      }
      const uint64_t count = boxes.size() / (2 * d);
      bool expected = false;
      for (uint64_t i = 0; i < count && !expected; ++i)
        for (uint64_t j = i + 1; j < count && !expected; ++j) expected = overlap(boxes, d, i, j);
      const std::string e = fullError(lyingMap(base, boxes));
      if (!expected) {
        ASSERT_EQ(e, "") << d << "D trial " << trial;
        continue;
      }
      ++refused;
      const size_t at = e.find("boxes ");
      ASSERT_NE(e.find("overlap (the boxes must be disjoint)"), std::string::npos) << d << "D trial " << trial << ": " << e;
      uint64_t i = 0, j = 0;
      ASSERT_EQ(std::sscanf(e.c_str() + at, "boxes %lu and %lu", &i, &j), 2) << e;
      ASSERT_TRUE(i < count && j < count && overlap(boxes, d, i, j)) << d << "D trial " << trial << ": " << e;
    }
    EXPECT_GT(refused, 100) << d << "D: too few overlapping sets to test";
    EXPECT_LT(refused, 500) << d << "D: too few disjoint sets to test";
  }
}

// One mixed node listing 103,823 distinct voxels (the old check: 5.4e9 pair tests); one box more
// over a neighbour's voxel is refused, and one that only touches its neighbour passes.
TEST(VerifyCost, OneNodeListingAHundredThousandBoxes) {
  const int side = scale("EODM_VERIFY_COST_SIDE", 47);
  int levels = 1;
  while ((1 << levels) < 2 * side) ++levels;
  const eodmc::CompiledMap base = mixedCells(3, levels, levels);
  ASSERT_EQ(base.nodes.size(), 1u) << "the world one mixed node";
  std::vector<int32_t> boxes;
  for (int32_t z = 0; z < side; ++z)
    for (int32_t y = 0; y < side; ++y)
      for (int32_t x = 0; x < side; ++x) boxes.insert(boxes.end(), {2 * x, 2 * y, 2 * z, 2 * x + 1, 2 * y + 1, 2 * z + 1});
  const eodmc::AlignedBytes honest = lyingMap(base, boxes);
  EXPECT_EQ(fullError(honest), "");
  writeIfAsked("EODM_VERIFY_COST_VOXELS", honest);
  std::vector<int32_t> touching = boxes;
  touching[3] = 2;  // box 0 reaches voxel x = 1, touching box 1 at x = 2
  EXPECT_EQ(fullError(lyingMap(base, touching)), "");
  std::vector<int32_t> over = boxes;
  over[3] = 3;  // box 0 over box 1's voxel
  const std::string e = fullError(lyingMap(base, over));
  EXPECT_NE(e.find("boxes 0 and 1 overlap (the boxes must be disjoint)"), std::string::npos) << e;
  EXPECT_NE(e.find("byte "), std::string::npos) << e;
}

// Long slabs crossing every node: each of 512 nodes (64 in 2D) meets 4,096 of 32,768 slabs, all
// listed by the one list (the old check: 4.3e9 pair tests in 3D). A slab grown one voxel over its
// neighbour is refused.
TEST(VerifyCost, LongSlabsCrossingManyNodes) {
  for (int d : {2, 3}) {
    const int cellLevels = scale("EODM_VERIFY_COST_CELL_LEVELS", 13);
    const eodmc::CompiledMap base = mixedCells(d, 16, cellLevels);
    ASSERT_EQ(base.nodes.size(), size_t{1} << (d * (16 - cellLevels))) << "one mixed node per cell";
    std::vector<int32_t> slabs;
    for (int32_t x = 0; x < 65536; x += 2) {
      slabs.insert(slabs.end(), {x, 0});
      if (d == 3) slabs.push_back(0);
      slabs.insert(slabs.end(), {x + 1, 65536});
      if (d == 3) slabs.push_back(65536);
    }
    const eodmc::AlignedBytes honest = lyingMap(base, slabs);
    EXPECT_EQ(fullError(honest), "") << d << "D";
    if (d == 3) writeIfAsked("EODM_VERIFY_COST_SLABS", honest);
    std::vector<int32_t> over = slabs;
    over[2 * d * 1000 + d] += 2;  // slab 1000 over slab 1001
    const std::string e = fullError(lyingMap(base, over));
    EXPECT_NE(e.find("boxes 1000 and 1001 overlap (the boxes must be disjoint)"), std::string::npos) << d << "D: " << e;
  }
}

}  // namespace

namespace {

const char* const kBudgetRefusal = "the geometry's walks over the box tree take more than ";

// The boxes of an honest 2D map of 56 x 56 voxels permuted so that no box tree node prunes
// (withUnprunedBoxTree): each query visits the whole tree, 44 steps per byte of its 0.23 MB where
// the writer's order takes 1, and the steps per byte grow with the boxes (170 at 0.93 MB, which
// took 0.84 s before the budget). Refused within the budget; with an unlimited one it passes, so
// the budget alone refuses it. EODM_VERIFY_COST_UNPRUNED=PATH writes it and
// EODM_VERIFY_COST_LATTICE (56) scales it: 72 is 0.51 MB, 112 0.93 MB (docs/fuzzing.md,
// "Verify's cost is bounded by the file").
TEST(VerifyCost, ABoxTreeThatDoesNotPruneIsRefusedByTheBudget) {
  const int side = scale("EODM_VERIFY_COST_LATTICE", 56);
  const eodmc::CompiledMap honest = voxelLattice(2, 11, 4, static_cast<uint32_t>(side));
  const eodmc::AlignedBytes good = eodmc::serialize(honest), unpruned = eodmc::serialize(withUnprunedBoxTree(honest));
  writeIfAsked("EODM_VERIFY_COST_UNPRUNED", unpruned);
  ASSERT_EQ(good.size(), unpruned.size());
  const Checked g = withBudget(good, eodm::detail::kStepsPerByte);
  EXPECT_EQ(g.error, "");
  EXPECT_LT(g.steps, 4 * good.size()) << "the writer's order prunes";
  const std::string e = fullError(unpruned);
  EXPECT_NE(e.find(kBudgetRefusal), std::string::npos) << e;
  EXPECT_NE(e.find("32 per byte of the file"), std::string::npos) << e;
  EXPECT_EQ(e.rfind("lying: byte ", 0), 0u) << e;
  const Checked u = withBudget(unpruned, kUnlimited);
  EXPECT_EQ(u.error, "") << "self-consistent: only the budget refuses it";
  EXPECT_GT(u.steps, 32 * unpruned.size());
  EXPECT_GT(u.steps, 30 * g.steps);
}

// The budget is exact for every walk: a map whose walks take S steps passes with ceil(S / size)
// steps per byte and is refused with floor(S / size) when that is less, with the message of the
// refusal; with 0 it is refused at its first node. The maps exercise each walk: white nodes'
// nearest boxes and TopLower cells (a lattice of voxels), black leaves inside one box and bricks
// meeting their boxes (a map with large obstacles), mixed nodes meeting long lists (slabs
// crossing every node, as LongSlabsCrossingManyNodes).
TEST(VerifyCost, TheStepBudgetRefusesAMapOneStepPerByteOverIt) {
  std::vector<std::pair<const char*, eodmc::AlignedBytes>> maps;
  maps.push_back({"lattice", eodmc::serialize(voxelLattice(3, 6, 3, 8))});
  {
    eodmc::NodeList list;
    list.dimension = 3;
    list.levels = 7;
    for (uint32_t k = 0; k < 6; ++k) {  // cubes of 8, 4, 2 and 1 voxels along a diagonal
      uint32_t at[3] = {20 * k, 20 * k + 3, 20 * k + 1};
      list.nodes.push_back({eodm::morton::encode<3>(at), 7});
      at[0] = 16 * k, at[1] = 64, at[2] = 32;
      list.nodes.push_back({eodm::morton::encode<3>(at), 7 - static_cast<int>(k % 4)});
    }
    eodmc::BuildOptions options;
    options.threads = 1;
    options.maxMixedLevels = 0;  // the voxels in bricks
    maps.push_back({"obstacles", eodmc::serialize(eodmc::buildEodm(list, nullptr, options))});
  }
  {
    std::vector<int32_t> slabs;
    for (int32_t x = 0; x < 1024; x += 2) slabs.insert(slabs.end(), {x, 0, 0, x + 1, 1024, 1024});
    maps.push_back({"slabs", lyingMap(mixedCells(3, 10, 7), slabs)});
  }
  for (const auto& [what, bytes] : maps) {
    const Checked all = withBudget(bytes, kUnlimited);
    ASSERT_EQ(all.error, "") << what;
    const uint64_t size = bytes.size(), perByte = (all.steps + size - 1) / size;
    ASSERT_GT(perByte, 0u) << what;
    EXPECT_LE(perByte, 8u) << what << ": honest maps, and these lying ones, take few steps per byte";
    EXPECT_EQ(withBudget(bytes, perByte).error, "") << what;
    if (all.steps % size != 0) {
      const std::string e = withBudget(bytes, perByte - 1).error;
      EXPECT_NE(e.find(kBudgetRefusal + std::to_string((perByte - 1) * size) + " steps (tree nodes visited, boxes met), " +
                       std::to_string(perByte - 1) + " per byte of the file"),
                std::string::npos)
          << what << ": " << e;
    }
    const std::string none = withBudget(bytes, 0).error;
    EXPECT_NE(none.find(kBudgetRefusal + std::string("0 steps")), std::string::npos) << what << ": " << none;
  }
}

// A step is a box tree node visited or a box met (kStepsPerByte): a mixed node that meets M boxes
// costs M steps besides the tree nodes it visits, which a walk to M consecutive boxes keeps near
// M / 2. Slabs crossing every node (as LongSlabsCrossingManyNodes), 512 in each: the walks take at
// least the boxes the nodes meet, counted here by brute force, and a visit of the tree's root each.
TEST(VerifyCost, EveryBoxAMixedNodeMeetsIsAStep) {
  for (int d : {2, 3}) {
    const eodmc::CompiledMap base = mixedCells(d, 12, 10);
    std::vector<int32_t> slabs;
    for (int32_t x = 0; x < 4096; x += 2) {
      slabs.insert(slabs.end(), {x, 0});
      if (d == 3) slabs.push_back(0);
      slabs.insert(slabs.end(), {x + 1, 4096});
      if (d == 3) slabs.push_back(4096);
    }
    uint64_t met = 0;
    for (const eodmc::NodePlace& place : base.places) {
      uint32_t at[3] = {0, 0, 0};
      if (d == 2) eodm::morton::decode<2>(place.code, at);
      else eodm::morton::decode<3>(place.code, at);
      for (size_t b = 0; b < slabs.size(); b += 2 * d) {
        bool meets = true;
        for (int a = 0; a < d; ++a)
          meets &= slabs[b + a] < int64_t{at[a]} + (int64_t{1} << place.height) && slabs[b + d + a] > int64_t{at[a]};
        met += meets;
      }
    }
    ASSERT_EQ(met, base.places.size() * 512) << d << "D: each node meets the 512 slabs of its 1024 voxels";
    const Checked c = withBudget(lyingMap(base, slabs), kUnlimited);
    ASSERT_EQ(c.error, "") << d << "D";
    EXPECT_GE(c.steps, met + base.places.size()) << d << "D: every box met is a step";
  }
}

// The steps per byte a map's geometry takes, for docs/fuzzing.md's table of real scans:
// EODM_VERIFY_STEPS_OF=MAP.eodm build/tests/eodm_tests --gtest_filter='VerifyCost.StepsOfAMap'.
TEST(VerifyCost, StepsOfAMap) {
  const char* path = std::getenv("EODM_VERIFY_STEPS_OF");
  if (!path) GTEST_SKIP() << "EODM_VERIFY_STEPS_OF names no map";
  const eodm::Map map = eodm::Map::open(path);
  const uint64_t steps = eodm::detail::verifyContents(map, path, kUnlimited);
  std::printf("%s: %zu bytes, %llu steps, %.2f per byte (the budget: %llu)\n", path, map.byteSize(),
              static_cast<unsigned long long>(steps), static_cast<double>(steps) / static_cast<double>(map.byteSize()),
              static_cast<unsigned long long>(eodm::detail::kStepsPerByte));
}

}  // namespace
