// OctoMap input end to end: trees made with liboctomap are written as .bt and .ot (and a
// ColorOcTree .ot), compiled by the eodmc binary, and the compiled map's distance() and
// check() at random world points are compared with a brute-force oracle over the tree's
// occupied leaves as world boxes. Then the options (--unknown, --occupied-threshold, --bbox,
// --max-memory), bad files, and the real maps of ../shared/maps/octomap/.
#include <gtest/gtest.h>
#include <octomap/AbstractOcTree.h>
#include <octomap/ColorOcTree.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <unordered_map>
#include <vector>

#include "eodm/atlas.hpp"
#include "eodm/eodm.hpp"
#include "eodmc/eodmc.hpp"
#include "eodmc_runner.hpp"
#include "eodmc/input_error.hpp"

#ifndef EODM_SHARED_DIR
#error "EODM_SHARED_DIR must name the shared data directory (it may be absent)"
#endif

namespace {

using eodm::test::contains;
using eodm::test::quote;
using eodm::test::RunResult;
using eodm::test::ScratchDir;
namespace fs = std::filesystem;

struct WorldBox {
  double lo[3], hi[3];
};

double l1ToBox(const double* p, const WorldBox& b) {
  double s = 0;
  for (int a = 0; a < 3; ++a) s += std::max({0.0, b.lo[a] - p[a], p[a] - b.hi[a]});
  return s;
}

double bruteForce(const double* p, const std::vector<WorldBox>& boxes) {
  double best = std::numeric_limits<double>::infinity();
  for (const WorldBox& b : boxes) best = std::min(best, l1ToBox(p, b));
  return best;
}

// The tree's occupied leaves (by its own isNodeOccupied), as world boxes from the library's
// own node centres (keyToCoord, in double: the iterator's point3d is float) and sizes.
template <class Tree>
std::vector<WorldBox> occupiedLeaves(const Tree& tree) {
  std::vector<WorldBox> boxes;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const double h = it.getSize() / 2;
    WorldBox b{};
    for (int a = 0; a < 3; ++a) {
      const double c = tree.keyToCoord(it.getKey()[a], it.getDepth());
      b.lo[a] = c - h, b.hi[a] = c + h;
    }
    boxes.push_back(b);
  }
  return boxes;
}

// Children the tree does not have, as world boxes: the root is [-2^15, 2^15]^3 voxels.
void unmapped(const octomap::OcTree& tree, const octomap::OcTreeNode* node, const WorldBox& box,
              std::vector<WorldBox>& out) {
  if (!tree.nodeHasChildren(node)) return;
  const double half = (box.hi[0] - box.lo[0]) / 2;
  for (unsigned i = 0; i < 8; ++i) {
    WorldBox child = box;
    for (int a = 0; a < 3; ++a) {
      child.lo[a] = box.lo[a] + ((i >> a) & 1) * half;
      child.hi[a] = child.lo[a] + half;
    }
    if (tree.nodeChildExists(node, i)) unmapped(tree, tree.getNodeChild(node, i), child, out);
    else out.push_back(child);
  }
}

std::vector<WorldBox> unmappedNodes(const octomap::OcTree& tree) {
  const double r = tree.getResolution() * 32768;
  std::vector<WorldBox> out;
  unmapped(tree, tree.getRoot(), WorldBox{{-r, -r, -r}, {r, r, r}}, out);
  return out;
}

// Boxes clipped to `clip`; empty intersections dropped.
std::vector<WorldBox> clipped(const std::vector<WorldBox>& boxes, const WorldBox& clip) {
  std::vector<WorldBox> out;
  for (WorldBox b : boxes) {
    bool empty = false;
    for (int a = 0; a < 3; ++a) {
      b.lo[a] = std::max(b.lo[a], clip.lo[a]);
      b.hi[a] = std::min(b.hi[a], clip.hi[a]);
      empty |= b.lo[a] >= b.hi[a];
    }
    if (!empty) out.push_back(b);
  }
  return out;
}

// The map's extent: where it answers.
WorldBox worldOf(const eodm::Map& map) {
  WorldBox w{};
  map.extent(w.lo, w.hi);
  return w;
}

// Marks every voxel whose centre lies in `box` as hit (or missed) `times` times.
template <class Tree>
void paint(Tree& tree, const WorldBox& box, bool occupied, int times = 1) {
  const double res = tree.getResolution();
  for (double x = std::ceil(box.lo[0] / res - 0.5) + 0.5; x * res < box.hi[0]; ++x)
    for (double y = std::ceil(box.lo[1] / res - 0.5) + 0.5; y * res < box.hi[1]; ++y)
      for (double z = std::ceil(box.lo[2] / res - 0.5) + 0.5; z * res < box.hi[2]; ++z)
        for (int t = 0; t < times; ++t) tree.updateNode(octomap::point3d(x * res, y * res, z * res), occupied);
}

// Uniform points in `w`, and as many within a few voxels of random boxes (where answers are
// hardest: at and around obstacle surfaces).
std::vector<std::array<double, 3>> queryPoints(const WorldBox& w, const std::vector<WorldBox>& near, double voxel,
                                               int count, std::mt19937& rng) {
  std::vector<std::array<double, 3>> pts;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int i = 0; i < count; ++i) {
    std::array<double, 3> p{};
    if (i % 2 == 0 || near.empty()) {
      for (int a = 0; a < 3; ++a) p[a] = w.lo[a] + (w.hi[a] - w.lo[a]) * unit(rng);
    } else {
      const WorldBox& b = near[std::uniform_int_distribution<size_t>(0, near.size() - 1)(rng)];
      for (int a = 0; a < 3; ++a) {
        // On the box's faces and voxel grid lines half the time, anywhere near it otherwise.
        const double t = rng() % 2 ? std::round(unit(rng) * 4) / 4 : unit(rng);
        const double v = b.lo[a] - 4 * voxel + t * (b.hi[a] - b.lo[a] + 8 * voxel);
        p[a] = std::clamp(v, w.lo[a], w.hi[a]);
      }
    }
    pts.push_back(p);
  }
  return pts;
}

// Compares distance() and check() with `oracle` (a distance in world units) at every point.
template <class Oracle>
void expectMatches(const eodm::Map& map, const std::vector<std::array<double, 3>>& pts, Oracle oracle,
                   std::mt19937& rng) {
  int failures = 0;
  for (const std::array<double, 3>& p : pts) {
    const double got = map.distance(p.data());
    const double expect = oracle(p.data(), got);
    const double tol = 1e-9 * std::max(1.0, expect);
    EXPECT_NEAR(got, expect, tol) << "at " << p[0] << " " << p[1] << " " << p[2];
    const double r = std::uniform_real_distribution<double>(0.0, 2 * expect + map.voxelSize())(rng);
    if (std::abs(r - expect) > tol) {
      EXPECT_EQ(map.check(p.data(), r), r >= expect ? eodm::Status::Collision : eodm::Status::Free)
          << "r " << r << " at " << p[0] << " " << p[1] << " " << p[2];
    }
    if (::testing::Test::HasFailure() && ++failures > 5) return;
  }
}

void expectMatchesBruteForce(const eodm::Map& map, const std::vector<WorldBox>& boxes, int count, uint32_t seed) {
  std::mt19937 rng(seed);
  const std::vector<std::array<double, 3>> pts = queryPoints(worldOf(map), boxes, map.voxelSize(), count, rng);
  expectMatches(map, pts, [&](const double* p, double) { return bruteForce(p, boxes); }, rng);
}

class OctomapInput : public ::testing::Test {
 protected:
  // Compiles `input` into a map beside it; `options` go on the command line.
  eodm::Map build(const fs::path& input, const std::string& options = "", RunResult* result = nullptr) {
    const fs::path out = dir_ / (input.filename().string() + std::to_string(builds_++) + ".eodm");
    const RunResult r = dir_.eodmc("build " + quote(input) + " -o " + quote(out) + " " + options);
    if (result) *result = r;
    EXPECT_EQ(r.status, 0) << r.err;
    return eodm::Map::open(out);
  }

  // Runs a build that must fail: non-zero exit, a message naming the file, no output.
  void expectBuildFails(const fs::path& input, const std::string& options, const std::string& reason) {
    SCOPED_TRACE(input.filename().string() + " " + options);
    const fs::path out = dir_ / "never.eodm";
    const RunResult r = dir_.eodmc("build " + quote(input) + " -o " + quote(out) + " " + options);
    EXPECT_NE(r.status, 0);
    EXPECT_TRUE(contains(r.err, "eodmc: error: ")) << r.err;
    EXPECT_TRUE(contains(r.err, input.string())) << r.err;
    EXPECT_TRUE(contains(r.err, reason)) << r.err;
    EXPECT_FALSE(fs::exists(out));
  }

  ScratchDir dir_;
  int builds_ = 0;
};

// Random boxes in world units, off the voxel grid and around negative coordinates, and one big
// box that the tree aggregates into large leaves.
std::vector<WorldBox> randomBoxes(double res, std::mt19937& rng) {
  std::uniform_real_distribution<double> corner(-20 * res, 12 * res), side(0.6 * res, 5 * res);
  std::vector<WorldBox> boxes;
  for (int i = 0; i < 12; ++i) {
    WorldBox b{};
    for (int a = 0; a < 3; ++a) b.lo[a] = corner(rng), b.hi[a] = b.lo[a] + side(rng);
    boxes.push_back(b);
  }
  boxes.push_back({{-16 * res, -16 * res, 0.0}, {0.0, 0.0, 16 * res}});  // 16^3 voxels, aligned: one leaf
  return boxes;
}

TEST_F(OctomapInput, BtOtAndColorOtMatchTheOracle) {
  for (const double res : {0.1, 0.05, 0.25, 0.137}) {
    SCOPED_TRACE("resolution " + std::to_string(res));
    std::mt19937 rng(static_cast<uint32_t>(res * 1000));
    const std::vector<WorldBox> boxes = randomBoxes(res, rng);
    octomap::OcTree tree(res);
    octomap::ColorOcTree color(res);
    for (const WorldBox& b : boxes) paint(tree, b, true), paint(color, b, true);
    paint(tree, WorldBox{{-3 * res, -3 * res, -3 * res}, {3 * res, 3 * res, 3 * res}}, false, 3);  // some free leaves
    tree.prune();
    color.prune();
    for (auto it = color.begin_leafs(); it != color.end_leafs(); ++it) it->setColor(200, 10, 30);

    const fs::path bt = dir_ / "tree.bt", ot = dir_ / "tree.ot", colorOt = dir_ / "color.ot";
    ASSERT_TRUE(tree.write(ot.string()));
    ASSERT_TRUE(tree.writeBinary(bt.string()));  // (turns the tree to maximum likelihood first)
    ASSERT_TRUE(color.write(colorOt.string()));
    const std::vector<WorldBox> leaves = occupiedLeaves(tree);
    ASSERT_LT(leaves.size(), boxes.size() * 125u) << "the big box was not aggregated";

    for (const fs::path& file : {bt, ot}) {
      SCOPED_TRACE(file.filename().string());
      const eodm::Map map = build(file);
      EXPECT_EQ(map.voxelSize(), res);
      expectMatchesBruteForce(map, leaves, 2000, 7);
    }
    SCOPED_TRACE("ColorOcTree .ot");
    RunResult r;
    const eodm::Map map = build(colorOt, "", &r);
    EXPECT_TRUE(contains(r.out, "OctoMap ColorOcTree (.ot)")) << r.out;
    // Converting it prints liboctomap's "Writing N nodes" on the C stream stderr: silenced.
    EXPECT_TRUE(r.err.empty()) << "liboctomap's chatter leaked: " << r.err;
    expectMatchesBruteForce(map, occupiedLeaves(color), 2000, 8);
    if (HasFailure()) return;
  }
}

TEST_F(OctomapInput, SummarySaysHowTheTreeWasRead) {
  octomap::OcTree tree(0.1);
  paint(tree, WorldBox{{0, 0, 0}, {0.3, 0.3, 0.3}}, true);
  const fs::path bt = dir_ / "small.bt";
  ASSERT_TRUE(tree.writeBinary(bt.string()));
  RunResult r;
  build(bt, "", &r);
  for (const char* line : {"input           OctoMap OcTree (.bt), resolution 0.1, ", "occupied        p >= 0.5 (the tree",
                           "unknown space   free\n", "crop            occupied leaves + 1 voxel margin: voxels"})
    EXPECT_TRUE(contains(r.out, line)) << line << " missing from\n" << r.out;
  EXPECT_TRUE(r.err.empty()) << "liboctomap's chatter leaked: " << r.err;
  // info words the threshold as build does.
  const fs::path small = dir_ / "small.eodm";
  ASSERT_EQ(dir_.eodmc("build " + quote(bt) + " -o " + quote(small)).status, 0);
  const RunResult info = dir_.eodmc("info " + quote(small));
  EXPECT_TRUE(contains(info.out, "source       occupied p >= 0.5, unknown space free")) << info.out;
  build(bt, "--unknown occupied --occupied-threshold 0.6 --margin 3", &r);
  for (const char* line : {"occupied        p >= 0.6 (--occupied-threshold)", "unknown space   occupied (",
                           "occupied leaves + 3 voxel margin"})
    EXPECT_TRUE(contains(r.out, line)) << line << " missing from\n" << r.out;
}

// A small mapped region (occupied boxes in known free space) in a larger cube: with --unknown
// occupied every unmapped node inside the cube is an obstacle too.
TEST_F(OctomapInput, UnknownOccupiedMakesUnmappedSpaceBlack) {
  const double res = 0.1;
  octomap::OcTree tree(res);
  paint(tree, WorldBox{{-0.8, -0.8, -0.4}, {0.8, 0.8, 0.4}}, false);  // known free
  paint(tree, WorldBox{{-1.23, -0.31, -0.2}, {-1.0, 0.5, 0.3}}, true);
  paint(tree, WorldBox{{0.3, 0.1, -0.1}, {0.5, 0.4, 0.1}}, true);
  paint(tree, WorldBox{{1.2, 1.4, 0.7}, {1.3, 1.5, 0.8}}, true);  // far corner: a big crop cube
  tree.prune();
  const fs::path ot = dir_ / "partial.ot";
  ASSERT_TRUE(tree.write(ot.string()));
  const std::vector<WorldBox> occupied = occupiedLeaves(tree);

  const eodm::Map free = build(ot);
  expectMatchesBruteForce(free, occupied, 2000, 3);

  const eodm::Map conservative = build(ot, "--unknown occupied");
  std::vector<WorldBox> black = clipped(unmappedNodes(tree), worldOf(conservative));
  ASSERT_FALSE(black.empty());
  black.insert(black.end(), occupied.begin(), occupied.end());
  expectMatchesBruteForce(conservative, black, 2000, 4);

  // Known free space stays free; unmapped space is an obstacle only when asked.
  const double knownFree[3] = {0.05, 0.0, 0.05}, unmappedPoint[3] = {-0.95, 1.35, 0.65};
  EXPECT_GT(conservative.distance(knownFree), 0.0);
  EXPECT_EQ(conservative.distance(unmappedPoint), 0.0);
  EXPECT_GT(free.distance(unmappedPoint), 0.0);
}

// Multi-session maps: two scans of one resolution that saw different parts of a world, so that
// each is cropped (and framed) around its own part. Their atlas answers as the single map of
// one scan that saw both parts, in both metrics, in the box around both crops.
TEST_F(OctomapInput, ScansOfDifferentCropsMakeOneAtlas) {
  const double res = 0.1;
  std::mt19937 rng(31);
  octomap::OcTree first(res), second(res), both(res);
  const WorldBox firstPart{{-2.05, -0.6, -0.3}, {-0.3, 0.9, 0.55}}, secondPart{{0.4, -1.3, 0.1}, {2.2, 0.35, 1.2}};
  for (int i = 0; i < 10; ++i) {
    const WorldBox& part = i % 2 ? secondPart : firstPart;
    WorldBox b{};
    for (int a = 0; a < 3; ++a) {
      const double lo = std::uniform_real_distribution<double>(part.lo[a], part.hi[a] - 0.2)(rng);
      b.lo[a] = lo, b.hi[a] = std::min(part.hi[a], lo + std::uniform_real_distribution<double>(0.05, 0.6)(rng));
    }
    paint(i % 2 ? second : first, b, true);
    paint(both, b, true);
  }
  paint(first, WorldBox{{-1.6, -0.2, 0.0}, {-1.2, 0.2, 0.3}}, true);  // 4^3 voxels: one larger leaf
  paint(both, WorldBox{{-1.6, -0.2, 0.0}, {-1.2, 0.2, 0.3}}, true);
  for (octomap::OcTree* t : {&first, &second, &both}) t->prune();
  const fs::path a = dir_ / "first.bt", b = dir_ / "second.bt", one = dir_ / "both.bt";
  ASSERT_TRUE(first.writeBinary(a.string()) && second.writeBinary(b.string()) && both.writeBinary(one.string()));
  const eodm::Map single = build(one);
  const fs::path atlasDir = dir_ / "merged.atlas";
  const RunResult built = dir_.eodmc("atlas build " + quote(a) + " " + quote(b) + " -o " + quote(atlasDir) +
                                     " --tile-size 0.8 --halo 0.2");
  ASSERT_EQ(built.status, 0) << built.err;
  const eodm::Atlas atlas = eodm::Atlas::open(atlasDir.string());
  double lo[3], hi[3], alo[3], ahi[3];
  single.extent(lo, hi);
  atlas.extent(alo, ahi);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(alo[k], lo[k], 1e-9) << "axis " << k;
    EXPECT_NEAR(ahi[k], hi[k], 1e-9) << "axis " << k;
  }
  int wrong = 0;
  for (int i = 0; i < 20000; ++i) {
    double p[3];
    for (int k = 0; k < 3; ++k) {
      p[k] = std::uniform_real_distribution<double>(lo[k], hi[k])(rng);
      if (i % 3 == 0) p[k] = std::round(p[k] / res * 2) * res / 2;  // voxel faces, edges, corners and centres
    }
    for (const eodm::Metric m : {eodm::Metric::L1, eodm::Metric::Euclidean}) {
      const double want = single.distance(p, m), got = atlas.distance(p, m);
      const bool same = (std::isnan(want) && std::isnan(got)) || std::fabs(got - want) <= 1e-9 * std::max(1.0, want);
      if (!same && ++wrong <= 5) ADD_FAILURE() << "at " << p[0] << " " << p[1] << " " << p[2] << ": " << got << " against " << want;
    }
  }
  EXPECT_EQ(wrong, 0);
  // Another resolution is another lattice: refused, naming the scan.
  octomap::OcTree coarse(2 * res);
  paint(coarse, secondPart, true);
  const fs::path c = dir_ / "coarse.bt";
  ASSERT_TRUE(coarse.writeBinary(c.string()));
  const RunResult refused = dir_.eodmc("atlas build " + quote(a) + " " + quote(c) + " -o " + quote(dir_ / "never.atlas") +
                                       " --tile-size 0.8");
  EXPECT_NE(refused.status, 0);
  EXPECT_TRUE(contains(refused.err, c.string())) << refused.err;
  EXPECT_FALSE(fs::exists(dir_ / "never.atlas" / "manifest.eodm-atlas"));
}

// The map's extent is the crop: the occupied voxels' bounding box and the margin. Beyond it, even
// inside the octree's cube, a point is outside.
TEST_F(OctomapInput, PointsBeyondTheCropAreOutside) {
  const double res = 0.1;
  octomap::OcTree tree(res);
  paint(tree, WorldBox{{0.0, 0.0, 0.0}, {1.6, 0.4, 0.2}}, true);
  const fs::path bt = dir_ / "flat.bt";
  ASSERT_TRUE(tree.writeBinary(bt.string()));
  const eodm::Map map = build(bt, "--margin 2");
  const WorldBox e = worldOf(map);
  const double expectLo[3] = {-0.2, -0.2, -0.2}, expectHi[3] = {1.8, 0.6, 0.4};
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(e.lo[a], expectLo[a], 1e-9) << "axis " << a;
    EXPECT_NEAR(e.hi[a], expectHi[a], 1e-9) << "axis " << a;
  }
  const double edge = std::ldexp(map.voxelSize(), map.levels());
  const double above[3] = {0.5, 0.1, e.hi[2] + 0.05}, inside[3] = {0.5, 0.1, e.hi[2]};
  ASSERT_LT(above[2], map.origin()[2] + edge) << "the point must lie in the cube";
  EXPECT_EQ(map.check(above, 0.1), eodm::Status::Outside);
  EXPECT_TRUE(std::isnan(map.distance(above)));
  EXPECT_NEAR(map.distance(inside), 0.2, 1e-9);
  expectMatchesBruteForce(map, occupiedLeaves(tree), 1000, 21);
}

// A .ot keeps every leaf's probability: a stricter threshold drops the weakly occupied box.
TEST_F(OctomapInput, OccupiedThresholdChangesTheAnswer) {
  octomap::OcTree tree(0.05);
  paint(tree, WorldBox{{-0.42, -0.13, 0.07}, {-0.2, 0.1, 0.3}}, true, 6);  // p clamped at 0.97
  paint(tree, WorldBox{{0.11, 0.2, -0.33}, {0.3, 0.38, -0.1}}, true, 1);   // p = 0.7, one hit
  const fs::path ot = dir_ / "probabilities.ot";
  ASSERT_TRUE(tree.write(ot.string()));
  const double weak[3] = {0.2, 0.3, -0.2};

  const eodm::Map lenient = build(ot);
  const std::vector<WorldBox> both = occupiedLeaves(tree);
  expectMatchesBruteForce(lenient, both, 2000, 5);
  EXPECT_EQ(lenient.distance(weak), 0.0);

  RunResult r;
  // The same world as far as both boxes go: without the weak box the default crop would not
  // reach `weak`.
  const eodm::Map strict = build(ot, "--occupied-threshold 0.8 --bbox -0.5 -0.2 -0.4 0.4 0.4 0.35", &r);
  EXPECT_TRUE(contains(r.out, "p >= 0.8")) << r.out;
  tree.setOccupancyThres(0.8);
  const std::vector<WorldBox> strong = occupiedLeaves(tree);
  ASSERT_LT(strong.size(), both.size());
  expectMatchesBruteForce(strict, strong, 2000, 6);
  EXPECT_GT(strict.distance(weak), 0.0);

  // Nothing is that likely: nothing to crop to.
  expectBuildFails(ot, "--occupied-threshold 0.99", "no occupied voxels");
  expectBuildFails(ot, "--occupied-threshold 1", "strictly between 0 and 1");
}

// The compiler library (eodmc/eodmc.hpp) on a tree held in memory: the same bytes as eodmc
// build of that tree's file, the tree left as it was, and the file written atomically.
TEST_F(OctomapInput, InProcessCompileEqualsTheFileBuild) {
  for (const double res : {0.1, 0.137}) {
    SCOPED_TRACE("resolution " + std::to_string(res));
    std::mt19937 rng(static_cast<uint32_t>(res * 1000) + 1);
    octomap::OcTree tree(res);
    for (const WorldBox& b : randomBoxes(res, rng)) paint(tree, b, true);
    paint(tree, WorldBox{{0.11, 0.2, -0.33}, {0.3, 0.38, -0.1}}, true, 1);  // p = 0.7
    tree.prune();
    const fs::path ot = dir_ / "tree.ot";
    ASSERT_TRUE(tree.write(ot.string()));

    for (const std::string& option : {std::string(), std::string("--occupied-threshold 0.8"),
                                      std::string("--unknown occupied")}) {
      SCOPED_TRACE(option);
      eodmc::CompileOptions options;
      if (!option.empty() && option[2] == 'o') options.occupancy.occupiedThreshold = 0.8;
      if (!option.empty() && option[2] == 'u') options.occupancy.unknown = eodmc::UnknownSpace::Occupied;
      const eodmc::AlignedBytes bytes = eodmc::compile(tree, options);
      EXPECT_NEAR(tree.getOccupancyThres(), 0.5, 1e-6) << "compile() changed the tree";
      const fs::path out = dir_ / "from-file.eodm";
      const RunResult r = dir_.eodmc("build " + quote(ot) + " -o " + quote(out) + " " + option);
      ASSERT_EQ(r.status, 0) << r.err;
      const std::string file = eodm::test::slurpFile(out);
      ASSERT_EQ(file.size(), bytes.size());
      const auto differ = std::mismatch(file.begin(), file.end(), reinterpret_cast<const char*>(bytes.data()));
      EXPECT_TRUE(differ.first == file.end()) << "the bytes differ from offset " << (differ.first - file.begin());

      const fs::path written = dir_ / "in-process.eodm";
      eodmc::compileToFile(tree, written.string(), options);
      EXPECT_EQ(eodm::test::slurpFile(written), file);
    }
    const eodmc::AlignedBytes bytes = eodmc::compile(tree);
    const eodm::Map map = eodm::Map::view(bytes.data(), bytes.size());
    expectMatchesBruteForce(map, occupiedLeaves(tree), 1000, 9);
  }
}

// compile() takes any occupancy tree type: a live ColorOcTree gives the bytes its .ot file
// builds into (the file is read through liboctomap's conversion, the tree directly).
TEST_F(OctomapInput, InProcessCompileTakesAColorOcTree) {
  const double res = 0.1;
  std::mt19937 rng(21);
  octomap::ColorOcTree color(res);
  for (const WorldBox& b : randomBoxes(res, rng)) paint(color, b, true);
  paint(color, WorldBox{{0.11, 0.2, -0.33}, {0.3, 0.38, -0.1}}, true, 1);  // p = 0.7
  color.prune();
  for (auto it = color.begin_leafs(); it != color.end_leafs(); ++it) it->setColor(10, 200, 30);
  const fs::path ot = dir_ / "color.ot";
  ASSERT_TRUE(color.write(ot.string()));
  for (const std::string& option : {std::string(), std::string("--occupied-threshold 0.8")}) {
    SCOPED_TRACE(option);
    eodmc::CompileOptions options;
    if (!option.empty()) options.occupancy.occupiedThreshold = 0.8;
    const eodmc::AlignedBytes bytes = eodmc::compile(color, options);
    const fs::path out = dir_ / "color-file.eodm";
    const RunResult r = dir_.eodmc("build " + quote(ot) + " -o " + quote(out) + " " + option);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(eodm::test::slurpFile(out), std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
    const fs::path written = dir_ / "color-in-process.eodm";
    eodmc::compileToFile(color, written.string(), options);
    EXPECT_EQ(eodm::test::slurpFile(written), eodm::test::slurpFile(out));
  }
  const eodmc::AlignedBytes bytes = eodmc::compile(color);
  const eodm::Map map = eodm::Map::view(bytes.data(), bytes.size());
  expectMatchesBruteForce(map, occupiedLeaves(color), 1000, 10);
}

// What the library refuses, each with what was wrong, and a failed write that leaves nothing.
TEST_F(OctomapInput, InProcessCompileRefusesBadInput) {
  auto refuses = [](auto&& input, const std::string& reason) {
    try {
      eodmc::compile(input);
      ADD_FAILURE() << "compiled; expected: " << reason;
    } catch (const eodmc::InputError& e) {
      EXPECT_TRUE(contains(e.what(), reason)) << e.what();
    }
  };
  eodmc::NodeList good;
  good.dimension = 3;
  good.levels = 4;
  good.nodes.push_back({8, 3});  // the 2^3 node at voxel (2, 0, 0): code 8 = 0b001000
  auto with = [&](auto change) {
    eodmc::NodeList l = good;
    change(l);
    return l;
  };
  EXPECT_NO_THROW(eodmc::compile(good));
  refuses(with([](eodmc::NodeList& l) { l.dimension = 4; }), "dimension must be 2 or 3");
  refuses(with([](eodmc::NodeList& l) { l.levels = 17; }), "levels must be between 1 and 16");
  refuses(with([](eodmc::NodeList& l) { l.nodes[0].depth = 5; }), "node 0: depth 5 is outside 0..4");
  refuses(with([](eodmc::NodeList& l) { l.nodes[0].morton = uint64_t{1} << 12; }), "outside the world");
  refuses(with([](eodmc::NodeList& l) { l.nodes[0].morton = 1; }), "not the base voxel");
  refuses(with([](eodmc::NodeList& l) { l.voxelSize = 0; }), "voxel size");
  refuses(with([](eodmc::NodeList& l) { l.voxelSize = 1e-320; }), "voxel size");
  refuses(with([](eodmc::NodeList& l) { l.origin[1] = std::nan(""); }), "origin");
  refuses(with([](eodmc::NodeList& l) { l.extent = eodmc::Extent{{0, 0, 0}, {4, 17, 4}}; }), "extent");

  eodmc::OccupancyGrid grid;
  grid.width = 3, grid.height = 2;
  grid.blocked = {0, 1, 0, 0, 0, 0};
  EXPECT_NO_THROW(eodmc::compile(grid));
  grid.blocked.pop_back();
  refuses(grid, "blocked holds 5 cells, not width x height = 6");
  grid.blocked.push_back(0);
  grid.resolution = -1;
  refuses(grid, "voxel size");

  const fs::path missing = dir_ / "no-such-dir" / "map.eodm";
  EXPECT_THROW(eodmc::compileToFile(good, missing.string()), std::runtime_error);
  EXPECT_FALSE(fs::exists(missing));
  EXPECT_FALSE(fs::exists(missing.parent_path()));
}

// An occupancy grid in memory: rows up, distances exact against its blocked cells.
TEST_F(OctomapInput, InProcessGridMatchesItsCells) {
  std::mt19937 rng(3);
  eodmc::OccupancyGrid grid;
  grid.width = 37, grid.height = 21;
  grid.resolution = 0.05;
  grid.origin[0] = -1.0, grid.origin[1] = 0.5;
  for (int i = 0; i < grid.width * grid.height; ++i) grid.blocked.push_back(rng() % 9 == 0);
  const eodmc::AlignedBytes bytes = eodmc::compile(grid);
  const eodm::Map map = eodm::Map::view(bytes.data(), bytes.size());
  ASSERT_EQ(map.dimension(), 2);
  std::uniform_real_distribution<double> ux(-1.0, -1.0 + 37 * 0.05), uy(0.5, 0.5 + 21 * 0.05);
  for (int q = 0; q < 2000; ++q) {
    const double p[2] = {q % 4 == 0 ? -1.0 + (q % 37) * 0.05 : ux(rng), uy(rng)};  // grid lines too
    double expect = std::numeric_limits<double>::infinity();
    for (int y = 0; y < grid.height; ++y)
      for (int x = 0; x < grid.width; ++x) {
        if (!grid.blocked[y * grid.width + x]) continue;
        const double lo[2] = {-1.0 + x * 0.05, 0.5 + y * 0.05};
        double d = 0;
        for (int a = 0; a < 2; ++a) d += std::max({0.0, lo[a] - p[a], p[a] - (lo[a] + 0.05)});
        expect = std::min(expect, d);
      }
    ASSERT_NEAR(map.distance(p), expect, 1e-9 * std::max(1.0, expect)) << p[0] << " " << p[1];
  }
}

// --bbox crops to the voxels the box touches; leaves partly outside are clipped.
TEST_F(OctomapInput, BboxClipsLeaves) {
  const double res = 0.1;
  octomap::OcTree tree(res);
  std::mt19937 rng(11);
  for (const WorldBox& b : randomBoxes(res, rng)) paint(tree, b, true);
  tree.prune();
  const fs::path bt = dir_ / "crop.bt";
  ASSERT_TRUE(tree.writeBinary(bt.string()));
  const WorldBox crop{{-1.23, -0.77, -0.5}, {0.71, 0.33, 1.04}};
  const eodm::Map map = build(bt, "--bbox -1.23 -0.77 -0.5 0.71 0.33 1.04");
  WorldBox voxels{};
  for (int a = 0; a < 3; ++a)
    voxels.lo[a] = std::floor(crop.lo[a] / res) * res, voxels.hi[a] = std::ceil(crop.hi[a] / res) * res;
  const std::vector<WorldBox> inside = clipped(occupiedLeaves(tree), voxels);
  ASSERT_FALSE(inside.empty());
  ASSERT_LT(inside.size(), occupiedLeaves(tree).size());
  expectMatchesBruteForce(map, inside, 2000, 12);

  expectBuildFails(bt, "--bbox 1 0 0 0 1 1", "--bbox: need xmin < xmax");
  expectBuildFails(bt, "--bbox 1e6 0 0 2e6 1 1", "outside");
  // Inside the key space but past every node of the scan: a map of padding alone.
  expectBuildFails(bt, "--bbox 50 0 0 60 1 1", "--bbox lies wholly outside the scan along x");
  expectBuildFails(bt, "--bbox 0 0 0 1 1 1 --margin 2", "--margin pads the default crop, which --bbox replaces");
}

// convert keeps the world frame in the .lin's eodm-world line: building the .lin gives the map
// the scan gives, in the same world units (only the crop's low margin, which a .lin cannot say,
// becomes part of the extent).
TEST_F(OctomapInput, ConvertedLinKeepsTheWorldFrame) {
  const double res = 0.1;
  octomap::OcTree tree(res);
  std::mt19937 rng(7);
  const std::vector<WorldBox> boxes = randomBoxes(res, rng);
  for (const WorldBox& b : boxes) paint(tree, b, true);
  tree.prune();
  const fs::path bt = dir_ / "frame.bt", lin = dir_ / "frame.lin";
  ASSERT_TRUE(tree.writeBinary(bt.string()));
  const RunResult converted = dir_.eodmc("convert " + quote(bt) + " -o " + quote(lin));
  ASSERT_EQ(converted.status, 0) << converted.err;
  EXPECT_TRUE(contains(eodm::test::slurpFile(lin), "\n# eodm-world: origin ")) << eodm::test::slurpFile(lin);
  const eodm::Map direct = build(bt), viaLin = build(lin);
  EXPECT_EQ(viaLin.voxelSize(), direct.voxelSize());
  for (int a = 0; a < 3; ++a) EXPECT_EQ(viaLin.origin()[a], direct.origin()[a]) << "axis " << a;
  EXPECT_EQ(viaLin.levels(), direct.levels());
  expectMatchesBruteForce(viaLin, occupiedLeaves(tree), 2000, 8);
  // --origin and --resolution still say where a .lin lies, over its world line.
  const eodm::Map moved = build(lin, "--origin 1,2,3 --resolution 0.5");
  EXPECT_EQ(moved.origin()[0], 1.0);
  EXPECT_EQ(moved.voxelSize(), 0.5);
}

TEST_F(OctomapInput, BadFilesFailWithTheFileNamedAndNoOutput) {
  octomap::OcTree tree(0.1);
  paint(tree, WorldBox{{-0.5, -0.5, -0.5}, {0.5, 0.3, 0.2}}, true);
  paint(tree, WorldBox{{0.6, 0.6, 0.6}, {0.9, 0.9, 0.9}}, false);
  const fs::path bt = dir_ / "good.bt", ot = dir_ / "good.ot";
  ASSERT_TRUE(tree.write(ot.string()));
  ASSERT_TRUE(tree.writeBinary(bt.string()));
  const std::string btBytes = eodm::test::slurpFile(bt), otBytes = eodm::test::slurpFile(ot);
  auto write = [&](const std::string& name, const std::string& bytes) {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << bytes;
    return p;
  };
  const size_t btData = btBytes.find("data\n") + 5, otData = otBytes.find("data\n") + 5;

  expectBuildFails(write("half.bt", btBytes.substr(0, btData + (btBytes.size() - btData) / 2)), "", "truncated");
  expectBuildFails(write("cut.bt", btBytes.substr(0, btBytes.size() - 1)), "", "truncated");
  expectBuildFails(write("nodata.bt", btBytes.substr(0, btData)), "", "truncated");
  expectBuildFails(write("half.ot", otBytes.substr(0, otData + (otBytes.size() - otData) / 2)), "", "truncated");
  expectBuildFails(write("cut.ot", otBytes.substr(0, otBytes.size() - 1)), "", "truncated");
  expectBuildFails(write("header.bt", btBytes.substr(0, 40)), "", "no 'data' line");
  std::string wrong = btBytes;
  wrong[2] = 'X';  // "# Xctomap ..."
  expectBuildFails(write("wrong.bt", wrong), "", "not an OctoMap file");
  expectBuildFails(write("text.bt", "just some text\n"), "", "not an OctoMap file");
  expectBuildFails(write("zero.bt", ""), "", "not an OctoMap file");
  std::string bigger = btBytes;
  const size_t size = bigger.find("size ") + 5;
  bigger.replace(size, bigger.find('\n', size) - size, "999");
  expectBuildFails(write("count.bt", bigger), "", "the header declares 999 nodes but the stream holds");
  std::string alien = otBytes;
  alien.replace(alien.find("id OcTree"), 9, "id NoSuchTree");
  expectBuildFails(write("alien.ot", alien), "", "NoSuchTree");
  std::string badRes = btBytes;
  const size_t res = badRes.find("res ") + 4;
  badRes.replace(res, badRes.find('\n', res) - res, "-0.1");
  expectBuildFails(write("res.bt", badRes), "", "resolution");

  octomap::OcTree empty(0.1);
  const fs::path emptyBt = dir_ / "empty.bt", emptyOt = dir_ / "empty.ot";
  ASSERT_TRUE(empty.writeBinary(emptyBt.string()));
  ASSERT_TRUE(empty.write(emptyOt.string()));
  expectBuildFails(emptyBt, "", "empty OctoMap tree");
  expectBuildFails(emptyOt, "", "empty OctoMap tree");
  octomap::OcTree onlyFree(0.1);
  paint(onlyFree, WorldBox{{0, 0, 0}, {0.5, 0.5, 0.5}}, false);
  const fs::path freeBt = dir_ / "free.bt";
  ASSERT_TRUE(onlyFree.writeBinary(freeBt.string()));
  expectBuildFails(freeBt, "", "no occupied voxels");
  expectBuildFails(dir_ / "missing.bt", "", "cannot open");
  expectBuildFails(write("map.xyz", "x"), "", "unknown input format '.xyz'");
}

TEST_F(OctomapInput, OptionsOfOtherFormatsAndMemoryLimit) {
  octomap::OcTree tree(0.1);
  paint(tree, WorldBox{{0, 0, 0}, {0.5, 0.5, 0.5}}, true);
  const fs::path bt = dir_ / "tree.bt";
  ASSERT_TRUE(tree.writeBinary(bt.string()));
  const fs::path lin = dir_ / "map.lin";
  std::ofstream(lin) << "3\n8 8 8\n707 3\n";
  expectBuildFails(bt, "--level-convention height", "--level-convention does not apply");
  expectBuildFails(lin, "--unknown occupied", "--unknown does not apply");
  expectBuildFails(lin, "--bbox 0 0 0 1 1 1", "--bbox does not apply");
  expectBuildFails(bt, "--max-memory 1K", "more than --max-memory 1.0 KiB");
  // Unknown space cut by an unaligned crop splits into O(surface) nodes, millions of them for
  // this one (found by the .bt fuzzer): the budget stops them as they are made.
  // Under the sanitizers the process's own memory passes the cap first, and that refusal is
  // as good: either way, no output and a message naming the file.
  {
    const fs::path out = dir_ / "never.eodm";
    const RunResult r = dir_.eodmc("build " + quote(bt) + " -o " + quote(out) +
                                   " --unknown occupied --bbox -50.03 -50.03 -50.03 50.07 50.07 50.07 --max-memory 64M");
    EXPECT_NE(r.status, 0);
    EXPECT_TRUE(contains(r.err, bt.string())) << r.err;
    EXPECT_TRUE(contains(r.err, "the crop makes more than 65536 black nodes") ||
                contains(r.err, "more than --max-memory 64.0 MiB"))
        << r.err;
    EXPECT_FALSE(fs::exists(out));
  }
  const RunResult badUnit = dir_.eodmc("build " + quote(bt) + " -o " + quote(dir_ / "x.eodm") + " --max-memory 12Q");
  EXPECT_NE(badUnit.status, 0);
  EXPECT_TRUE(contains(badUnit.err, "--max-memory '12Q': unknown unit")) << badUnit.err;
  build(bt, "--max-memory 1G");
  build(bt, "--max-memory 0");  // no limit
  const eodm::Map voxels = build(lin);  // .lin keeps voxel units
  EXPECT_EQ(voxels.voxelSize(), 1.0);
  EXPECT_EQ(voxels.origin()[0], 0.0);
}

// ---------------------------------------------------------------------------------------------
// The real maps of ../shared/maps/octomap/.

const fs::path kSharedOctomap = fs::path(EODM_SHARED_DIR) / "maps" / "octomap";

// Files with fewer tree nodes than this run in the main suite; the others are labelled
// "large" (see tests/CMakeLists.txt): each takes from tens of seconds to minutes to compile.
constexpr uint64_t kLargeNodes = 20000;

uint64_t headerNodes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  for (std::string token; in >> token && token != "data";)
    if (token == "size" && in >> token) return std::stoull(token);
  return 0;
}

std::vector<std::string> sharedMaps(bool large) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(kSharedOctomap, ec)) {
    const std::string ext = e.path().extension().string();
    if ((ext == ".bt" || ext == ".ot") && (headerNodes(e.path()) >= kLargeNodes) == large)
      names.push_back(e.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

// The occupied leaves in a bucket grid, for an oracle over only the leaves that can matter.
class LeafBuckets {
 public:
  LeafBuckets(std::vector<WorldBox> leaves, double cell) : leaves_(std::move(leaves)), cell_(cell) {
    for (int a = 0; a < 3; ++a) lo_[a] = std::numeric_limits<double>::infinity();
    for (const WorldBox& b : leaves_)
      for (int a = 0; a < 3; ++a) lo_[a] = std::min(lo_[a], b.lo[a]);
    for (uint32_t i = 0; i < leaves_.size(); ++i) {
      int64_t c0[3], c1[3];
      for (int a = 0; a < 3; ++a) c0[a] = cellOf(leaves_[i].lo[a], a), c1[a] = cellOf(leaves_[i].hi[a], a);
      for (int64_t x = c0[0]; x <= c1[0]; ++x)
        for (int64_t y = c0[1]; y <= c1[1]; ++y)
          for (int64_t z = c0[2]; z <= c1[2]; ++z) buckets_[key(x, y, z)].push_back(i);
      for (int a = 0; a < 3; ++a) maxCell_[a] = std::max(maxCell_[a], c1[a]);
    }
  }

  // The least distance from p to a leaf within L1 distance `radius` (+inf if there is none).
  double nearestWithin(const double* p, double radius) const {
    int64_t c0[3], c1[3];
    for (int a = 0; a < 3; ++a) {
      c0[a] = std::max<int64_t>(0, cellOf(p[a] - radius, a));
      c1[a] = std::min(maxCell_[a], cellOf(p[a] + radius, a));
    }
    double best = std::numeric_limits<double>::infinity();
    for (int64_t x = c0[0]; x <= c1[0]; ++x)
      for (int64_t y = c0[1]; y <= c1[1]; ++y)
        for (int64_t z = c0[2]; z <= c1[2]; ++z) {
          const auto it = buckets_.find(key(x, y, z));
          if (it == buckets_.end()) continue;
          for (uint32_t i : it->second) best = std::min(best, l1ToBox(p, leaves_[i]));
        }
    return best <= radius ? best : std::numeric_limits<double>::infinity();
  }

  const std::vector<WorldBox>& leaves() const { return leaves_; }

 private:
  int64_t cellOf(double v, int a) const { return static_cast<int64_t>(std::floor((v - lo_[a]) / cell_)); }
  static uint64_t key(int64_t x, int64_t y, int64_t z) {
    return (static_cast<uint64_t>(x) << 42) | (static_cast<uint64_t>(y) << 21) | static_cast<uint64_t>(z);
  }

  std::vector<WorldBox> leaves_;
  double cell_;
  double lo_[3];
  int64_t maxCell_[3] = {0, 0, 0};
  std::unordered_map<uint64_t, std::vector<uint32_t>> buckets_;
};

std::vector<WorldBox> fileLeaves(const fs::path& file) {
  if (file.extension() == ".bt") {
    octomap::OcTree tree(0.1);
    EXPECT_TRUE(tree.readBinary(file.string()));
    return occupiedLeaves(tree);
  }
  std::unique_ptr<octomap::AbstractOcTree> any(octomap::AbstractOcTree::read(file.string()));
  if (auto* t = dynamic_cast<octomap::OcTree*>(any.get())) return occupiedLeaves(*t);
  if (auto* t = dynamic_cast<octomap::ColorOcTree*>(any.get())) return occupiedLeaves(*t);
  ADD_FAILURE() << file << ": a tree type this test does not know";
  return {};
}

void checkSharedMap(const std::string& name) {
  const fs::path file = kSharedOctomap / name;
  ScratchDir dir;
  const fs::path out = dir / "map.eodm";
  const RunResult r = dir.eodmc("build " + quote(file) + " -o " + quote(out));
  ASSERT_EQ(r.status, 0) << r.err;
  // Sound as well as exact: the full check too (every node reached once by the index, every
  // reference inside its table, every checksum).
  eodm::OpenOptions full;
  full.verify = eodm::Verify::Full;
  ASSERT_NO_THROW(eodm::Map::open(out, full));
  // ... and equal, byte for byte, to the rebuild from its own boxes.
  const RunResult verify = dir.eodmc("verify " + quote(out));
  ASSERT_EQ(verify.status, 0) << verify.out << verify.err;
  EXPECT_TRUE(contains(verify.out, "rebuild     ok")) << verify.out;
  const eodm::Map map = eodm::Map::open(out);
  const LeafBuckets buckets(fileLeaves(file), 16 * map.voxelSize());
  ASSERT_FALSE(buckets.leaves().empty());

  // Points in the occupied leaves' bounding box (the map's own world can be up to twice as
  // wide, all of it far from everything) and near random leaves.
  WorldBox box{};
  for (int a = 0; a < 3; ++a) box.lo[a] = std::numeric_limits<double>::infinity(), box.hi[a] = -box.lo[a];
  for (const WorldBox& b : buckets.leaves())
    for (int a = 0; a < 3; ++a) box.lo[a] = std::min(box.lo[a], b.lo[a]), box.hi[a] = std::max(box.hi[a], b.hi[a]);
  std::mt19937 rng(21);
  const std::vector<std::array<double, 3>> pts = queryPoints(box, buckets.leaves(), map.voxelSize(), 2000, rng);
  // Every leaf that can be nearest lies within the map's own answer (plus a voxel, so that a
  // wrong answer too small or too large shows).
  expectMatches(map, pts,
                [&](const double* p, double got) { return buckets.nearestWithin(p, got + map.voxelSize()); }, rng);
}

class SharedOctomap : public ::testing::TestWithParam<std::string> {};
class LargeSharedOctomap : public ::testing::TestWithParam<std::string> {};

TEST(SharedOctomapFiles, ArePresent) {
  if (!fs::exists(kSharedOctomap)) GTEST_SKIP() << kSharedOctomap << " is absent: the real OctoMap files are not tested";
  EXPECT_FALSE(sharedMaps(false).empty() && sharedMaps(true).empty()) << "no .bt/.ot file in " << kSharedOctomap;
}

TEST_P(SharedOctomap, CompilesAndMatchesTheOracle) { checkSharedMap(GetParam()); }
TEST_P(LargeSharedOctomap, CompilesAndMatchesTheOracle) { checkSharedMap(GetParam()); }

std::string fileTestName(const ::testing::TestParamInfo<std::string>& info) {
  std::string name = info.param;
  for (char& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return name;
}

INSTANTIATE_TEST_SUITE_P(Files, SharedOctomap, ::testing::ValuesIn(sharedMaps(false)), fileTestName);
INSTANTIATE_TEST_SUITE_P(Files, LargeSharedOctomap, ::testing::ValuesIn(sharedMaps(true)), fileTestName);
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(SharedOctomap);
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(LargeSharedOctomap);

}  // namespace
