// EODM against the peers users run today, on one map and the same queries:
// EODM (L1 and Euclidean, exact), the thesis' dense distance map (L1, per voxel), OctoMap's point lookup and a
// sphere test over its leaves, FCL's collide and distance against an fcl::OcTree, and
// DynamicEDT3D's distance map (peer_checkers.hpp). The peers are Euclidean, EODM is L1: the
// sphere of radius r is not the same set, so agreement with EODM is printed but is no measure
// of correctness; each method is judged against the oracle of its own metric (peer_exactness.hpp).
//
//   build/bench/peers/eodm_peer_query_bench [--write-bt=PATH] [--sides=MIN-MAX] [Google Benchmark flags]
//
// World: 256^3 voxels, 500 random boxes with sides 1-32 (randomBoxWorld, seed 1; --sides=2-16
// gives query_bench.cpp's world, on which EODM's figures in docs/benchmarks.md are). Queries:
// 100,000 uniform in the world and 100,000 "near" (free, the voxel within L1 distance 3 of an
// obstacle, as in query_bench.cpp), radii uniform in [1, 2]; every method gets the same ones.
// Before the benchmarks it prints each structure's build time and memory and each method's
// disagreement with the oracles (FCL's distance, at ~1.5 ms a query, on the first 2,000). Each
// benchmark is 5 repetitions of at least 0.2 s; the median is the figure. About a minute.
//
// --write-bt writes the OcTree the peers query; `eodmc build PATH --bbox 0 0 0 256 256 256`
// compiles it into the same map EODM is measured on here (same leaves, same size).
#include <benchmark/benchmark.h>
#include <malloc.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "dense_distance_map.hpp"
#include "dense_euclidean_map.hpp"
#include "eodm/eodm.hpp"
#include "eodm_builder.hpp"
#include "oracle.hpp"
#include "peer_checkers.hpp"
#include "random_box_world.hpp"

namespace {

using eodm::bench::Disagreement;
using eodm::bench::SphereQuery;

constexpr int kLevels = 8;
constexpr int kBoxes = 500;
constexpr uint32_t kSeed = 1;
constexpr size_t kQueries = 100000;
// FCL's distance takes about 1.5 ms a query here: its exactness is counted on the first queries.
constexpr size_t kFclDistanceSample = 2000;

// Bytes the heap holds (arena and mmapped blocks): its growth over a build is what the build
// kept, allocator overhead included.
size_t heapInUse() {
  const struct mallinfo2 m = mallinfo2();
  return m.uordblks + m.hblkhd;
}

double mib(size_t bytes) { return bytes / 1048576.0; }

template <class F>
double secondsOf(F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct Peers {
  Peers(uint32_t minSide, uint32_t maxSide)
      : world(eodm::bench::randomBoxWorld(3, kLevels, kBoxes, minSide, maxSide, kSeed)) {}
  eodm::bench::BoxWorld world;
  eodmc::AlignedBytes eodmBytes;
  std::unique_ptr<eodm::Map> map;
  std::unique_ptr<eodm::bench::DenseDistanceMap<3>> dense;
  std::unique_ptr<eodm::bench::DenseEuclideanMap<3>> denseEuclidean;
#ifdef EODM_HAVE_OCTOMAP
  std::shared_ptr<octomap::OcTree> tree;
  std::unique_ptr<eodm::bench::OctomapSphereChecker> octomap;
#endif
#ifdef EODM_HAVE_FCL
  std::unique_ptr<eodm::bench::FclSphereChecker> fcl;
#endif
#ifdef EODM_HAVE_DYNAMICEDT3D
  std::unique_ptr<eodm::bench::DynamicEdtChecker> edt;
#endif
  std::vector<SphereQuery> uniform, near;
};

const Peers* peers = nullptr;

enum class Method { EodmCollides, EodmDistance, EodmCollidesEuclidean, EodmDistanceEuclidean, DenseCollides, DenseEuclideanCollides, OctomapSearch, OctomapSphere, FclCollide, FclDistance, DynamicEdt };

// What each method computes per query: the value the benchmark times.
template <Method M>
double answer(const Peers& s, const SphereQuery& q) {
  if constexpr (M == Method::EodmCollides) return s.map->collides(q.p, q.r);
  else if constexpr (M == Method::EodmDistance) return s.map->distance(q.p);
  else if constexpr (M == Method::EodmCollidesEuclidean) return s.map->collides(q.p, q.r, eodm::Metric::Euclidean);
  else if constexpr (M == Method::EodmDistanceEuclidean) return s.map->distance(q.p, eodm::Metric::Euclidean);
  else if constexpr (M == Method::DenseCollides) return s.dense->collides(q.p, q.r);
  else if constexpr (M == Method::DenseEuclideanCollides) return s.denseEuclidean->collides(q.p, q.r);
#ifdef EODM_HAVE_OCTOMAP
  else if constexpr (M == Method::OctomapSearch) return s.octomap->occupied(q.p);
  else if constexpr (M == Method::OctomapSphere) return s.octomap->collides(q.p, q.r);
#endif
#ifdef EODM_HAVE_FCL
  else if constexpr (M == Method::FclCollide) return s.fcl->collides(q.p, q.r);
  else if constexpr (M == Method::FclDistance) return s.fcl->clearance(q.p, q.r);
#endif
#ifdef EODM_HAVE_DYNAMICEDT3D
  else if constexpr (M == Method::DynamicEdt) return s.edt->distance(q.p);
#endif
  else return 0;
}

// Where a benchmark is in its query set. Runs carry on from where the previous one stopped,
// so that a slow method (FCL distance: a few hundred queries a run) sees different queries in
// each repetition rather than the first ones five times.
struct Cursor {
  const std::vector<SphereQuery>* queries;
  size_t next = 0;
};

template <Method M>
void Measure(benchmark::State& state, Cursor* cursor) {
  const std::vector<SphereQuery>& qs = *cursor->queries;
  size_t i = cursor->next;
  for (auto _ : state) {
    benchmark::DoNotOptimize(answer<M>(*peers, qs[i]));
    if (++i == qs.size()) i = 0;
  }
  cursor->next = i;
  state.SetItemsProcessed(state.iterations());
}

// --- the structures ----------------------------------------------------------------------

struct BuildRow {
  const char* name;
  double seconds;
  size_t bytes;      // as the structure or the library reports it
  size_t heapBytes;  // heap growth over the build
  std::string what;
};

void printBuilds(const std::vector<BuildRow>& rows) {
  std::printf("\n%-34s %9s %12s %12s  %s\n", "structure", "build s", "memory MiB", "heap MiB", "memory counts");
  for (const BuildRow& r : rows)
    std::printf("%-34s %9.3f %12.3f %12.3f  %s\n", r.name, r.seconds, mib(r.bytes), mib(r.heapBytes), r.what.c_str());
}

std::vector<SphereQuery> uniformQueries(size_t count, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1u << kLevels), radius(1, 2);
  std::vector<SphereQuery> qs(count);
  for (SphereQuery& q : qs) {
    for (double& c : q.p) c = u(rng);
    q.r = radius(rng);
  }
  return qs;
}

std::vector<SphereQuery> nearQueries(const eodm::bench::DenseDistanceMap<3>& dense, size_t count, uint32_t seed) {
  std::vector<SphereQuery> qs;
  for (uint32_t s = seed; qs.size() < count; ++s)
    for (const SphereQuery& q : uniformQueries(count, s)) {
      const uint16_t v = dense.at(q.p);
      if (v >= 1 && v <= 3 && qs.size() < count) qs.push_back(q);
    }
  return qs;
}

void build(Peers& s, const char* writeBt) {
  std::vector<BuildRow> rows;
  size_t heap0 = heapInUse();
  const double eodmSeconds = secondsOf([&] {
    const eodmc::CompiledMap image = eodmc::buildEodm(s.world.nodes);
    s.eodmBytes = eodmc::serialize(image);
    s.map = std::make_unique<eodm::Map>(eodm::Map::view(s.eodmBytes.data(), s.eodmBytes.size()));
  });
  rows.push_back({"EODM (L1, .eodm in memory)", eodmSeconds, s.map->byteSize(), heapInUse() - heap0,
                  "the .eodm bytes (Map::byteSize), " + std::to_string(s.map->leafCount()) + " leaves"});

  heap0 = heapInUse();
  const double denseSeconds =
      secondsOf([&] { s.dense = std::make_unique<eodm::bench::DenseDistanceMap<3>>(kLevels, s.world.boxes); });
  rows.push_back({"dense DM (L1, uint16 per voxel)", denseSeconds, s.dense->bytes(), heapInUse() - heap0,
                  "one uint16 per voxel"});
  heap0 = heapInUse();
  const double edtSecondsDense = secondsOf(
      [&] { s.denseEuclidean = std::make_unique<eodm::bench::DenseEuclideanMap<3>>(kLevels, s.world.boxes); });
  rows.push_back({"dense EDT (L2 at voxel centres, float)", edtSecondsDense, s.denseEuclidean->bytes(),
                  heapInUse() - heap0, "one float per voxel"});

#ifdef EODM_HAVE_OCTOMAP
  heap0 = heapInUse();
  const double treeSeconds = secondsOf([&] { s.tree = eodm::bench::buildBoxWorldOcTree(kLevels, s.world.boxes); });
  s.octomap = std::make_unique<eodm::bench::OctomapSphereChecker>(s.tree);
  rows.push_back({"OctoMap OcTree, free space explicit", treeSeconds, s.octomap->memoryBytes(), heapInUse() - heap0,
                  "OcTree::memoryUsage() (nodes + child arrays); heap adds malloc's per-node overhead"});
  {
    heap0 = heapInUse();
    std::shared_ptr<octomap::OcTree> unknownTree;
    const double unknownSeconds = secondsOf([&] {
      unknownTree = eodm::bench::buildBoxWorldOcTree(kLevels, s.world.boxes, eodm::bench::FreeSpace::Unknown);
    });
    rows.push_back({"  (same, free space unknown)", unknownSeconds,
                    eodm::bench::OctomapSphereChecker(unknownTree).memoryBytes(), heapInUse() - heap0,
                    "the smallest OcTree of the obstacles; not queried below"});
  }
  if (writeBt) std::printf("%s %s\n", s.octomap->writeBinary(writeBt) ? "wrote" : "FAILED to write", writeBt);
#endif
#ifdef EODM_HAVE_FCL
  heap0 = heapInUse();
  const double fclSeconds = secondsOf([&] { s.fcl = std::make_unique<eodm::bench::FclSphereChecker>(s.tree); });
  rows.push_back({"FCL fcl::OcTree<double>", fclSeconds, s.fcl->wrapperBytes(), heapInUse() - heap0,
                  "the wrapper only, " + std::to_string(s.fcl->wrapperBytes()) +
                      " B: it queries the OcTree above (build: + the OcTree's)"});
#endif
#ifdef EODM_HAVE_DYNAMICEDT3D
  heap0 = heapInUse();
  const double edtSeconds = secondsOf([&] { s.edt = std::make_unique<eodm::bench::DynamicEdtChecker>(s.tree, kLevels); });
  rows.push_back({"DynamicEDT3D (maxdist 3, clamp 4)", edtSeconds, s.edt->gridBytes(), heapInUse() - heap0,
                  "estimate: 256^3 dataCells + row pointers; needs the OcTree too (not counted)"});
#endif
  printBuilds(rows);
}

// --- exactness ---------------------------------------------------------------------------

struct Truth {
  std::vector<bool> euclidean, euclideanPoint, l1, eodm, eodmPoint;  // per query
  std::vector<double> euclideanDistance;
};

Truth truthOf(const Peers& s, const std::vector<SphereQuery>& qs) {
  const eodm::bench::EuclideanBoxOracle euclid(s.world.boxes);
  eodm::test::Oracle l1;
  l1.d = 3;
  for (const eodm::bench::VoxelBox& b : s.world.boxes)
    l1.boxes.push_back({{double(b.lo[0]), double(b.lo[1]), double(b.lo[2])}, {double(b.hi[0]), double(b.hi[1]), double(b.hi[2])}});
  Truth t;
  for (const SphereQuery& q : qs) {
    const double d2 = euclid.squaredDistance(q.p);
    t.euclidean.push_back(d2 <= q.r * q.r);
    t.euclideanPoint.push_back(d2 == 0);
    t.euclideanDistance.push_back(std::sqrt(d2));
    t.l1.push_back(l1.distance(q.p) <= q.r);
    t.eodm.push_back(s.map->collides(q.p, q.r));
    t.eodmPoint.push_back(s.map->collides(q.p, 0.0));
  }
  return t;
}

// How a method's answer (the value answer<M> returns) reads as a collision verdict.
enum class Reading { Bool, DistanceAtMostR, ClearanceAtMost0 };

struct MethodInfo {
  const char* name;
  const char* metric;
  bool point;  // answers for r = 0
  Reading reading;
  double (*answer)(const Peers&, const SphereQuery&);
  // Euclidean peers that give a distance: compared with the oracle's where it is below this.
  double distanceBelow = 0;
  size_t sample = 0;  // judged on this many of the queries; 0: all
};

std::vector<MethodInfo> methods(const Peers& s) {
  std::vector<MethodInfo> m = {
      {"EODM collides", "L1", false, Reading::Bool, answer<Method::EodmCollides>},
      {"EODM distance <= r", "L1", false, Reading::DistanceAtMostR, answer<Method::EodmDistance>},
      {"EODM Euclidean collides", "L2", false, Reading::Bool, answer<Method::EodmCollidesEuclidean>},
      {"EODM Euclidean distance <= r", "L2", false, Reading::DistanceAtMostR, answer<Method::EodmDistanceEuclidean>,
       std::numeric_limits<double>::infinity()},
      {"dense DM collides", "L1", false, Reading::Bool, answer<Method::DenseCollides>},
      {"dense EDT collides", "L2", false, Reading::Bool, answer<Method::DenseEuclideanCollides>},
  };
#ifdef EODM_HAVE_OCTOMAP
  m.push_back({"OctoMap search (r = 0)", "point", true, Reading::Bool, answer<Method::OctomapSearch>});
  m.push_back({"OctoMap bbx sphere test", "L2", false, Reading::Bool, answer<Method::OctomapSphere>});
#endif
#ifdef EODM_HAVE_FCL
  m.push_back({"FCL collide", "L2", false, Reading::Bool, answer<Method::FclCollide>});
  m.push_back({"FCL distance <= 0", "L2", false, Reading::ClearanceAtMost0, answer<Method::FclDistance>,
               std::numeric_limits<double>::infinity(), kFclDistanceSample});
#endif
#ifdef EODM_HAVE_DYNAMICEDT3D
  m.push_back({"DynamicEDT3D getDistance <= r", "L2", false, Reading::DistanceAtMostR, answer<Method::DynamicEdt>,
               s.edt->clampDistance()});
#endif
  (void)s;
  return m;
}

std::string counts(const Disagreement& d) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%7.3f%% %7zu %7zu", 100 * d.rate(), d.missedCollisions, d.falseCollisions);
  return buf;
}

// The distance a Euclidean peer's values imply against the oracle's: FCL's clearance + r where
// sphere and obstacles are apart, DynamicEDT3D's distance below its clamp.
void printDistanceError(const MethodInfo& m, const std::vector<SphereQuery>& qs, const std::vector<double>& values,
                        const Truth& t) {
  double lo = 0, hi = 0;
  size_t n = 0;
  for (size_t i = 0; i < values.size(); ++i) {
    double d = values[i];
    if (m.reading == Reading::ClearanceAtMost0) {
      if (t.euclidean[i]) continue;  // FCL reports -1 for any contact: no distance to compare
      d += qs[i].r;
    }
    if (d >= m.distanceBelow) continue;
    ++n;
    lo = std::min(lo, d - t.euclideanDistance[i]);
    hi = std::max(hi, d - t.euclideanDistance[i]);
  }
  std::printf("  %s: its distance minus the Euclidean distance, over %zu queries: %.3g to %.3g\n", m.name, n, lo, hi);
}

void printExactness(const Peers& s, const char* label, const std::vector<SphereQuery>& qs) {
  const Truth t = truthOf(s, qs);
  std::printf("\n%s: %zu queries, r uniform in [1, 2]. Disagreement with the oracles (%% wrong, missed collisions,\n"
              "false collisions); a method is judged by its own metric's oracle. For a Euclidean method the L1\n"
              "columns and 'agrees with EODM' are NOT a correctness measure: the Euclidean ball of radius r holds\n"
              "the L1 ball of radius r and lies in the L1 ball of radius sqrt(3) r. The point row uses r = 0.\n",
              label, qs.size());
  std::printf("%-32s %-6s %7s  %-24s  %-24s  %s\n", "method", "metric", "queries", "Euclidean oracle", "L1 oracle",
              "agrees with EODM");
  std::vector<std::pair<MethodInfo, std::vector<double>>> distances;
  for (const MethodInfo& m : methods(s)) {
    const size_t n = m.sample ? std::min(m.sample, qs.size()) : qs.size();
    std::vector<double> values(n);
    std::vector<bool> verdicts(n);
    for (size_t i = 0; i < n; ++i) {
      values[i] = m.answer(s, qs[i]);
      verdicts[i] = m.reading == Reading::Bool              ? values[i] != 0
                    : m.reading == Reading::DistanceAtMostR ? values[i] <= qs[i].r
                                                            : values[i] <= 0;
    }
    const Disagreement e = eodm::bench::countDisagreement(m.point ? t.euclideanPoint : t.euclidean, verdicts);
    const Disagreement l = eodm::bench::countDisagreement(m.point ? t.euclideanPoint : t.l1, verdicts);
    const Disagreement a = eodm::bench::countDisagreement(m.point ? t.eodmPoint : t.eodm, verdicts);
    std::printf("%-32s %-6s %7zu  %s  %s  %7.3f%%\n", m.name, m.metric, n, counts(e).c_str(), counts(l).c_str(),
                100 * (1 - a.rate()));
    if (m.distanceBelow > 0) distances.emplace_back(m, std::move(values));
  }
  for (const auto& [m, values] : distances) printDistanceError(m, qs, values, t);
}

// --- registration ------------------------------------------------------------------------

void registerAll(const Peers& s) {
  static std::deque<Cursor> cursors;  // one per benchmark, alive while they run
  for (const auto& [set, qs] : {std::pair{"Uniform", &s.uniform}, std::pair{"Near", &s.near}}) {
    auto reg = [&, set = set, qs = qs](const char* method, void (*f)(benchmark::State&, Cursor*)) {
      benchmark::RegisterBenchmark((std::string(set) + "/" + method).c_str(), f, &cursors.emplace_back(Cursor{qs}))
          ->Repetitions(5)
          ->ReportAggregatesOnly(true)
          ->MinTime(0.2);
    };
    reg("EodmCollides", Measure<Method::EodmCollides>);
    reg("EodmDistance", Measure<Method::EodmDistance>);
    reg("EodmCollidesEuclidean", Measure<Method::EodmCollidesEuclidean>);
    reg("EodmDistanceEuclidean", Measure<Method::EodmDistanceEuclidean>);
    reg("DenseCollides", Measure<Method::DenseCollides>);
    reg("DenseEuclideanCollides", Measure<Method::DenseEuclideanCollides>);
#ifdef EODM_HAVE_OCTOMAP
    reg("OctomapSearch", Measure<Method::OctomapSearch>);
    reg("OctomapBbxSphere", Measure<Method::OctomapSphere>);
#endif
#ifdef EODM_HAVE_FCL
    reg("FclCollide", Measure<Method::FclCollide>);
    reg("FclDistance", Measure<Method::FclDistance>);
#endif
#ifdef EODM_HAVE_DYNAMICEDT3D
    reg("DynamicEdtGetDistance", Measure<Method::DynamicEdt>);
#endif
  }
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  const char* writeBt = nullptr;
  uint32_t minSide = 1, maxSide = 32;
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], "--write-bt=", 11) == 0) {
      writeBt = argv[i] + 11;
      continue;
    }
    if (std::sscanf(argv[i], "--sides=%u-%u", &minSide, &maxSide) == 2 && minSide >= 1 && minSide <= maxSide) continue;
    std::fprintf(stderr, "bad argument %s (usage: %s [--write-bt=PATH] [--sides=MIN-MAX] [benchmark flags])\n", argv[i],
                 argv[0]);
    return 2;
  }

  static Peers s(minSide, maxSide);
  std::printf("World: %d^3 voxels, %d random boxes with sides %u-%u (seed %u). Metrics: EODM and the dense DM\n"
              "are L1; OctoMap, FCL and DynamicEDT3D Euclidean (L2).\n",
              1 << kLevels, kBoxes, minSide, maxSide, kSeed);
#ifndef EODM_HAVE_OCTOMAP
  std::printf("OctoMap not built in: no peers measured (see bench/peers/CMakeLists.txt)\n");
#endif
  build(s, writeBt);
  s.uniform = uniformQueries(kQueries, 7);
  s.near = nearQueries(*s.dense, kQueries, 8);
  printExactness(s, "Uniform", s.uniform);
  printExactness(s, "Near", s.near);
  std::printf("\n");
  std::fflush(stdout);

  peers = &s;
  registerAll(s);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
