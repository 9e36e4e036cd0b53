// Throughput of the batch API (Map::collides(points, radii, n, out)) against the same points
// checked one call at a time, and against the dense map, side by side in one run
// (docs/benchmarks.md, "latency and throughput"). All three loops are independent queries, so
// the CPU may overlap them; the batch call additionally prefetches each query's top cell and
// leaf.
//
//   build/bench/eodm_batch_query_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// World: 256^3, 500 random boxes (sides 2-16, seed 1), the world of query_bench.cpp. Points:
// uniform, and "near" (free voxels within 3 of an obstacle); radii uniform in [1, 2]. Batches of
// 4096 queries; items/s counts queries.
#include <benchmark/benchmark.h>

#include <memory>
#include <random>
#include <vector>

#include "dense_distance_map.hpp"
#include "eodm/eodm.hpp"
#include "eodm_builder.hpp"
#include "random_box_world.hpp"

namespace {

constexpr size_t kBatch = 4096;

struct Points {
  std::vector<double> xyz;  // packed, 3 per point
  std::vector<double> r;
};

struct Fixture {
  eodmc::AlignedBytes bytes;
  std::unique_ptr<eodm::Map> map;
  std::unique_ptr<eodm::bench::DenseDistanceMap<3>> dense;
  Points uniform, near;

  Fixture() {
    const auto world = eodm::bench::randomBoxWorld(3, 8, 500, 2, 16, 1);
    bytes = eodmc::serialize(eodmc::buildEodm(world.nodes, nullptr));
    map = std::make_unique<eodm::Map>(eodm::Map::view(bytes.data(), bytes.size()));
    dense = std::make_unique<eodm::bench::DenseDistanceMap<3>>(8, world.boxes);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(0, 256), radius(1, 2);
    const size_t count = 1 << 20;
    while (uniform.r.size() < count || near.r.size() < count) {
      const double p[3] = {u(rng), u(rng), u(rng)}, r = radius(rng);
      const uint16_t v = dense->at(p);
      for (Points* set : {&uniform, &near}) {
        if (set->r.size() >= count || (set == &near && !(v >= 1 && v <= 3))) continue;
        set->xyz.insert(set->xyz.end(), p, p + 3);
        set->r.push_back(r);
      }
    }
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

enum class Method { Dense, EodmOneByOne, EodmBatch };

template <Method M, bool Near>
void Measure(benchmark::State& state) {
  Fixture& f = fixture();
  const Points& pts = Near ? f.near : f.uniform;
  const size_t batches = pts.r.size() / kBatch;
  bool out[kBatch];
  size_t b = 0;
  for (auto _ : state) {
    const double* xyz = pts.xyz.data() + 3 * kBatch * b;
    const double* r = pts.r.data() + kBatch * b;
    if constexpr (M == Method::EodmBatch) {
      f.map->collides(xyz, r, kBatch, out);
    } else {
      for (size_t i = 0; i < kBatch; ++i)
        out[i] = M == Method::Dense ? f.dense->collides(xyz + 3 * i, r[i]) : f.map->collides(xyz + 3 * i, r[i]);
    }
    benchmark::DoNotOptimize(out);
    benchmark::ClobberMemory();
    if (++b == batches) b = 0;
  }
  state.SetItemsProcessed(state.iterations() * kBatch);
}

BENCHMARK(Measure<Method::Dense, false>)->Name("DenseUniform");
BENCHMARK(Measure<Method::EodmOneByOne, false>)->Name("EodmOneByOneUniform");
BENCHMARK(Measure<Method::EodmBatch, false>)->Name("EodmBatchUniform");
BENCHMARK(Measure<Method::Dense, true>)->Name("DenseNear");
BENCHMARK(Measure<Method::EodmOneByOne, true>)->Name("EodmOneByOneNear");
BENCHMARK(Measure<Method::EodmBatch, true>)->Name("EodmBatchNear");

}  // namespace

BENCHMARK_MAIN();
