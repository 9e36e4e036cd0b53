// The signed and Euclidean calls against the L1 distance, and motion checks against discrete
// sphere checks, on one compiled map, in one process on the same points.
//
//   build/bench/eodm_signed_motion_bench MAP.eodm [points]
//
// Queries: uniform points in the map's extent; each figure is the median of 7 passes taken in
// turns (so that a slow spell of the shared machine falls on every method alike), in ns per
// call. Motions: segments of 0.1, 1 and 10 (world units: metres for scans) in uniform random
// directions, from uniform starts and from starts near a surface (L1 distance under 3 voxels),
// both ends inside the extent; a sphere of radius 2 voxels swept along each. EODM's exact
// firstContact() against the same segment checked as discrete spheres every half voxel
// (Map::collides at each sample, in order, stopping at the first hit: what a discrete motion
// validator does), with the contacts the samples miss.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "eodm/eodm.hpp"

namespace {

using eodm::Metric;
using Point = std::array<double, 3>;

template <class F>
double passNs(size_t n, F&& f) {
  size_t sink = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (size_t i = 0; i < n; ++i) sink += f(i);
  const double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count();
  if (sink == 0xFFFFFFFF) std::fprintf(stderr, "(%zu)\n", sink);  // keeps the work observable
  return ns / static_cast<double>(n);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

struct Extent {
  double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  int d = 3;
  bool contains(const Point& p) const {
    for (int a = 0; a < d; ++a)
      if (!(p[a] >= lo[a] && p[a] <= hi[a])) return false;
    return true;
  }
};

Point uniformIn(const Extent& e, std::mt19937& rng) {
  Point p{0, 0, 0};
  for (int a = 0; a < e.d; ++a) p[a] = std::uniform_real_distribution<double>(e.lo[a], e.hi[a])(rng);
  return p;
}

constexpr int kPasses = 7;

void queryTable(const eodm::Map& map, const Extent& e, size_t count) {
  std::mt19937 rng(1);
  std::vector<Point> pts(count);
  for (Point& p : pts) p = uniformIn(e, rng);
  const double r = 2 * map.voxelSize();
  struct Method {
    const char* name;
    std::vector<double> ns;
  };
  double g[3];
  std::vector<Method> methods = {{"L1 distance", {}},         {"Euclidean distance", {}}, {"L1 signedDistance", {}},
                                 {"Euclidean signedDistance", {}}, {"L1 collides(2 res)", {}},
                                 {"Euclidean collides(2 res)", {}}, {"L1 gradient", {}},   {"Euclidean gradient", {}}};
  for (int pass = 0; pass < kPasses; ++pass) {
    methods[0].ns.push_back(passNs(count, [&](size_t i) { return map.distance(pts[i].data()) < r; }));
    methods[1].ns.push_back(passNs(count, [&](size_t i) { return map.distance(pts[i].data(), Metric::Euclidean) < r; }));
    methods[2].ns.push_back(passNs(count, [&](size_t i) { return map.signedDistance(pts[i].data()) < r; }));
    methods[3].ns.push_back(
        passNs(count, [&](size_t i) { return map.signedDistance(pts[i].data(), Metric::Euclidean) < r; }));
    methods[4].ns.push_back(passNs(count, [&](size_t i) { return map.collides(pts[i].data(), r); }));
    methods[5].ns.push_back(passNs(count, [&](size_t i) { return map.collides(pts[i].data(), r, Metric::Euclidean); }));
    methods[6].ns.push_back(passNs(count, [&](size_t i) { return map.gradient(pts[i].data(), Metric::L1, g); }));
    methods[7].ns.push_back(passNs(count, [&](size_t i) { return map.gradient(pts[i].data(), Metric::Euclidean, g); }));
  }
  std::vector<double> m;
  for (const Method& method : methods) m.push_back(median(method.ns));
  size_t inside = 0;
  for (const Point& p : pts) inside += map.distance(p.data()) == 0.0;
  std::printf("queries at %zu uniform points (%.1f %% inside obstacles), ns per call, median of %d passes:\n\n", count,
              100.0 * static_cast<double>(inside) / static_cast<double>(count), kPasses);
  std::printf("| call | ns | ratio |\n|---|---:|---|\n");
  const char* against[] = {"", "/ L1 distance", "/ L1 distance", "/ L1 distance", "",
                           "/ L1 collides", "/ L1 signedDistance", "/ Euclidean signedDistance"};
  const int base[] = {-1, 0, 0, 0, -1, 4, 2, 3};
  for (size_t i = 0; i < methods.size(); ++i) {
    if (base[i] < 0) std::printf("| %s | %.1f | |\n", methods[i].name, m[i]);
    else std::printf("| %s | %.1f | %.2f %s |\n", methods[i].name, m[i], m[i] / m[base[i]], against[i]);
  }
}

struct Segment {
  Point a, b;
};

// Segments of `length` from uniform starts (or starts within 3 voxels of a surface), both ends
// inside the extent.
std::vector<Segment> segments(const eodm::Map& map, const Extent& e, double length, bool nearSurface, size_t count,
                              std::mt19937& rng) {
  std::vector<Segment> out;
  std::normal_distribution<double> normal;
  for (size_t tries = 0; out.size() < count && tries < 1000 * count; ++tries) {
    Segment s;
    s.a = uniformIn(e, rng);
    if (nearSurface) {
      const double d = map.distance(s.a.data());
      if (!(d > 0 && d < 3 * map.voxelSize())) continue;
    }
    Point dir{0, 0, 0};
    double norm = 0;
    for (int a = 0; a < e.d; ++a) dir[a] = normal(rng), norm += dir[a] * dir[a];
    norm = std::sqrt(norm);
    for (int a = 0; a < e.d; ++a) s.b[a] = s.a[a] + length * dir[a] / norm;
    if (e.contains(s.b)) out.push_back(s);
  }
  return out;
}

// The discrete check: spheres every half voxel from a to b (both ends included), in order, to
// the first hit. Returns the sample's parameter, or -1 when every sample is free.
double discreteFirstHit(const eodm::Map& map, const Segment& s, double r, Metric metric, int d) {
  double length = 0;
  for (int a = 0; a < d; ++a) length += (s.b[a] - s.a[a]) * (s.b[a] - s.a[a]);
  const int steps = std::max(1, static_cast<int>(std::ceil(std::sqrt(length) / (0.5 * map.voxelSize()))));
  for (int k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) / steps;
    Point p{0, 0, 0};
    for (int a = 0; a < d; ++a) p[a] = s.a[a] + t * (s.b[a] - s.a[a]);
    if (map.collides(p.data(), r, metric)) return t;
  }
  return -1;
}

void motionTable(const eodm::Map& map, const Extent& e, size_t count) {
  const double r = 2 * map.voxelSize();
  std::printf("\nmotions of a sphere of radius %g (2 voxels), ns per segment, median of %d passes:\n\n", r, kPasses);
  std::printf("| metric | length | starts | segments | collide | collides() ns | firstContact() ns | discrete (half "
              "voxel) ns | discrete / collides() | contacts the samples miss |\n|---|---:|---|---:|---:|---:|---:|---:|---:|---:|\n");
  std::mt19937 rng(2);
  for (Metric metric : {Metric::Euclidean, Metric::L1}) {
    for (double length : {0.1, 1.0, 10.0}) {
      for (bool near : {false, true}) {
        const std::vector<Segment> segs = segments(map, e, length, near, count, rng);
        if (segs.empty()) continue;
        std::vector<double> any, exact, discrete;
        for (int pass = 0; pass < kPasses; ++pass) {
          any.push_back(passNs(segs.size(), [&](size_t i) { return map.collides(segs[i].a.data(), segs[i].b.data(), r, metric); }));
          exact.push_back(passNs(segs.size(), [&](size_t i) {
            return map.firstContact(segs[i].a.data(), segs[i].b.data(), r, metric).status == eodm::Status::Collision;
          }));
          discrete.push_back(passNs(segs.size(), [&](size_t i) { return discreteFirstHit(map, segs[i], r, metric, e.d) >= 0; }));
        }
        size_t collide = 0, missed = 0;
        for (const Segment& s : segs) {
          const bool hit = map.firstContact(s.a.data(), s.b.data(), r, metric).status == eodm::Status::Collision;
          collide += hit;
          missed += hit && discreteFirstHit(map, s, r, metric, e.d) < 0;
        }
        const double w = median(any), x = median(exact), y = median(discrete);
        std::printf("| %s | %g | %s | %zu | %zu | %.0f | %.0f | %.0f | %.1f | %zu |\n", metric == Metric::L1 ? "L1" : "Euclidean",
                    length, near ? "near a surface" : "uniform", segs.size(), collide, w, x, y, y / w, missed);
      }
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s MAP.eodm [points]\n", argv[0]);
    return 2;
  }
  const eodm::Map map = eodm::Map::open(argv[1]);
  const size_t count = argc > 2 ? std::strtoul(argv[2], nullptr, 10) : 100000;
  Extent e;
  e.d = map.dimension();
  map.extent(e.lo, e.hi);
  std::printf("%s: %dD, voxel %g, %zu bytes\n\n", argv[1], e.d, map.voxelSize(), map.byteSize());
  queryTable(map, e, count);
  motionTable(map, e, std::max<size_t>(count / 100, 200));
  return 0;
}
