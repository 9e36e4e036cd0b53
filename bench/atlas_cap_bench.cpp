// What the cap on mapped bytes costs a query (AtlasOptions::maxMappedBytes, docs/atlas.md,
// "Threads"): distance() of the single map, of the atlas without a cap, under a cap every tile
// fits in (the pins alone), and under caps of a half and a tenth of the tiles' bytes (tiles
// unmapped and mapped again), measured round by round in turn on the same points: uniform ones,
// and a robot's walk (steps of at most 2.5 voxels along each axis, reflected at the extent).
//
//   build/bench/eodm_atlas_cap_bench ATLAS_DIR MAP.eodm [points] [rounds] [threads]
// MAP.eodm is the single map of the atlas's source. Prints each configuration's median ns per
// query over the rounds (default 200000 points, 7 rounds, 1 thread) and its ratio to the atlas
// without a cap.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "eodm/atlas.hpp"
#include "eodm/atlas_format.hpp"
#include "eodm/eodm.hpp"

namespace {

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s ATLAS_DIR MAP.eodm [points] [rounds] [threads]\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  const size_t n = argc > 3 ? std::strtoul(argv[3], nullptr, 10) : 200000;
  const int rounds = argc > 4 ? std::atoi(argv[4]) : 7;
  const int threads = argc > 5 ? std::max(1, std::atoi(argv[5])) : 1;
  const eodm::Map map = eodm::Map::open(argv[2]);
  const eodm::Atlas probe = eodm::Atlas::open(dir);
  uint64_t total = 0;
  for (size_t i = 0; i < probe.tileCount(); ++i) total += probe.tile(i).byteSize;
  const int d = probe.dimension();
  double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  probe.extent(lo, hi);
  std::mt19937 rng(1);
  std::vector<double> uniform(n * d), walk(n * d);
  for (size_t i = 0; i < n; ++i)
    for (int a = 0; a < d; ++a) {
      uniform[i * d + a] = std::uniform_real_distribution<double>(lo[a], hi[a])(rng);
      const double step = std::uniform_real_distribution<double>(-2.5, 2.5)(rng) * probe.voxelSize();
      double x = i == 0 ? uniform[a] : walk[(i - 1) * d + a] + step;
      if (x < lo[a]) x = 2 * lo[a] - x;
      if (x > hi[a]) x = 2 * hi[a] - x;
      walk[i * d + a] = x;
    }
  for (const auto& [kind, points] : {std::pair<const char*, const std::vector<double>&>{"uniform", uniform}, {"walk", walk}}) {
    struct Config {
      std::string name;
      uint64_t cap;  // 0: none; UINT64_MAX: the single map
      std::vector<double> ns;
    };
    std::vector<Config> configs = {{"single map", UINT64_MAX, {}},
                                   {"atlas, no cap", 0, {}},
                                   {"cap = all tiles", total, {}},
                                   {"cap = 1/2 of the tiles", total / 2, {}},
                                   {"cap = 1/10 of the tiles", total / 10, {}}};
    std::vector<eodm::Atlas> atlases;
    for (const Config& c : configs) {
      eodm::AtlasOptions o;
      o.maxMappedBytes = c.cap == UINT64_MAX ? 0 : c.cap;
      atlases.push_back(eodm::Atlas::open(dir, o));
    }
    volatile double sink = 0;
    auto pass = [&](size_t k) {
      // Each thread takes every threads-th point.
      std::vector<std::thread> pool;
      std::vector<double> sums(threads, 0);
      for (int t = 0; t < threads; ++t)
        pool.emplace_back([&, t] {
          for (size_t i = static_cast<size_t>(t); i < n; i += threads)
            sums[t] += configs[k].cap == UINT64_MAX ? map.distance(&points[i * d]) : atlases[k].distance(&points[i * d]);
        });
      for (std::thread& th : pool) th.join();
      for (double s : sums) sink = sink + s;
    };
    for (size_t k = 0; k < configs.size(); ++k) pass(k);  // warm: every tile touched once
    for (int r = 0; r < rounds; ++r)
      for (size_t k = 0; k < configs.size(); ++k) {
        const auto t0 = std::chrono::steady_clock::now();
        pass(k);
        configs[k].ns.push_back(std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() / n);
      }
    std::printf("%s: %zu tiles, %llu bytes; %zu %s points, %d rounds, %d thread%s\n", dir.c_str(), probe.tileCount(),
                static_cast<unsigned long long>(total), n, kind, rounds, threads, threads > 1 ? "s" : "");
    const double base = median(configs[1].ns);
    for (size_t k = 0; k < configs.size(); ++k)
      std::printf("  %-24s %8.1f ns/query  %5.2fx  (mapped at the end: %llu bytes)\n", configs[k].name.c_str(),
                  median(configs[k].ns), median(configs[k].ns) / base,
                  static_cast<unsigned long long>(configs[k].cap == UINT64_MAX ? map.byteSize() : atlases[k].mappedBytes()));
  }
  return 0;
}
