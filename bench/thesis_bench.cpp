// Thesis chapter 4 rerun: every method of bench/thesis_methods.hpp on every standard
// environment of bench/standard_environments.hpp, today's peers (bench/peer_methods.hpp:
// OctoMap, FCL, DynamicEDT3D, when built) on the 3D ones, measured side by side in one
// process, and the 3D scale series. Writes CSV files into OUT_DIR; bench/thesis_tables.py and
// bench/plots.py turn them into docs/benchmarks.md's tables and docs/benchmarks/'s plots,
// bench/experiments.sh runs the lot.
//
//   eodm_thesis_bench OUT_DIR [--part standard|scale|all] [--queries N] [--repetitions K]
//                     [--environments NAME,NAME...]
//
// Per standard environment:
//   environments.csv  the world: boxes, octree leaves, obstacle surface, octree build time
//   methods.csv       per method: its metric, memory (bytes) and creation time (median of runs)
//   queries.csv       per method and point set: ns per query as latency (dependent queries),
//                     throughput (independent calls) and batch (collidesBatch), medians of K
//                     passes over the same N queries, and each one's ratio to the DM's median
//   exactness.csv     per method and point set: every answer checked against the brute-force
//                     oracle of the method's metric (L1: tests/support/oracle.hpp; Euclidean:
//                     bench/peers/euclidean_box_oracle.hpp; r = 0 for a point query), and how
//                     many disagree, as missed and false collisions (0 for exact methods, or
//                     the harness fails; the DM's and DynamicEDT3D's rates otherwise)
//   locations.csv     the thesis' protocol (and its Figure 4.3): 100 single locations, each
//                     queried 100 times over, median ns per query of K such runs
// Scale series: scale.csv, memory and creation time of every method against world size and
// obstacle surface (the DM is built up to 1024^3, 2 GiB; above, its size is stated, not built).
//
// Points: "uniform" in the world, as the thesis' random locations; "near": free points within
// L1 distance 3 of an obstacle, where the methods differ most. Radii uniform in [1, 2]. One
// seed, so every method sees the same queries.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "comparison_method.hpp"
#include "euclidean_box_oracle.hpp"
#include "flat_octree.hpp"
#include "oracle.hpp"
#include "peer_exactness.hpp"
#include "peer_methods.hpp"
#include "standard_environments.hpp"
#include "thesis_methods.hpp"

namespace {

using eodm::bench::BuildInput;
using eodm::bench::Environment;
using eodm::bench::Method;
using eodm::bench::Metric;
using eodm::bench::QuerySet;
using Clock = std::chrono::steady_clock;

struct Options {
  std::string out;
  std::string part = "all";
  size_t queries = 100000;
  int repetitions = 5;
  std::vector<std::string> environments;  // empty: all

  bool wanted(const Environment& e) const {
    return environments.empty() || std::find(environments.begin(), environments.end(), e.name) != environments.end();
  }
};

bool exactMethodDisagreed = false;  // the exit status: an exact method must never disagree

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Runs f at least minRuns and at most maxRuns times, until the runs took minTotal seconds;
// returns the median time and the number of runs.
template <class F>
std::pair<double, int> timedRuns(F&& f, int minRuns, int maxRuns, double minTotal) {
  std::vector<double> t;
  double total = 0;
  while (static_cast<int>(t.size()) < minRuns || (total < minTotal && static_cast<int>(t.size()) < maxRuns)) {
    const auto t0 = Clock::now();
    f();
    t.push_back(since(t0));
    total += t.back();
  }
  return {median(t), static_cast<int>(t.size())};
}

class Csv {
 public:
  Csv(const std::string& path, const char* header) : f_(std::fopen(path.c_str(), "w")) {
    if (!f_) throw std::runtime_error("cannot write " + path);
    std::fprintf(f_, "%s\n", header);
  }
  ~Csv() { std::fclose(f_); }
  Csv(const Csv&) = delete;
  Csv& operator=(const Csv&) = delete;
  template <class... T>
  void row(const char* format, T... values) {
    std::fprintf(f_, format, values...);
    std::fputc('\n', f_);
    std::fflush(f_);
  }

 private:
  std::FILE* f_;
};

eodm::test::Oracle oracleOf(const Environment& e) {
  eodm::test::Oracle o;
  o.d = e.dimension;
  for (const auto& b : e.boxes) {
    eodm::test::OracleBox ob{};
    for (int a = 0; a < e.dimension; ++a) ob.lo[a] = b.lo[a], ob.hi[a] = b.hi[a];
    o.boxes.push_back(ob);
  }
  return o;
}

double radius(std::mt19937& rng) { return 1 + eodm::bench::environment_detail::uniform01(rng); }

void uniformPoint(std::mt19937& rng, int d, double n, double* p) {
  for (int a = 0; a < d; ++a) p[a] = n * eodm::bench::environment_detail::uniform01(rng);
}

// "uniform" and "near" query sets: the same generator, near keeping the free points within 3
// of an obstacle (decided exactly, by the octree).
template <int D>
std::pair<QuerySet, QuerySet> querySets(const eodm::bench::FlatOctree<D>& tree, size_t count) {
  QuerySet uniform, near;
  uniform.dimension = near.dimension = D;
  std::mt19937 rng(7);
  const double n = tree.worldSize();
  for (size_t tries = 0; uniform.size() < count || near.size() < count; ++tries) {
    double p[3] = {0, 0, 0};
    uniformPoint(rng, D, n, p);
    const double r = radius(rng);
    if (uniform.size() < count) uniform.add(p, r);
    if (near.size() < count && tree.anyBlackWithin(tree.root(), p, 3) && !tree.anyBlackWithin(tree.root(), p, 0))
      near.add(p, r);
    if (tries > 2000 * count) throw std::runtime_error("too few points near obstacles");
  }
  return {std::move(uniform), std::move(near)};
}

// Points of every kind the exactness tests use (grid lines, half-grid points, leaf corners,
// edges and faces, the world's boundary), radii in [1, 2].
QuerySet specialPoints(const eodmc::LeafSet& leaves, int count) {
  QuerySet q;
  q.dimension = leaves.dimension;
  std::mt19937 rng(8);
  for (const auto& p : eodm::test::queryPoints(leaves, count, rng)) q.add(p.data(), radius(rng));
  return q;
}

// Each query's verdict by each standard of correct: the L1 oracle, the Euclidean one (for the
// peers; only when a method needs it) and r = 0 (inside a closed box) for point queries.
class Truth {
 public:
  Truth(const QuerySet& q, const eodm::test::Oracle& l1, const eodm::bench::EuclideanBoxOracle* euclidean) {
    for (size_t i = 0; i < q.size(); ++i) {
      const double d = l1.distance(q.point(i));
      l1_.push_back(q.radii[i] >= d);
      point_.push_back(d == 0);
      if (euclidean) euclidean_.push_back(euclidean->collides(q.point(i), q.radii[i]));
    }
  }
  const std::vector<bool>& of(const Method& m) const {
    if (m.pointQuery()) return point_;
    return m.metric() == Metric::L1 ? l1_ : euclidean_;
  }

 private:
  std::vector<bool> l1_, euclidean_, point_;
};

struct Standard {
  Csv environments, methods, queries, exactness, locations;
  explicit Standard(const std::string& dir)
      : environments(dir + "/environments.csv",
                     "environment,dimension,size,boxes,input_nodes,leaves,white,black,surface,octree_s,description"),
        methods(dir + "/methods.csv", "environment,method,metric,exact,bytes,build_s,build_runs"),
        queries(dir + "/queries.csv",
                "environment,points,method,queries,latency_ns,throughput_ns,batch_ns,latency_vs_dm,"
                "throughput_vs_dm,batch_vs_dm,collisions"),
        exactness(dir + "/exactness.csv",
                  "environment,points,method,metric,query,exact,checked,disagreements,missed,false_collisions,rate"),
        locations(dir + "/locations.csv", "environment,location,method,ns") {}
};

template <int D>
void runStandard(const Environment& env, const Options& opt, Standard& out) {
  std::fprintf(stderr, "%s: %s\n", env.name.c_str(), env.description.c_str());
  const eodmc::NodeList nodes = env.nodes();
  eodmc::LeafSet leaves;
  const auto [octreeSeconds, octreeRuns] = timedRuns([&] { leaves = eodmc::buildOctree(nodes); }, 3, 50, 0.5);
  (void)octreeRuns;
  const eodm::bench::FlatOctree<D> tree(leaves);
  out.environments.row("%s,%d,%u,%zu,%zu,%zu,%llu,%llu,%llu,%.9f,\"%s\"", env.name.c_str(), D, tree.worldSize(),
                       env.boxes.size(), nodes.nodes.size(), leaves.leaves.size(),
                       (unsigned long long)leaves.whiteCount(), (unsigned long long)leaves.blackCount,
                       (unsigned long long)tree.obstacleSurface(), octreeSeconds, env.description.c_str());

  auto methods = eodm::bench::thesisMethods<D>();
  if (D == 3)
    for (auto& peer : eodm::bench::peerMethods()) methods.push_back(std::move(peer));
  const BuildInput input{env, nodes, leaves};
  for (auto& m : methods) {
    const auto [s, runs] = timedRuns([&] { m->build(input); }, 3, 20, 1.0);
    out.methods.row("%s,%s,%s,%d,%zu,%.9f,%d", env.name.c_str(), m->name(), metricName(m->metric()), m->exact(),
                    m->memoryBytes(), s, runs);
    std::fprintf(stderr, "  %-14s %12zu bytes, built in %.6f s\n", m->name(), m->memoryBytes(), s);
  }

  auto [uniform, near] = querySets<D>(tree, opt.queries);
  const QuerySet special = specialPoints(leaves, 20000);
  const eodm::test::Oracle oracle = oracleOf(env);
  const bool anyEuclidean =
      std::any_of(methods.begin(), methods.end(), [](const auto& m) { return m->metric() == Metric::Euclidean; });
  const eodm::bench::EuclideanBoxOracle euclidean(anyEuclidean ? env.boxes : std::vector<eodm::bench::VoxelBox>{});
  const std::pair<const char*, const QuerySet*> sets[] = {{"uniform", &uniform}, {"near", &near}, {"special", &special}};
  for (const auto& [setName, set] : sets) {
    const Truth truth(*set, oracle, anyEuclidean ? &euclidean : nullptr);
    for (const auto& method : methods) {
      const Method& m = *method;
      std::vector<bool> answers(set->size());
      for (size_t i = 0; i < set->size(); ++i) answers[i] = m.collides(set->point(i), set->radii[i]);
      const eodm::bench::Disagreement d = eodm::bench::countDisagreement(truth.of(m), answers);
      out.exactness.row("%s,%s,%s,%s,%s,%d,%zu,%zu,%zu,%zu,%.6g", env.name.c_str(), setName, m.name(),
                        metricName(m.metric()), m.pointQuery() ? "point" : "sphere", m.exact(), set->size(),
                        d.total(), d.missedCollisions, d.falseCollisions, d.rate());
      if (d.total() && m.exact()) {
        exactMethodDisagreed = true;
        std::fprintf(stderr, "  ERROR: %s disagrees with the %s oracle on %zu %s queries\n", m.name(),
                     metricName(m.metric()), d.total(), setName);
      }
    }
  }

  // Timing: K rounds, each round every method and every pass once, so that the machine's
  // drift hits all methods alike.
  for (const auto& [setName, set] : sets) {
    if (set == &special) continue;
    const size_t k = methods.size();
    std::vector<std::vector<double>> dep(k), ind(k), bat(k);
    std::vector<uint64_t> hits(k);
    for (int rep = 0; rep < opt.repetitions; ++rep)
      for (size_t i = 0; i < k; ++i) {
        auto t0 = Clock::now();
        hits[i] = methods[i]->dependentPass(*set);
        dep[i].push_back(since(t0) * 1e9 / set->size());
        t0 = Clock::now();
        const uint64_t h2 = methods[i]->independentPass(*set);
        ind[i].push_back(since(t0) * 1e9 / set->size());
        t0 = Clock::now();
        const uint64_t h3 = methods[i]->batchPass(*set);
        bat[i].push_back(since(t0) * 1e9 / set->size());
        if (h2 != hits[i] || h3 != hits[i]) {
          std::fprintf(stderr, "  ERROR: %s passes disagree\n", methods[i]->name());
          exactMethodDisagreed = true;
        }
      }
    const double dm[3] = {median(dep[0]), median(ind[0]), median(bat[0])};
    for (size_t i = 0; i < k; ++i) {
      const double t[3] = {median(dep[i]), median(ind[i]), median(bat[i])};
      out.queries.row("%s,%s,%s,%zu,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%llu", env.name.c_str(), setName,
                      methods[i]->name(), set->size(), t[0], t[1], t[2], t[0] / dm[0], t[1] / dm[1], t[2] / dm[2],
                      (unsigned long long)hits[i]);
      std::fprintf(stderr, "  %-7s %-14s latency %8.1f ns, throughput %8.1f ns, batch %8.1f ns\n", setName,
                   methods[i]->name(), t[0], t[1], t[2]);
    }
  }

  // The thesis' own protocol (§4.1, Figure 4.3): 100 locations, each query run 100 times over
  // (so from warm caches), the average per query.
  {
    constexpr int kLocations = 100, kTimes = 100;
    std::vector<std::vector<std::vector<double>>> ns(kLocations, std::vector<std::vector<double>>(methods.size()));
    for (int rep = 0; rep < opt.repetitions; ++rep)
      for (int l = 0; l < kLocations; ++l)
        for (size_t i = 0; i < methods.size(); ++i) {
          const auto t0 = Clock::now();
          methods[i]->repeatPass(uniform.point(l), uniform.radii[l], kTimes);
          ns[l][i].push_back(since(t0) * 1e9 / kTimes);
        }
    for (int l = 0; l < kLocations; ++l)
      for (size_t i = 0; i < methods.size(); ++i)
        out.locations.row("%s,%d,%s,%.3f", env.name.c_str(), l, methods[i]->name(), median(ns[l][i]));
  }
}

void runScale(const Options& opt) {
  Csv scale(opt.out + "/scale.csv",
            "environment,series,size,boxes,leaves,surface,octree_s,method,bytes,build_s,build_runs,built");
  for (const Environment& env : eodm::bench::scaleSeries()) {
    const std::string series = env.name.find("density") != std::string::npos ? "density" : "fixed";
    const eodmc::NodeList nodes = env.nodes();
    eodmc::LeafSet leaves;
    const auto [octreeSeconds, octreeRuns] = timedRuns([&] { leaves = eodmc::buildOctree(nodes); }, 1, 10, 0.3);
    (void)octreeRuns;
    const uint64_t surface = eodm::bench::FlatOctree<3>(leaves).obstacleSurface();
    const uint64_t n = uint64_t{1} << env.levels;
    std::fprintf(stderr, "%s: %zu leaves, surface %llu\n", env.name.c_str(), leaves.leaves.size(),
                 (unsigned long long)surface);
    const BuildInput input{env, nodes, leaves};
    for (auto& m : eodm::bench::thesisMethods<3>()) {
      const bool dense = std::strcmp(m->name(), "DM") == 0;
      const char* prefix = "%s,%s,%llu,%zu,%zu,%llu,%.9f,%s,";
      if (dense && env.levels > 10) {  // 2 bytes a voxel: 16 GiB at 2048^3 and up
        const double bytes = 2.0 * double(n) * double(n) * double(n);
        scale.row((std::string(prefix) + "%.0f,,0,0").c_str(), env.name.c_str(), series.c_str(),
                  (unsigned long long)n, env.boxes.size(), leaves.leaves.size(), (unsigned long long)surface,
                  octreeSeconds, m->name(), bytes);
        continue;
      }
      const auto [s, runs] = timedRuns([&] { m->build(input); }, 1, 5, 0.5);
      scale.row((std::string(prefix) + "%zu,%.9f,%d,1").c_str(), env.name.c_str(), series.c_str(),
                (unsigned long long)n, env.boxes.size(), leaves.leaves.size(), (unsigned long long)surface,
                octreeSeconds, m->name(), m->memoryBytes(), s, runs);
      std::fprintf(stderr, "  %-7s %14zu bytes, built in %.3f s\n", m->name(), m->memoryBytes(), s);
      m.reset();  // free it before the next method is built
    }
  }
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
      return argv[++i];
    };
    if (a == "--part") o.part = value();
    else if (a == "--queries") o.queries = std::stoul(value());
    else if (a == "--repetitions") o.repetitions = std::stoi(value());
    else if (a == "--environments") {
      std::string list = value();
      for (size_t at = 0; at <= list.size();) {
        const size_t comma = std::min(list.find(',', at), list.size());
        o.environments.push_back(list.substr(at, comma - at));
        at = comma + 1;
      }
    }
    else if (o.out.empty() && a[0] != '-') o.out = a;
    else throw std::invalid_argument("unknown argument " + a);
  }
  if (o.out.empty() || (o.part != "standard" && o.part != "scale" && o.part != "all") || o.queries == 0 ||
      o.repetitions < 1)
    throw std::invalid_argument(
        "usage: eodm_thesis_bench OUT_DIR [--part standard|scale|all] [--queries N] [--repetitions K] "
        "[--environments NAME,NAME...]");
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Options opt = parse(argc, argv);
    if (opt.part != "scale") {
      if (*eodm::bench::missingPeers())
        std::fprintf(stderr, "peers not built, skipped: %s\n", eodm::bench::missingPeers());
      Standard out(opt.out);
      for (const auto& env : eodm::bench::standardEnvironments(2))
        if (opt.wanted(env)) runStandard<2>(env, opt, out);
      for (const auto& env : eodm::bench::standardEnvironments(3))
        if (opt.wanted(env)) runStandard<3>(env, opt, out);
    }
    if (opt.part != "standard") runScale(opt);
    return exactMethodDisagreed ? 1 : 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
}
