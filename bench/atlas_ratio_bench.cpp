// What an atlas costs against the single map of its source (docs/atlas.md, "Speed"): the same
// uniform points asked of both in the same process, distance() and collides() in L1 and
// Euclidean, the two measured in turn round by round; and the first-touch cost, a query that
// maps its tile (opened, size and header checked, and hashed unless --no-hash).
//
//   build/bench/eodm_atlas_ratio_bench MAP.eodm ATLAS_DIR... [--points N] [--rounds R] [--radius M]
// MAP.eodm is the single map of the atlases' source. Prints, per atlas, each query kind's median
// ns per query over the rounds (default 200000 points, 7 rounds, radius 0.2 world units) for the
// single map and the atlas, and their ratio; then the median first touch per tile.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "eodm/atlas.hpp"
#include "eodm/eodm.hpp"

namespace {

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
    struct Kind {
      const char* name;
      std::function<double(const eodm::Map&, const double*)> single;
      std::function<double(const eodm::Atlas&, const double*)> tiled;
    };
    const eodm::Metric L1 = eodm::Metric::L1, L2 = eodm::Metric::Euclidean;
    const std::vector<Kind> kinds = {
        {"distance, L1", [&](const eodm::Map& m, const double* p) { return m.distance(p, L1); },
         [&](const eodm::Atlas& a, const double* p) { return a.distance(p, L1); }},
        {"distance, Euclidean", [&](const eodm::Map& m, const double* p) { return m.distance(p, L2); },
         [&](const eodm::Atlas& a, const double* p) { return a.distance(p, L2); }},
        {"collides, L1", [&](const eodm::Map& m, const double* p) { return double(m.collides(p, radius, L1)); },
         [&](const eodm::Atlas& a, const double* p) { return double(a.collides(p, radius, L1)); }},
        {"collides, Euclidean", [&](const eodm::Map& m, const double* p) { return double(m.collides(p, radius, L2)); },
         [&](const eodm::Atlas& a, const double* p) { return double(a.collides(p, radius, L2)); }},
    };
    volatile double sink = 0;
    for (size_t i = 0; i < n; ++i) sink = sink + atlas.distance(&points[i * d]);  // warm: every tile touched
    std::printf("%s: %zu tiles, %zu uniform points, radius %g, %d rounds\n", dir.c_str(), atlas.tileCount(), n, radius, rounds);
    std::printf("  %-20s %12s %12s %8s\n", "query", "single ns", "atlas ns", "ratio");
    for (const Kind& kind : kinds) {
      std::vector<double> single, tiled;
      for (int r = 0; r < rounds; ++r) {
        double s = 0;
        auto t0 = Clock::now();
        for (size_t i = 0; i < n; ++i) s += kind.single(map, &points[i * d]);
        single.push_back(nsSince(t0) / n);
        t0 = Clock::now();
        for (size_t i = 0; i < n; ++i) s += kind.tiled(atlas, &points[i * d]);
        tiled.push_back(nsSince(t0) / n);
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
