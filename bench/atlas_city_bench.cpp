// Queries on a city's atlas as a robot would ask them (docs/atlas.md, "A synthetic city"): a
// drive along the streets of the layout eodm_city wrote, and uniform points over the whole
// extent. For each: the first pass on a freshly opened atlas (tiles mapped on first touch, with
// and without the tiles' hash checks), the tiles and bytes it mapped, the process's resident
// memory after it, then the median ns per query over warm rounds, in turn on the same points.
//
//   build/bench/eodm_atlas_city_bench ATLAS_DIR LAYOUT.txt [points] [rounds]
// The drive follows road bands (layout lines `road XMIN YMIN XMAX YMAX`) along their middle,
// 1.5 m above the road, a point every 0.1 m, band after band until it has `points` points
// (default 200000, 20 km); the uniform points are as many. Rounds default to 5.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "eodm/atlas.hpp"
#include "eodm/atlas_format.hpp"
#include "eodm/eodm.hpp"

namespace {

using Clock = std::chrono::steady_clock;

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

double secondsSince(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// Resident memory of this process (bytes), from /proc/self/statm.
double residentBytes() {
  std::ifstream in("/proc/self/statm");
  long pages = 0, resident = 0;
  in >> pages >> resident;
  return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE));
}

// The drive: the middle line of each road band along its long axis, 1.5 m up, every 0.1 m.
std::vector<double> streetDrive(const std::string& layout, size_t n) {
  std::ifstream in(layout);
  if (!in) std::fprintf(stderr, "cannot read %s\n", layout.c_str()), std::exit(2);
  std::vector<double> out;
  std::string line;
  while (out.size() < 3 * n && std::getline(in, line)) {
    std::istringstream s(line);
    std::string kind;
    double lo[2], hi[2];
    if (!(s >> kind) || kind != "road" || !(s >> lo[0] >> lo[1] >> hi[0] >> hi[1])) continue;
    const int along = hi[0] - lo[0] >= hi[1] - lo[1] ? 0 : 1;
    const double middle = 0.5 * (lo[1 - along] + hi[1 - along]);
    for (double t = lo[along] + 0.05; t < hi[along] && out.size() < 3 * n; t += 0.1) {
      double p[3];
      p[along] = t, p[1 - along] = middle, p[2] = 1.5;
      out.insert(out.end(), p, p + 3);
    }
  }
  if (out.empty()) std::fprintf(stderr, "%s: no road lines\n", layout.c_str()), std::exit(2);
  return out;
}

struct Query {
  const char* name;
  std::function<double(const eodm::Atlas&, const double*)> ask;
};

// One pass of `query` over the points (ns per point); the sum of answers keeps it from being
// optimised away.
double pass(const eodm::Atlas& atlas, const Query& query, const std::vector<double>& points, double& sink) {
  const auto t = Clock::now();
  for (size_t i = 0; i < points.size(); i += 3) sink += query.ask(atlas, points.data() + i);
  return secondsSince(t) * 1e9 / static_cast<double>(points.size() / 3);
}

void measure(const std::string& dir, const char* what, const std::vector<double>& points, int rounds,
             const std::vector<Query>& queries) {
  double sink = 0;
  for (const bool hashes : {true, false}) {
    eodm::AtlasOptions options;
    options.checkTileHashes = hashes;
    const double before = residentBytes();
    const auto t = Clock::now();
    const eodm::Atlas cold = eodm::Atlas::open(dir, options);
    const double openSeconds = secondsSince(t);
    const double first = pass(cold, queries[0], points, sink);
    std::printf("%s, first pass (%s): open %.2f ms, %.0f ns per query, %zu tiles mapped (%.1f MB), resident +%.1f MB\n",
                what, hashes ? "tile hashes checked" : "no hash checks", openSeconds * 1e3, first, cold.mappedTiles(),
                static_cast<double>(cold.mappedBytes()) / 1e6, (residentBytes() - before) / 1e6);
  }
  const eodm::Atlas atlas = eodm::Atlas::open(dir);
  for (const Query& q : queries) pass(atlas, q, points, sink);  // every tile mapped, caches warm
  std::vector<std::vector<double>> ns(queries.size());
  for (int r = 0; r < rounds; ++r)
    for (size_t k = 0; k < queries.size(); ++k) ns[k].push_back(pass(atlas, queries[k], points, sink));
  for (size_t k = 0; k < queries.size(); ++k)
    std::printf("%s, %s: %.0f ns per query (median of %d rounds)\n", what, queries[k].name, median(ns[k]), rounds);
  std::printf("(sink %g)\n", sink);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s ATLAS_DIR LAYOUT.txt [points] [rounds]\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  const size_t n = argc > 3 ? std::strtoul(argv[3], nullptr, 10) : 200000;
  const int rounds = argc > 4 ? std::max(1, std::atoi(argv[4])) : 5;
  const eodm::Atlas probe = eodm::Atlas::open(dir);
  if (probe.dimension() != 3) std::fprintf(stderr, "%s: a 3D atlas is needed\n", dir.c_str()), std::exit(2);
  uint64_t total = 0;
  for (size_t i = 0; i < probe.tileCount(); ++i) total += probe.tile(i).byteSize;
  double lo[3], hi[3];
  probe.extent(lo, hi);
  std::printf("%s: %zu tiles, %.1f MB of tiles, extent (%g, %g, %g) to (%g, %g, %g) m\n", dir.c_str(), probe.tileCount(),
              static_cast<double>(total) / 1e6, lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]);

  std::mt19937 rng(1);
  std::vector<double> uniform(3 * n);
  for (size_t i = 0; i < uniform.size(); ++i) uniform[i] = std::uniform_real_distribution<double>(lo[i % 3], hi[i % 3])(rng);
  const std::vector<double> drive = streetDrive(argv[2], n);
  std::printf("drive: %zu points along the streets (%.1f km)\n", drive.size() / 3, static_cast<double>(drive.size() / 3) * 1e-4);

  const std::vector<Query> queries = {
      {"distance L1", [](const eodm::Atlas& a, const double* p) { return a.distance(p, eodm::Metric::L1); }},
      {"distance Euclidean", [](const eodm::Atlas& a, const double* p) { return a.distance(p, eodm::Metric::Euclidean); }},
      {"check r = 0.5 m Euclidean",
       [](const eodm::Atlas& a, const double* p) { return static_cast<double>(a.check(p, 0.5, eodm::Metric::Euclidean)); }},
      {"signed distance Euclidean",
       [](const eodm::Atlas& a, const double* p) { return a.signedDistance(p, eodm::Metric::Euclidean); }},
  };
  measure(dir, "drive", drive, rounds, queries);
  measure(dir, "uniform", uniform, rounds, queries);
  return 0;
}
