// BinaryOctree (compiler/src/binary_octree.hpp) against the tree liboctomap's readBinary builds
// from the same .bt bytes: the same nodes in the same places, the same log-odds at every node,
// the same size, threshold and metric bounds; on random trees the library writes, and on the
// bundled and shared scans.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <sstream>
#include <string>

#include "binary_octree.hpp"
#include "eodmc/occupancy_tree_view.hpp"
#include "octomap_file.hpp"

#ifndef EODM_SHARED_DIR
#error "EODM_SHARED_DIR must name the shared data directory (it may be absent)"
#endif
#ifndef EODM_SAMPLES_DIR
#error "EODM_SAMPLES_DIR must name maps/samples"
#endif

namespace {

namespace fs = std::filesystem;

// Every node of `a` and `b` in the same place with the same value; the count of nodes seen.
size_t compareNodes(const eodmc::OccupancyTreeView& a, eodmc::OccupancyTreeView::Node na,
                    const eodmc::OccupancyTreeView& b, eodmc::OccupancyTreeView::Node nb) {
  EXPECT_EQ(a.logOdds(na), b.logOdds(nb));
  EXPECT_EQ(a.hasChildren(na), b.hasChildren(nb));
  size_t seen = 1;
  for (unsigned i = 0; i < 8; ++i) {
    const auto ca = a.child(na, i), cb = b.child(nb, i);
    EXPECT_EQ(ca == nullptr, cb == nullptr) << "child " << i;
    if (ca && cb) seen += compareNodes(a, ca, b, cb);
  }
  return seen;
}

void expectSameTree(const std::string& bytes, const std::string& name, std::optional<double> threshold = {}) {
  SCOPED_TRACE(name);
  const eodmc::OctomapFile file = eodmc::parseOctomapFile(bytes, name);
  ASSERT_TRUE(file.walked);
  octomap::OcTree library(file.resolution);
  std::istringstream in(bytes);
  ASSERT_TRUE(library.readBinary(in));
  if (threshold) library.setOccupancyThres(*threshold);
  const eodmc::OccupancyTreeAdapter<octomap::OcTree> theirs(library);
  const eodmc::BinaryOctree ours(file, threshold);
  EXPECT_EQ(ours.treeType(), theirs.treeType());
  EXPECT_EQ(ours.resolution(), theirs.resolution());
  EXPECT_EQ(ours.size(), theirs.size());
  EXPECT_EQ(ours.occupancyThreshold(), theirs.occupancyThreshold());
  EXPECT_EQ(ours.occupancyThresholdLogOdds(), theirs.occupancyThresholdLogOdds());
  for (const uint16_t key : {0, 1, 32767, 32768, 40000, 65535}) EXPECT_EQ(ours.keyToCoord(key), theirs.keyToCoord(key));
  double lo[3], hi[3], tlo[3], thi[3];
  ours.metricBounds(lo, hi);
  theirs.metricBounds(tlo, thi);
  for (int a = 0; a < 3; ++a) {
    EXPECT_EQ(lo[a], tlo[a]);
    EXPECT_EQ(hi[a], thi[a]);
  }
  ASSERT_EQ(ours.root() == nullptr, theirs.root() == nullptr);
  if (ours.root()) EXPECT_EQ(compareNodes(ours, ours.root(), theirs, theirs.root()), theirs.size());
}

TEST(BinaryOctree, EqualsTheLibrarysTreeOnRandomTrees) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 40; ++trial) {
    const double resolution = std::uniform_real_distribution<double>(0.01, 0.5)(rng);
    octomap::OcTree tree(resolution);
    const int points = std::uniform_int_distribution<int>(0, 3000)(rng);
    const double spread = std::uniform_real_distribution<double>(0.5, 40)(rng);
    std::uniform_real_distribution<double> at(-spread, spread);
    for (int k = 0; k < points; ++k)
      tree.updateNode(octomap::point3d(at(rng), at(rng), at(rng) / 4), rng() % 3 != 0);
    if (trial % 2) tree.prune();
    std::ostringstream out;
    tree.writeBinary(out);
    expectSameTree(out.str(), "random tree " + std::to_string(trial), trial % 3 ? std::nullopt : std::optional<double>(0.3));
  }
}

TEST(BinaryOctree, EqualsTheLibrarysTreeOnRealScans) {
  std::vector<fs::path> files{fs::path(EODM_SAMPLES_DIR) / "geb079.bt"};
  const fs::path shared = fs::path(EODM_SHARED_DIR) / "maps" / "octomap";
  std::error_code ec;
  if (!fs::exists(shared)) std::printf("%s is absent: only the bundled scan is read\n", shared.c_str());
  for (const auto& e : fs::directory_iterator(shared, ec))
    if (e.path().extension() == ".bt") files.push_back(e.path());
  for (const fs::path& f : files) {
    std::ifstream in(f, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), {});
    expectSameTree(bytes, f.string());
  }
}

}  // namespace
