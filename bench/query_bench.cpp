// Query time of the EODM against the dense distance map, measured side by side in one run on
// the same map and the same points (docs/benchmarks.md).
//
//   build/bench/eodm_query_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// Worlds: 256^3 with 500 random boxes (sides 2-16, seed 1), 1024^3 with 4000 (sides 2-32, the
// "<3,1024>" benchmarks; the dense map is 2 GiB, built on first use) and 256^2 with 100 boxes.
// Points: uniform in the world, and "near": free points whose voxel is within 3 of an obstacle.
// Radii uniform in [1, 2]. Throughput: independent calls in a loop, which the CPU overlaps.
// Latency ("Latency" in the name): each query's index depends on the previous answer, so no two
// queries overlap.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <random>

#include "dense_distance_map.hpp"
#include "eodm/eodm.hpp"
#include "eodm_builder.hpp"
#include "random_box_world.hpp"

namespace {

struct Query {
  double p[3];
  double r;
};

template <int D>
struct Fixture {
  eodmc::AlignedBytes bytes;
  std::unique_ptr<eodm::Map> map;
  std::unique_ptr<eodm::bench::DenseDistanceMap<D>> dense;
  std::vector<Query> uniform, near, inside;

  Fixture(int levels, int boxes, int maxSide) {
    const auto world = eodm::bench::randomBoxWorld(D, levels, boxes, 2, maxSide, 1);
    auto t0 = std::chrono::steady_clock::now();
    eodmc::BuildStats stats;
    const eodmc::CompiledMap image = eodmc::buildEodm(world.nodes, &stats);
    bytes = eodmc::serialize(image);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    map = std::make_unique<eodm::Map>(eodm::Map::view(bytes.data(), bytes.size()));
    dense = std::make_unique<eodm::bench::DenseDistanceMap<D>>(levels, world.boxes);
    std::fprintf(stderr, "%dD 2^%d world, %d boxes: %llu leaves (%llu white), EODM %.2f MiB built in %.2f s; dense map %.2f MiB\n",
                 D, levels, boxes, (unsigned long long)map->leafCount(), (unsigned long long)map->whiteCount(),
                 bytes.size() / 1048576.0, seconds, dense->bytes() / 1048576.0);
    for (const auto& sec : eodmc::sectionBytes(image))
      std::fprintf(stderr, "  %-11s %10.2f MiB\n", sec.info->name, sec.bytes / 1048576.0);
    std::fprintf(stderr, "  obstacle boxes %llu, list leaves %llu, faces stored %llu, pruned %llu\n",
                 (unsigned long long)stats.obstacleBoxes, (unsigned long long)stats.listLeaves, (unsigned long long)stats.facesStored,
                 (unsigned long long)stats.facesPruned);
    std::mt19937 rng(7);
    const double n = 1u << levels;
    std::uniform_real_distribution<double> u(0, n), radius(1, 2);
    while (uniform.size() < 1000000 || near.size() < 1000000 || inside.size() < 100000) {
      Query q{{0, 0, 0}, radius(rng)};
      for (int a = 0; a < D; ++a) q.p[a] = u(rng);
      if (uniform.size() < 1000000) uniform.push_back(q);
      const uint16_t v = dense->at(q.p);
      if (v >= 1 && v <= 3 && near.size() < 1000000) near.push_back(q);
      if (v == 0 && inside.size() < 100000) inside.push_back(q);
    }
  }
};

template <int D, int Edge>
Fixture<D>& fixture() {
  static_assert(Edge == 256 || Edge == 1024);
  static Fixture<D> f(Edge == 256 ? 8 : 10, D == 2 ? 100 : Edge == 256 ? 500 : 4000, Edge == 256 ? 16 : 32);
  return f;
}

template <bool Latency, class F>
void run(benchmark::State& state, const std::vector<Query>& qs, F&& f) {
  size_t i = 0;
  for (auto _ : state) {
    const Query& q = qs[i];
    const double answer = f(q);
    benchmark::DoNotOptimize(answer);
    // Latency: the next index waits for this answer (it is 0 or 1 more whichever the answer).
    if constexpr (Latency) i += answer > 0.5 ? 2 : 1;
    else ++i;
    if (i >= qs.size()) i = 0;
  }
  state.SetItemsProcessed(state.iterations());
}

enum class Method { DenseCollides, EodmCollides, EodmDistance, EodmCollidesEuclidean, EodmDistanceEuclidean };
enum class Points { Uniform, Near, Inside };

template <int D, Method M, Points P, int Edge = 256, bool Latency = false>
void Measure(benchmark::State& s) {
  auto& f = fixture<D, Edge>();
  const std::vector<Query>& qs = P == Points::Uniform ? f.uniform : P == Points::Near ? f.near : f.inside;
  run<Latency>(s, qs, [&](const Query& q) -> double {
    if constexpr (M == Method::DenseCollides) return f.dense->collides(q.p, q.r);
    else if constexpr (M == Method::EodmCollides) return f.map->collides(q.p, q.r);
    else if constexpr (M == Method::EodmCollidesEuclidean) return f.map->collides(q.p, q.r, eodm::Metric::Euclidean);
    else if constexpr (M == Method::EodmDistanceEuclidean) return f.map->distance(q.p, eodm::Metric::Euclidean);
    else return f.map->distance(q.p);
  });
}

// Registered under the names docs/benchmarks.md quotes, baseline first within each point set.
const int kRegistered = [] {
  benchmark::RegisterBenchmark("DenseCollidesInside<3>", Measure<3, Method::DenseCollides, Points::Inside>);
  benchmark::RegisterBenchmark("EodmCollidesInside<3>", Measure<3, Method::EodmCollides, Points::Inside>);
  benchmark::RegisterBenchmark("DenseCollidesUniform<3>", Measure<3, Method::DenseCollides, Points::Uniform>);
  benchmark::RegisterBenchmark("EodmCollidesUniform<3>", Measure<3, Method::EodmCollides, Points::Uniform>);
  benchmark::RegisterBenchmark("EodmDistanceUniform<3>", Measure<3, Method::EodmDistance, Points::Uniform>);
  benchmark::RegisterBenchmark("DenseCollidesNear<3>", Measure<3, Method::DenseCollides, Points::Near>);
  benchmark::RegisterBenchmark("EodmCollidesNear<3>", Measure<3, Method::EodmCollides, Points::Near>);
  benchmark::RegisterBenchmark("EodmDistanceNear<3>", Measure<3, Method::EodmDistance, Points::Near>);
  // The same points and radii in the Euclidean metric, against the L1 calls above.
  benchmark::RegisterBenchmark("EodmCollidesEuclideanUniform<3>", Measure<3, Method::EodmCollidesEuclidean, Points::Uniform>);
  benchmark::RegisterBenchmark("EodmDistanceEuclideanUniform<3>", Measure<3, Method::EodmDistanceEuclidean, Points::Uniform>);
  benchmark::RegisterBenchmark("EodmCollidesEuclideanNear<3>", Measure<3, Method::EodmCollidesEuclidean, Points::Near>);
  benchmark::RegisterBenchmark("EodmDistanceEuclideanNear<3>", Measure<3, Method::EodmDistanceEuclidean, Points::Near>);
  // Latency, the same points.
  benchmark::RegisterBenchmark("DenseCollidesLatencyUniform<3>", Measure<3, Method::DenseCollides, Points::Uniform, 256, true>);
  benchmark::RegisterBenchmark("EodmCollidesLatencyUniform<3>", Measure<3, Method::EodmCollides, Points::Uniform, 256, true>);
  benchmark::RegisterBenchmark("DenseCollidesLatencyNear<3>", Measure<3, Method::DenseCollides, Points::Near, 256, true>);
  benchmark::RegisterBenchmark("EodmCollidesLatencyNear<3>", Measure<3, Method::EodmCollides, Points::Near, 256, true>);
  // The 1024^3 world.
  benchmark::RegisterBenchmark("DenseCollidesUniform<3,1024>", Measure<3, Method::DenseCollides, Points::Uniform, 1024>);
  benchmark::RegisterBenchmark("EodmCollidesUniform<3,1024>", Measure<3, Method::EodmCollides, Points::Uniform, 1024>);
  benchmark::RegisterBenchmark("EodmDistanceUniform<3,1024>", Measure<3, Method::EodmDistance, Points::Uniform, 1024>);
  benchmark::RegisterBenchmark("DenseCollidesNear<3,1024>", Measure<3, Method::DenseCollides, Points::Near, 1024>);
  benchmark::RegisterBenchmark("EodmCollidesNear<3,1024>", Measure<3, Method::EodmCollides, Points::Near, 1024>);
  benchmark::RegisterBenchmark("EodmDistanceNear<3,1024>", Measure<3, Method::EodmDistance, Points::Near, 1024>);
  benchmark::RegisterBenchmark("DenseCollidesLatencyUniform<3,1024>", Measure<3, Method::DenseCollides, Points::Uniform, 1024, true>);
  benchmark::RegisterBenchmark("EodmCollidesLatencyUniform<3,1024>", Measure<3, Method::EodmCollides, Points::Uniform, 1024, true>);
  benchmark::RegisterBenchmark("DenseCollidesUniform<2>", Measure<2, Method::DenseCollides, Points::Uniform>);
  benchmark::RegisterBenchmark("EodmCollidesUniform<2>", Measure<2, Method::EodmCollides, Points::Uniform>);
  benchmark::RegisterBenchmark("EodmDistanceUniform<2>", Measure<2, Method::EodmDistance, Points::Uniform>);
  benchmark::RegisterBenchmark("DenseCollidesNear<2>", Measure<2, Method::DenseCollides, Points::Near>);
  benchmark::RegisterBenchmark("EodmCollidesNear<2>", Measure<2, Method::EodmCollides, Points::Near>);
  benchmark::RegisterBenchmark("EodmDistanceNear<2>", Measure<2, Method::EodmDistance, Points::Near>);
  return 0;
}();

}  // namespace

BENCHMARK_MAIN();
