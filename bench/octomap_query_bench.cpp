// OctoMap's point lookup against EODM's collision check on the same map and the same points
// (issue #3): OcTree::search (is the point's voxel occupied?) next to Map::collides with r = 0
// (the same question) and with r = 2 voxels (what a sphere-robot planner asks, which OctoMap
// cannot answer with one lookup).
//
//   build/bench/eodm_octomap_query_bench MAP.eodm SCAN.bt
// 1,000,000 uniform points in the map's world box; median of 5 passes, ns per query.
#include <octomap/OcTree.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "eodm/eodm.hpp"

namespace {

template <class F>
double medianNs(const std::vector<std::array<double, 3>>& pts, F&& f) {
  std::vector<double> runs;
  size_t sink = 0;
  for (int r = 0; r < 5; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    for (const auto& p : pts) sink += f(p);
    runs.push_back(std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() / pts.size());
  }
  std::sort(runs.begin(), runs.end());
  std::fprintf(stderr, "(%zu)\n", sink);
  return runs[2];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s MAP.eodm SCAN.bt\n", argv[0]);
    return 2;
  }
  const eodm::Map map = eodm::Map::open(argv[1]);
  octomap::OcTree tree(0.1);
  if (!tree.readBinary(argv[2])) return 1;
  const double extent = map.voxelSize() * std::ldexp(1.0, map.levels());
  std::mt19937 rng(1);
  std::vector<std::array<double, 3>> pts(1000000);
  for (auto& p : pts)
    for (int a = 0; a < 3; ++a) p[a] = map.origin()[a] + std::uniform_real_distribution<double>(0, extent)(rng);
  const double r2 = 2 * map.voxelSize();
  const double search = medianNs(pts, [&](const std::array<double, 3>& p) {
    const octomap::OcTreeNode* n = tree.search(p[0], p[1], p[2]);
    return n != nullptr && tree.isNodeOccupied(n);
  });
  const double point = medianNs(pts, [&](const std::array<double, 3>& p) { return map.collides(p.data(), 0.0); });
  const double sphere = medianNs(pts, [&](const std::array<double, 3>& p) { return map.collides(p.data(), r2); });
  std::printf("%s: OcTree::search %.1f ns, Map::collides(r=0) %.1f ns, Map::collides(r=2 voxels) %.1f ns\n", argv[2],
              search, point, sphere);
  return 0;
}
