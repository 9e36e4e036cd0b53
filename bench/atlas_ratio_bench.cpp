// What an atlas costs against the single map of its source (docs/atlas.md, "Speed"): the same
// uniform points asked of both in the same process, distance(), collides(), signedDistance()
// (also at points inside obstacles), gradient() and firstContact() of segments 0.5 world units
// long, the two measured in turn round by round; and the first-touch cost, a query that
// maps its tile (opened, size and header checked, and hashed unless --no-hash).
//
//   build/bench/eodm_atlas_ratio_bench MAP.eodm ATLAS_DIR... [--points N] [--rounds R] [--radius M]
// MAP.eodm is the single map of the atlases' source. Prints, per atlas, each query kind's median
// ns per query over the rounds (default 200000 points, 7 rounds, radius 0.2 world units) for the
// single map and the atlas, and their ratio; the share of the points whose own tile cannot
// decide the distance alone (its answer reaches past the tile's reach, so neighbours are asked);
// then the median first touch per tile.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "eodm/atlas.hpp"
#include "eodm/atlas_format.hpp"
#include "eodm/eodm.hpp"

namespace {

// The share of `points` whose tile's own distance reaches a face of its reach that is not the
// world's edge (docs/atlas.md, "Speed"): where the atlas asks the neighbours.
double undecidedShare(const eodm::Atlas& atlas, const std::vector<double>& points, eodm::Metric metric) {
  const eodm::format::AtlasHeader& h = atlas.header();
  const int d = atlas.dimension();
  const int64_t edge = int64_t{1} << h.tileLevels, world = int64_t{1} << h.levels;
  const size_t n = points.size() / d;
  size_t undecided = 0;
  for (size_t i = 0; i < n; ++i) {
    const double* p = &points[i * d];
    size_t tile = 0;
    double v[3], room = INFINITY;
    int64_t cell[3];
    for (int a = d - 1; a >= 0; --a) {
      v[a] = (p[a] - h.origin[a]) / h.voxelSize;
      const int64_t voxel = std::min<int64_t>(static_cast<int64_t>(v[a]), h.extentHi[a] - 1);
      cell[a] = voxel / edge - h.tileLo[a];
      tile = tile * h.tileDims[a] + static_cast<size_t>(cell[a]);
    }
    for (int a = 0; a < d; ++a) {
      const int64_t t = cell[a] + h.tileLo[a];
      const int64_t lo = cell[a] == 0 ? 0 : t * edge - h.halo, hi = cell[a] + 1 == h.tileDims[a] ? world : (t + 1) * edge + h.halo;
      if (lo > 0) room = std::min(room, v[a] - static_cast<double>(lo));
      if (hi < world) room = std::min(room, static_cast<double>(hi) - v[a]);
    }
    undecided += atlas.tileMap(tile).distance(p, metric) / h.voxelSize >= room;
  }
  return n ? static_cast<double>(undecided) / static_cast<double>(n) : 0.0;
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

using Clock = std::chrono::steady_clock;

double nsSince(Clock::time_point t0) { return std::chrono::duration<double, std::nano>(Clock::now() - t0).count(); }

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> paths;
  size_t n = 200000;
  int rounds = 7;
  double radius = 0.2;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--points" && i + 1 < argc) n = std::strtoul(argv[++i], nullptr, 10);
    else if (a == "--rounds" && i + 1 < argc) rounds = std::max(1, std::atoi(argv[++i]));
    else if (a == "--radius" && i + 1 < argc) radius = std::strtod(argv[++i], nullptr);
    else paths.push_back(a);
  }
  if (paths.size() < 2) {
    std::fprintf(stderr, "usage: %s MAP.eodm ATLAS_DIR... [--points N] [--rounds R] [--radius M]\n", argv[0]);
    return 2;
  }
  const eodm::Map map = eodm::Map::open(paths[0]);
  for (size_t k = 1; k < paths.size(); ++k) {
    const std::string& dir = paths[k];
    const eodm::Atlas atlas = eodm::Atlas::open(dir);
    const int d = atlas.dimension();
    double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
    atlas.extent(lo, hi);
    std::mt19937 rng(1);
    std::vector<double> points(n * d), radii(n, radius);
    for (size_t i = 0; i < n * d; ++i) points[i] = std::uniform_real_distribution<double>(lo[i % d], hi[i % d])(rng);
    // Points inside obstacles (of a larger uniform draw), where the signed distance searches
    // for free space, and segments of 0.5 world units from the uniform points.
    std::vector<double> inside, ends(n * d);
    for (size_t tries = 0; inside.size() < n * d && tries < 50 * n; ++tries) {
      double p[3];
      for (int a = 0; a < d; ++a) p[a] = std::uniform_real_distribution<double>(lo[a], hi[a])(rng);
      if (map.distance(p) == 0) inside.insert(inside.end(), p, p + d);
    }
    for (size_t i = 0; i < n; ++i) {
      double dir[3], norm = 0;
      for (int a = 0; a < d; ++a) dir[a] = std::normal_distribution<double>()(rng), norm += dir[a] * dir[a];
      for (int a = 0; a < d; ++a) ends[i * d + a] = points[i * d + a] + 0.5 * dir[a] / std::sqrt(norm);
    }
    struct Kind {
      const char* name;
      const std::vector<double>* at;  // the points it is asked at
      std::function<double(const eodm::Map&, size_t)> single;
      std::function<double(const eodm::Atlas&, size_t)> tiled;
    };
    const eodm::Metric L1 = eodm::Metric::L1, L2 = eodm::Metric::Euclidean;
    auto P = [&](size_t i) { return &points[i * d]; };
    auto I = [&](size_t i) { return &inside[i * d]; };
    auto E = [&](size_t i) { return &ends[i * d]; };
    double g[3];
    const std::vector<Kind> kinds = {
        {"distance, L1", &points, [&](const eodm::Map& m, size_t i) { return m.distance(P(i), L1); },
         [&](const eodm::Atlas& a, size_t i) { return a.distance(P(i), L1); }},
        {"distance, Euclidean", &points, [&](const eodm::Map& m, size_t i) { return m.distance(P(i), L2); },
         [&](const eodm::Atlas& a, size_t i) { return a.distance(P(i), L2); }},
        {"collides, L1", &points, [&](const eodm::Map& m, size_t i) { return double(m.collides(P(i), radius, L1)); },
         [&](const eodm::Atlas& a, size_t i) { return double(a.collides(P(i), radius, L1)); }},
        {"collides, Euclidean", &points, [&](const eodm::Map& m, size_t i) { return double(m.collides(P(i), radius, L2)); },
         [&](const eodm::Atlas& a, size_t i) { return double(a.collides(P(i), radius, L2)); }},
        {"signed, L1", &points, [&](const eodm::Map& m, size_t i) { return m.signedDistance(P(i), L1); },
         [&](const eodm::Atlas& a, size_t i) { return a.signedDistance(P(i), L1); }},
        {"signed, Euclidean", &points, [&](const eodm::Map& m, size_t i) { return m.signedDistance(P(i), L2); },
         [&](const eodm::Atlas& a, size_t i) { return a.signedDistance(P(i), L2); }},
        {"signed inside, L1", &inside, [&](const eodm::Map& m, size_t i) { return m.signedDistance(I(i), L1); },
         [&](const eodm::Atlas& a, size_t i) { return a.signedDistance(I(i), L1); }},
        {"signed inside, Eucl.", &inside, [&](const eodm::Map& m, size_t i) { return m.signedDistance(I(i), L2); },
         [&](const eodm::Atlas& a, size_t i) { return a.signedDistance(I(i), L2); }},
        {"gradient, Euclidean", &points, [&](const eodm::Map& m, size_t i) { return double(m.gradient(P(i), L2, g)); },
         [&](const eodm::Atlas& a, size_t i) { return double(a.gradient(P(i), L2, g)); }},
        {"motion 0.5, L1", &points, [&](const eodm::Map& m, size_t i) { return m.firstContact(P(i), E(i), radius, L1).t; },
         [&](const eodm::Atlas& a, size_t i) { return a.firstContact(P(i), E(i), radius, L1).t; }},
        {"motion 0.5, Eucl.", &points, [&](const eodm::Map& m, size_t i) { return m.firstContact(P(i), E(i), radius, L2).t; },
         [&](const eodm::Atlas& a, size_t i) { return a.firstContact(P(i), E(i), radius, L2).t; }},
    };
    volatile double sink = 0;
    for (size_t i = 0; i < n; ++i) sink = sink + atlas.distance(&points[i * d]);  // warm: every tile touched
    std::printf("%s: %zu tiles, %zu uniform points, radius %g, %d rounds\n", dir.c_str(), atlas.tileCount(), n, radius, rounds);
    std::printf("  points whose tile cannot decide the distance alone: L1 %.1f %%, Euclidean %.1f %%\n",
                100 * undecidedShare(atlas, points, L1), 100 * undecidedShare(atlas, points, L2));
    std::printf("  %-20s %12s %12s %8s\n", "query", "single ns", "atlas ns", "ratio");
    for (const Kind& kind : kinds) {
      std::vector<double> single, tiled;
      const size_t count = kind.at->size() / d;
      if (count == 0) continue;
      for (int r = 0; r < rounds; ++r) {
        double s = 0;
        auto t0 = Clock::now();
        for (size_t i = 0; i < count; ++i) s += kind.single(map, i);
        single.push_back(nsSince(t0) / count);
        t0 = Clock::now();
        for (size_t i = 0; i < count; ++i) s += kind.tiled(atlas, i);
        tiled.push_back(nsSince(t0) / count);
        sink = sink + s;
      }
      std::printf("  %-20s %12.1f %12.1f %7.2fx\n", kind.name, median(single), median(tiled), median(tiled) / median(single));
    }
    // First touch: a fresh Atlas per round, each tile's first query timed, then a second one.
    for (const bool hash : {true, false}) {
      std::vector<double> first, again;
      eodm::AtlasOptions o;
      o.checkTileHashes = hash;
      for (int r = 0; r < std::min(rounds, 3); ++r) {
        const eodm::Atlas fresh = eodm::Atlas::open(dir, o);
        for (size_t t = 0; t < fresh.tileCount(); ++t) {
          auto t0 = Clock::now();
          const eodm::Map& tile = fresh.tileMap(t);
          first.push_back(nsSince(t0));
          t0 = Clock::now();
          sink = sink + fresh.tileMap(t).byteSize() + tile.dimension();
          again.push_back(nsSince(t0));
        }
      }
      std::printf("  first touch of a tile (%s): median %.1f us, then %.0f ns\n", hash ? "hash checked" : "--no hash",
                  median(first) / 1000, median(again));
    }
  }
  return 0;
}
