// A compiled scan against OctoMap's own tree of it, side by side in one process: the memory
// (OcTree::memoryUsage() against the .eodm file) and the time of OctoMap's point lookup
// (OcTree::search + isNodeOccupied) against EODM's collides(p, 2 x resolution), distance(p) and
// closest(p), at the same uniform points in the scan's occupied bounding box, in world units.
//
//   build/bench/eodm_octomap_query_bench MAP.eodm SCAN.bt|SCAN.ot [points]
// Prints one row of bench/real_maps.sh's table: ns per query, medians of 7 passes taken in turns.
#include <octomap/AbstractOcTree.h>
#include <octomap/ColorOcTree.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "dependent_reads.hpp"
#include "eodm/eodm.hpp"

namespace {

using Point = std::array<double, 3>;

// ns per query of one pass of f over the points.
template <class F>
double passNs(const std::vector<Point>& pts, F&& f) {
  size_t sink = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (const auto& p : pts) sink += f(p);
  const double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count();
  if (sink == 0xFFFFFFFF) std::fprintf(stderr, "(%zu)\n", sink);  // keeps the work observable
  return ns / pts.size();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

template <class Tree>
int run(const char* mapPath, const char* scanPath, const Tree& tree, size_t count) {
  const eodm::Map map = eodm::Map::open(mapPath);
  // The occupied bounding box, in world units.
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const double h = 0.5 * it.getSize();
    const octomap::point3d c = it.getCoordinate();
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], c(a) - h), hi[a] = std::max(hi[a], c(a) + h);
  }
  std::mt19937 rng(1);
  std::vector<Point> pts(count);
  for (auto& p : pts)
    for (int a = 0; a < 3; ++a) p[a] = std::uniform_real_distribution<double>(lo[a], hi[a])(rng);
  const double r = 2 * map.voxelSize();
  // The methods take turns, pass by pass, so that a slow spell of the shared machine falls on
  // all of them alike; each figure is the median of its passes.
  constexpr int kPasses = 7;
  std::vector<double> searchNs, collidesNs, distanceNs, closestNs, batchNs, readNs;
  // One dependent read in memory as large as the map: what each link of a query's chain of
  // reads costs on this machine, beside what OctoMap's lookup costs in all.
  eodm_bench::DependentReads reads(map.byteSize());
  constexpr size_t kBatch = 64;
  std::vector<double> flat, batchOut(pts.size());
  for (const Point& p : pts) flat.insert(flat.end(), p.begin(), p.end());
  for (int pass = 0; pass < kPasses; ++pass) {
    searchNs.push_back(passNs(pts, [&](const Point& p) {
      const auto* n = tree.search(p[0], p[1], p[2]);
      return n != nullptr && tree.isNodeOccupied(n);
    }));
    collidesNs.push_back(passNs(pts, [&](const Point& p) { return map.collides(p.data(), r); }));
    distanceNs.push_back(passNs(pts, [&](const Point& p) { return map.distance(p.data()) < r; }));
    closestNs.push_back(passNs(pts, [&](const Point& p) { return map.closest(p.data()).depth; }));
    // The same distances asked 64 at a time, a planner's motion samples or robot spheres: the
    // batch call overlaps the queries' memory reads.
    const auto start = std::chrono::steady_clock::now();
    for (size_t i = 0; i < pts.size(); i += kBatch)
      map.distance(flat.data() + 3 * i, std::min(kBatch, pts.size() - i), batchOut.data() + i);
    batchNs.push_back(std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - start).count() /
                      static_cast<double>(pts.size()));
    readNs.push_back(reads.passNs(pts.size()));
  }
  const double search = median(searchNs), collides = median(collidesNs), distance = median(distanceNs),
               closest = median(closestNs), batch = median(batchNs), read = median(readNs);
  const double octomapBytes = static_cast<double>(tree.memoryUsage());
  std::string name = scanPath;
  name = name.substr(name.find_last_of('/') + 1);
  // | scan | .eodm | memoryUsage | ratio | search | collides | ratio | distance | ratio | batch | ratio |
  // closest | ratio | dependent read |
  std::printf("| %s | %.2f MB | %.2f MB | %.2f | %.0f | %.0f | %.2f | %.0f | %.2f | %.0f | %.2f | %.0f | %.2f | %.0f |\n",
              name.c_str(), map.byteSize() / 1e6, octomapBytes / 1e6, map.byteSize() / octomapBytes, search, collides,
              collides / search, distance, distance / search, batch, batch / search, closest, closest / distance, read);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3 && argc != 4) {
    std::fprintf(stderr, "usage: %s MAP.eodm SCAN.bt|SCAN.ot [points]\n", argv[0]);
    return 2;
  }
  const size_t count = argc == 4 ? std::strtoul(argv[3], nullptr, 10) : 200000;
  const std::string scan = argv[2];
  if (scan.size() > 3 && scan.compare(scan.size() - 3, 3, ".bt") == 0) {
    octomap::OcTree tree(0.1);
    if (!tree.readBinary(scan)) return 1;
    return run(argv[1], argv[2], tree, count);
  }
  std::unique_ptr<octomap::AbstractOcTree> tree(octomap::AbstractOcTree::read(scan));
  if (auto* t = dynamic_cast<octomap::OcTree*>(tree.get())) return run(argv[1], argv[2], *t, count);
  if (auto* t = dynamic_cast<octomap::ColorOcTree*>(tree.get())) return run(argv[1], argv[2], *t, count);
  std::fprintf(stderr, "%s: not an OcTree or ColorOcTree\n", argv[2]);
  return 1;
}
