// Every answer against the brute-force oracle, on hundreds of random 2D and 3D maps.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>
#include <optional>
#include <random>

#include "eodm/eodm.hpp"
#include "eodm/morton.hpp"
#include "eodm_builder.hpp"
#include "compiled_map.hpp"
#include "octree.hpp"
#include "oracle.hpp"

namespace {

using eodm::test::Oracle;

struct Compiled {
  eodmc::LeafSet leaves;
  eodmc::AlignedBytes bytes;
  eodm::Map map;
};

// Which encoding of the white leaves a test exercises: the default mix, faces only (§1-4),
// candidate lists wherever possible (§6), or the default mix with Euclidean parts (§8) kept only
// where they are a box or two long, so that lists with and without them meet in one map.
enum class Encoding { Mixed, Faces, Lists, ShortEuclidean };

Compiled compile(const eodmc::NodeList& list, Encoding encoding = Encoding::Mixed) {
  eodmc::LeafSet leaves = eodmc::buildOctree(list);
  eodmc::BuildOptions options;
  if (encoding == Encoding::Faces) options.maxListLength = 0;
  if (encoding == Encoding::Lists) options.maxListLength = 511;
  if (encoding == Encoding::Mixed) options.maxLongListLength = 24;  // long lists and faces both occur
  if (encoding == Encoding::ShortEuclidean) options.maxEuclideanListLength = 2;
  eodmc::CompiledMap image = eodmc::buildEodm(leaves, list, nullptr, options);
  eodmc::AlignedBytes bytes = eodmc::serialize(image);
  eodm::Map map = eodm::Map::view(bytes.data(), bytes.size());
  return {std::move(leaves), std::move(bytes), std::move(map)};
}

bool near(double a, double b) {
  if (std::isinf(a) || std::isinf(b)) return a == b;
  return std::fabs(a - b) <= 1e-9 * std::max(1.0, std::fabs(b));
}

// The Euclidean answers at p against the brute-force oracle: distance, collides just inside and
// outside it (contact itself is not exact in floating point off the grid), closest's node and
// point. Returns the number of failures.
int checkEuclidean(const eodm::Map& map, const Oracle& oracle, const double* p, int d, int levels,
                   const std::string& what, int failuresSoFar) {
  using eodm::Metric;
  int failures = 0;
  auto fail = [&](const std::string& why) {
    if (failuresSoFar + ++failures <= 5)
      ADD_FAILURE() << what << " [euclidean] at (" << p[0] << ", " << p[1] << ", " << (d == 3 ? p[2] : 0.0) << "): " << why;
  };
  const double expect = oracle.euclidean(p);
  const double got = map.distance(p, Metric::Euclidean);
  if (!near(got, expect)) {
    fail("distance " + std::to_string(got) + ", oracle " + std::to_string(expect));
    return failures;
  }
  if (!std::isfinite(expect)) return failures;
  const double below = expect * (1 - 1e-9) - 1e-9, above = expect * (1 + 1e-9) + 1e-9;
  if (below >= 0 && map.collides(p, below, Metric::Euclidean)) fail("collides just below the distance");
  if (!map.collides(p, above, Metric::Euclidean)) fail("free just above the distance");
  if (expect == 0.0 && !map.collides(p, 0.0, Metric::Euclidean)) fail("free at contact inside an obstacle");
  const eodm::Hit h = map.closest(p, Metric::Euclidean);
  if (!h.found() || !near(h.distance, expect)) return fail("closest found=" + std::to_string(h.found())), failures;
  uint32_t base[3] = {0, 0, 0};
  if (d == 2) eodm::morton::decode<2>(h.morton, base);
  else eodm::morton::decode<3>(h.morton, base);
  eodm::test::OracleBox b{};
  const double s = std::ldexp(1.0, levels - h.depth);
  for (int a = 0; a < d; ++a) b.lo[a] = base[a], b.hi[a] = base[a] + s;
  if (!near(eodm::test::euclideanToBox(p, b, d), expect)) fail("closest node is not at the distance");
  if (expect == 0.0) return failures;  // inside: the point is the nearest free point (signed_distance_test)
  if (!near(eodm::test::euclideanToBox(h.point, b, d), 0.0)) fail("closest point is not on its node");
  double squares = 0;
  for (int a = 0; a < d; ++a) squares += (p[a] - h.point[a]) * (p[a] - h.point[a]);
  if (!near(std::sqrt(squares), expect)) fail("closest point is not at the distance");
  return failures;
}

// Checks distance, collides and closest at `count` points of every kind.
void checkMap(const eodmc::NodeList& list, int count, uint32_t seed, const std::string& what);

void checkMapEncoded(const eodmc::NodeList& list, int count, uint32_t seed, const std::string& what, Encoding enc) {
  const Oracle oracle = eodm::test::oracleOf(list);
  Compiled c = compile(list, enc);
  std::mt19937 rng(seed);
  const auto pts = eodm::test::queryPoints(c.leaves, count, rng);
  int failures = 0;
  // The same probes again through the batch calls, which must agree with the oracle too.
  std::vector<double> batchPoints, batchRadii;
  std::vector<bool> batchWant;
  std::vector<double> batchDistance;
  for (const auto& p : pts) {
    const double expect = oracle.distance(p.data());
    batchDistance.push_back(expect);
    const double got = c.map.distance(p.data());
    if (!near(got, expect)) {
      if (++failures <= 5)
        ADD_FAILURE() << what << ": distance at (" << p[0] << ", " << p[1] << ", " << p[2] << ") = " << got
                      << ", oracle " << expect;
      continue;
    }
    // collides agrees with r >= distance just below and above it, and at contact wherever the
    // arithmetic is exact (points on the half-voxel grid).
    if (std::isfinite(expect)) {
      bool halfGrid = true;
      for (int a = 0; a < list.dimension; ++a) halfGrid &= p[a] * 2 == std::floor(p[a] * 2);
      struct Probe { double r; bool want; };
      const Probe probes[] = {{expect * (1 - 1e-9) - 1e-9, false}, {expect * (1 + 1e-9) + 1e-9, true},
                              {expect, true}};
      for (const Probe& pr : probes) {
        if (pr.r < 0 || (pr.r == expect && !halfGrid)) continue;
        const bool hit = c.map.collides(p.data(), pr.r);
        batchPoints.insert(batchPoints.end(), p.begin(), p.begin() + list.dimension);
        batchRadii.push_back(pr.r);
        batchWant.push_back(pr.want);
        if (hit != pr.want && ++failures <= 5)
          ADD_FAILURE() << what << ": collides r=" << pr.r << " at (" << p[0] << ", " << p[1] << ", " << p[2]
                        << ") = " << hit << ", distance " << expect;
      }
      const eodm::Hit h = c.map.closest(p.data());
      if (!h.found() || !near(h.distance, expect)) {
        if (++failures <= 5) ADD_FAILURE() << what << ": closest found=" << h.found() << " d=" << h.distance;
      } else {
        // The reported node is black and at exactly that distance.
        uint32_t base[3] = {0, 0, 0};
        if (list.dimension == 2) eodm::morton::decode<2>(h.morton, base);
        else eodm::morton::decode<3>(h.morton, base);
        eodm::test::OracleBox b{};
        const double s = std::ldexp(1.0, list.levels - h.depth);
        for (int a = 0; a < list.dimension; ++a) b.lo[a] = base[a], b.hi[a] = base[a] + s;
        if (!near(eodm::test::l1ToBox(p.data(), b, list.dimension), expect) && ++failures <= 5)
          ADD_FAILURE() << what << ": closest node is not at the distance";
        double centre[3];
        for (int a = 0; a < 3; ++a) centre[a] = (b.lo[a] + b.hi[a]) / 2;
        if (list.dimension == 2) centre[2] = 0;
        if (oracle.distance(centre) != 0.0 && ++failures <= 5) ADD_FAILURE() << what << ": closest node is not black";
      }
    } else {
      EXPECT_FALSE(c.map.collides(p.data(), 1e9));
    }
    failures += checkEuclidean(c.map, oracle, p.data(), list.dimension, list.levels, what, failures);
    // The lower bound never exceeds the exact answer, in either metric.
    const double lower = c.map.distanceLowerBound(p.data()), exactL2 = c.map.distance(p.data(), eodm::Metric::Euclidean);
    const double lowerL2 = c.map.distanceLowerBound(p.data(), eodm::Metric::Euclidean);
    if ((!(lower >= 0 && lower <= expect) || !(lowerL2 >= 0 && lowerL2 <= exactL2)) && ++failures <= 5)
      ADD_FAILURE() << what << ": lower bounds " << lower << " and " << lowerL2 << " against " << expect << " and "
                    << exactL2;
  }
  const size_t n = batchRadii.size();
  std::unique_ptr<bool[]> hits(new bool[n]);
  std::vector<eodm::Status> status(n);
  c.map.collides(batchPoints.data(), batchRadii.data(), n, hits.get());
  c.map.check(batchPoints.data(), batchRadii.data(), n, status.data());
  for (size_t i = 0; i < n; ++i) {
    const bool statusHit = status[i] == eodm::Status::Collision;
    if ((hits[i] != batchWant[i] || statusHit != batchWant[i]) && ++failures <= 5)
      ADD_FAILURE() << what << ": batch probe " << i << " of " << n << " r=" << batchRadii[i] << " collides "
                    << hits[i] << " check " << eodm::toString(status[i]) << ", want " << batchWant[i];
  }
  std::vector<double> packed, distances(pts.size());
  for (const auto& p : pts) packed.insert(packed.end(), p.begin(), p.begin() + list.dimension);
  c.map.distance(packed.data(), pts.size(), distances.data());
  for (size_t i = 0; i < pts.size(); ++i)
    if (!near(distances[i], batchDistance[i]) && ++failures <= 5)
      ADD_FAILURE() << what << ": batch distance " << i << " = " << distances[i] << ", oracle " << batchDistance[i];
  EXPECT_EQ(failures, 0) << what;
}

void checkMap(const eodmc::NodeList& list, int count, uint32_t seed, const std::string& what) {
  checkMapEncoded(list, count, seed, what + " [faces]", Encoding::Faces);
  checkMapEncoded(list, count, seed, what + " [mixed]", Encoding::Mixed);
  checkMapEncoded(list, count / 2, seed, what + " [lists]", Encoding::Lists);
  checkMapEncoded(list, count / 2, seed, what + " [short Euclidean parts]", Encoding::ShortEuclidean);
}

TEST(Exactness, RandomBoxes2D) {
  std::mt19937 rng(1);
  for (int i = 0; i < 150; ++i) {
    const int levels = 1 + i % 8;
    auto list = eodm::test::randomBoxes(2, levels, 1 + rng() % 12, 1 + rng() % (1 << levels), rng);
    checkMap(list, 300, 1000 + i, "2D boxes #" + std::to_string(i));
  }
}

TEST(Exactness, RandomBoxes3D) {
  std::mt19937 rng(2);
  for (int i = 0; i < 120; ++i) {
    const int levels = 1 + i % 7;
    auto list = eodm::test::randomBoxes(3, levels, 1 + rng() % 10, 1 + rng() % (1 << levels), rng);
    checkMap(list, 250, 2000 + i, "3D boxes #" + std::to_string(i));
  }
}

// Large, mostly empty worlds: deep trees, distances in the tens of thousands, and bounds stored
// with a coarser unit (boundShift > 0), whose rounding must not cost exactness.
TEST(Exactness, LargeSparseWorlds) {
  std::mt19937 rng(4);
  for (int i = 0; i < 16; ++i) {
    const int d = 2 + i % 2;
    const int levels = 12 + i % 5;
    eodmc::NodeList list;
    list.dimension = d;
    list.levels = levels;
    const uint32_t n = 1u << levels;
    const int boxes = 1 + static_cast<int>(rng() % 4);
    for (int b = 0; b < boxes; ++b) {
      uint32_t lo[3], hi[3];
      for (int a = 0; a < d; ++a) {
        const uint32_t side = 1 + rng() % 40;
        lo[a] = rng() % (n - side);
        hi[a] = lo[a] + side;
      }
      eodm::test::addBox(list, lo, hi);
    }
    checkMap(list, 300, 5000 + i, "sparse d=" + std::to_string(d) + " n=" + std::to_string(levels));
  }
}

// A sparse cloud of isolated voxels and tiny boxes, as a point-cloud scan gives: the cells
// around them become mixed nodes (one list over black and white, docs/math.md §6), whose black
// points answer 0 and whose closest() names the voxel's leaf.
TEST(Exactness, SparseCloudsMakeMixedCells) {
  std::mt19937 rng(9);
  uint64_t mixed = 0;
  for (int i = 0; i < 24; ++i) {
    const int d = 2 + i % 2;
    eodmc::NodeList list;
    list.dimension = d;
    list.levels = d == 2 ? 8 + i % 3 : 6 + i % 3;
    const uint32_t n = 1u << list.levels;
    const int points = 5 + static_cast<int>(rng() % 40);
    for (int k = 0; k < points; ++k) {
      uint32_t lo[3], hi[3];
      for (int a = 0; a < d; ++a) {
        const uint32_t side = 1 + (rng() % 4 == 0 ? rng() % 3 : 0);
        lo[a] = rng() % (n - side);
        hi[a] = lo[a] + side;
      }
      eodm::test::addBox(list, lo, hi);
    }
    eodmc::BuildStats stats;
    eodmc::buildEodm(list, &stats);
    mixed += stats.mixedCells;
    checkMap(list, 300, 7000 + i, "cloud d=" + std::to_string(d) + " #" + std::to_string(i));
  }
  EXPECT_GT(mixed, 0u) << "no cloud made a mixed cell";
}

TEST(Exactness, OverlappingRandomNodes) {
  std::mt19937 rng(3);
  for (int i = 0; i < 60; ++i) {
    const int d = 2 + i % 2;
    const int levels = 2 + i % 5;
    auto list = eodm::test::randomNodes(d, levels, 1 + rng() % 40, rng);
    checkMap(list, 200, 3000 + i, "nodes #" + std::to_string(i));
  }
}

TEST(Exactness, Chessboards) {
  for (int d = 2; d <= 3; ++d)
    for (int levels = 1; levels <= (d == 2 ? 6 : 4); ++levels)
      for (int h = 0; h < levels; ++h)
        checkMap(eodm::test::chessboard(d, levels, h), 300, 40 + levels,
                 "chessboard d=" + std::to_string(d) + " n=" + std::to_string(levels) + " h=" + std::to_string(h));
}

TEST(Exactness, SpecialMaps) {
  for (int d = 2; d <= 3; ++d) {
    for (int levels : {1, 3, 6}) {
      eodmc::NodeList empty;
      empty.dimension = d;
      empty.levels = levels;
      checkMap(empty, 100, 7, "empty");
      eodmc::NodeList full = empty;
      full.nodes.push_back({0, 0});
      checkMap(full, 100, 8, "full");
      eodmc::NodeList voxel = empty;
      voxel.nodes.push_back({5 % (uint64_t{1} << (d * levels)), levels});
      checkMap(voxel, 300, 9, "one voxel");
      // Obstacles in the world's corners and along its walls.
      eodmc::NodeList corners = empty;
      const uint64_t last = (uint64_t{1} << (d * levels)) - 1;
      corners.nodes.push_back({0, levels});
      corners.nodes.push_back({last, levels});
      checkMap(corners, 300, 10, "corners");
      eodmc::NodeList wall = empty;
      const uint32_t n = 1u << levels;
      uint32_t lo[3] = {0, 0, 0}, hi[3] = {n, n, n};
      hi[0] = 1;
      eodm::test::addBox(wall, lo, hi);
      checkMap(wall, 300, 11, "wall");
    }
  }
}

// A point cloud (many scattered voxels, long candidate lists) with an extent that ends inside
// large white leaves: such a leaf meets the top grid only in part, and its split children
// beyond the grid must not be stored, or the index would not reach every node (Verify::Full).
TEST(Exactness, SplitLeavesAtTheEdgeOfTheGrid) {
  std::mt19937 rng(31);
  for (int i = 0; i < 12; ++i) {
    const int d = 2 + i % 2;
    eodmc::NodeList list;
    list.dimension = d;
    list.levels = 7;
    const uint32_t reach = 60 + rng() % 60;
    for (int k = 0; k < (d == 3 ? 400 : 150); ++k) {
      uint32_t v[3] = {0, 0, 0};
      for (int a = 0; a < d; ++a) v[a] = rng() % reach;
      list.nodes.push_back({d == 2 ? eodm::morton::encode<2>(v) : eodm::morton::encode<3>(v), list.levels});
    }
    eodmc::Extent extent;
    for (int a = 0; a < d; ++a) extent.hi[a] = reach + 1 + rng() % 5;
    list.extent = extent;
    const Oracle oracle = eodm::test::oracleOf(list);
    const eodmc::AlignedBytes bytes = eodmc::serialize(eodmc::buildEodm(list));
    eodm::OpenOptions full;
    full.verify = eodm::Verify::Full;
    std::optional<eodm::Map> map;
    ASSERT_NO_THROW(map.emplace(eodm::Map::view(bytes.data(), bytes.size(), full))) << "cloud #" << i;
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (int k = 0; k < 200; ++k) {
      double p[3] = {0, 0, 0};
      for (int a = 0; a < d; ++a) p[a] = k % 2 ? std::floor(unit(rng) * extent.hi[a] * 2) / 2 : unit(rng) * extent.hi[a];
      EXPECT_TRUE(near(map->distance(p), oracle.distance(p))) << "cloud #" << i;
    }
  }
}

// A map with an extent smaller than its cube: exact inside the closed extent (its faces and
// corners included), outside beyond it, and a file that passes the full verification.
TEST(Exactness, ExtentSmallerThanTheCube) {
  std::mt19937 rng(12);
  for (int i = 0; i < 40; ++i) {
    const int d = 2 + i % 2;
    eodmc::NodeList list = eodm::test::randomBoxes(d, 5 + i % 3, 1 + rng() % 8, 1 + rng() % 9, rng);
    const uint32_t n = 1u << list.levels;
    eodmc::Extent extent;
    for (int a = 0; a < d; ++a) {
      extent.lo[a] = rng() % (n / 2);
      extent.hi[a] = extent.lo[a] + 1 + rng() % (n - extent.lo[a]);
    }
    list.extent = extent;
    const Oracle oracle = eodm::test::oracleOf(list);
    eodmc::CompiledMap image = eodmc::buildEodm(list);
    eodmc::AlignedBytes bytes = eodmc::serialize(image);
    eodm::OpenOptions full;
    full.verify = eodm::Verify::Full;
    const eodm::Map map = eodm::Map::view(bytes.data(), bytes.size(), full);
    const std::string what = "extent map #" + std::to_string(i);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (int k = 0; k < 300; ++k) {
      double p[3] = {0, 0, 0};
      bool inside = true;
      for (int a = 0; a < d; ++a) {
        // A third on the extent's faces, a third on the grid, the rest anywhere in the cube.
        const double lo = extent.lo[a], hi = extent.hi[a];
        const int kind = rng() % 3;
        p[a] = kind == 0 ? (rng() % 2 ? lo : hi) : kind == 1 ? std::floor(unit(rng) * n * 2) / 2 : unit(rng) * n;
        inside &= p[a] >= lo && p[a] <= hi;
      }
      if (!inside) {
        EXPECT_EQ(map.check(p, 1.0), eodm::Status::Outside) << what;
        EXPECT_TRUE(std::isnan(map.distance(p))) << what;
        continue;
      }
      const double expect = oracle.distance(p);
      EXPECT_TRUE(near(map.distance(p), expect)) << what << ": " << map.distance(p) << " vs " << expect;
      const eodm::Hit h = map.closest(p);
      EXPECT_TRUE(near(h.distance, expect)) << what;
      EXPECT_TRUE(h.found() || !std::isfinite(expect)) << what;
      const double r = unit(rng) * 2 * (std::isfinite(expect) ? expect : 1.0);
      EXPECT_TRUE(near(r, expect) || map.collides(p, r) == (r >= expect)) << what << " r " << r;
    }
  }
}

// The Euclidean gradient is the derivative of the Euclidean distance where that is smooth (at
// uniform random points, off the medial surfaces almost surely); the L1 one points back at an
// obstacle point at the L1 distance. Euclidean batches equal single calls.
TEST(Exactness, GradientsAndEuclideanBatches) {
  using eodm::Metric;
  std::mt19937 rng(21);
  int compared = 0;
  for (int i = 0; i < 30; ++i) {
    const int d = 2 + i % 2;
    const eodmc::NodeList list = eodm::test::randomBoxes(d, 5 + i % 3, 1 + rng() % 8, 1 + rng() % 9, rng);
    const Oracle oracle = eodm::test::oracleOf(list);
    Compiled c = compile(list);
    const double n = std::ldexp(1.0, list.levels);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::vector<double> points, radii;
    for (int k = 0; k < 200; ++k) {
      double p[3] = {0, 0, 0};
      for (int a = 0; a < d; ++a) p[a] = unit(rng) * n;
      points.insert(points.end(), p, p + d);
      radii.push_back(unit(rng) * 4);
      double g[3];
      const double dist = oracle.euclidean(p);
      if (dist == 0.0) continue;  // inside: the signed distance's gradient (signed_distance_test)
      ASSERT_TRUE(c.map.gradient(p, Metric::Euclidean, g));
      const double h = 1e-6;
      bool smooth = true;
      double fd[3];
      for (int a = 0; a < d && smooth; ++a) {
        double plus[3] = {p[0], p[1], p[2]}, minus[3] = {p[0], p[1], p[2]};
        plus[a] += h, minus[a] -= h;
        fd[a] = (oracle.euclidean(plus) - oracle.euclidean(minus)) / (2 * h);
        // A kink within h (a medial surface, a box's corner region boundary) is not smooth.
        const double one = (oracle.euclidean(plus) - dist) / h, other = (dist - oracle.euclidean(minus)) / h;
        smooth = std::fabs(one - other) < 1e-4;
      }
      if (!smooth) continue;
      for (int a = 0; a < d; ++a) EXPECT_NEAR(g[a], fd[a], 1e-4) << "map " << i << " axis " << a;
      ++compared;
      ASSERT_TRUE(c.map.gradient(p, Metric::L1, g));
      double q[3] = {p[0], p[1], p[2]}, norm = 0;
      const double l1 = oracle.distance(p);
      for (int a = 0; a < d; ++a) q[a] -= l1 * g[a], norm += std::fabs(g[a]);
      EXPECT_NEAR(norm, 1.0, 1e-12);
      EXPECT_NEAR(oracle.distance(q), 0.0, 1e-9) << "the L1 gradient leads back to an obstacle";
    }
    const size_t count = radii.size();
    std::vector<double> distances(count);
    std::vector<eodm::Status> status(count);
    std::unique_ptr<bool[]> hits(new bool[count]);
    c.map.distance(points.data(), count, distances.data(), Metric::Euclidean);
    c.map.check(points.data(), radii.data(), count, status.data(), Metric::Euclidean);
    c.map.collides(points.data(), radii.data(), count, hits.get(), Metric::Euclidean);
    for (size_t k = 0; k < count; ++k) {
      const double* p = points.data() + k * d;
      EXPECT_EQ(distances[k], c.map.distance(p, Metric::Euclidean));
      EXPECT_EQ(status[k], c.map.check(p, radii[k], Metric::Euclidean));
      EXPECT_EQ(hits[k], status[k] != eodm::Status::Free);
    }
  }
  EXPECT_GT(compared, 1000);
}

TEST(Exactness, OutsideAndNaN) {
  std::mt19937 rng(5);
  auto list = eodm::test::randomBoxes(3, 4, 3, 5, rng);
  Compiled c = compile(list);
  const double nan = std::nan("");
  const double bad[][3] = {{-0.001, 1, 1}, {1, 16.0001, 1}, {nan, 1, 1}, {1, 1, -1e300}};
  for (const auto& p : bad) {
    EXPECT_EQ(c.map.check(p, 1.0), eodm::Status::Outside);
    EXPECT_TRUE(std::isnan(c.map.distance(p)));
    EXPECT_TRUE(c.map.collides(p, 0.0));
    EXPECT_EQ(c.map.closest(p).status, eodm::Status::Outside);
    EXPECT_EQ(c.map.check(p, 1.0, eodm::Metric::Euclidean), eodm::Status::Outside);
    EXPECT_TRUE(std::isnan(c.map.distance(p, eodm::Metric::Euclidean)));
    EXPECT_EQ(c.map.closest(p, eodm::Metric::Euclidean).status, eodm::Status::Outside);
    double g[3];
    EXPECT_FALSE(c.map.gradient(p, eodm::Metric::Euclidean, g));
    EXPECT_TRUE(std::isnan(c.map.distanceLowerBound(p)));
    EXPECT_TRUE(std::isnan(c.map.distanceLowerBound(p, eodm::Metric::Euclidean)));
  }
  const double corner[3] = {16, 16, 16};
  EXPECT_NE(c.map.check(corner, 0.0), eodm::Status::Outside);
  // The batch calls mark outside points the same way, between inside ones.
  const double mixed[] = {1, 1, 1, -0.001, 1, 1, 16, 16, 16, nan, 1, 1};
  const double radii[] = {1, 1, 0, 1};
  eodm::Status status[4];
  bool hits[4];
  c.map.check(mixed, radii, 4, status);
  c.map.collides(mixed, radii, 4, hits);
  EXPECT_EQ(status[0], c.map.check(mixed, 1.0));
  EXPECT_EQ(status[1], eodm::Status::Outside);
  EXPECT_EQ(status[2], c.map.check(corner, 0.0));
  EXPECT_EQ(status[3], eodm::Status::Outside);
  EXPECT_TRUE(hits[1] && hits[3]);
}

// The lower bound says something far from obstacles: in a large world with one small obstacle,
// most uniform points get a positive bound, at most the exact distance, and the Euclidean one
// is the L1 one over sqrt(3).
TEST(Exactness, DistanceLowerBoundIsPositiveFarFromObstacles) {
  eodmc::NodeList list;
  list.dimension = 3;
  list.levels = 8;
  const uint32_t lo[3] = {100, 120, 90}, hi[3] = {104, 124, 94};
  eodm::test::addBox(list, lo, hi);
  Compiled c = compile(list);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(0, 256);
  int positive = 0;
  for (int i = 0; i < 2000; ++i) {
    const double p[3] = {u(rng), u(rng), u(rng)};
    const double lower = c.map.distanceLowerBound(p), lowerL2 = c.map.distanceLowerBound(p, eodm::Metric::Euclidean);
    EXPECT_LE(lower, c.map.distance(p));
    EXPECT_LE(lowerL2, c.map.distance(p, eodm::Metric::Euclidean));
    EXPECT_NEAR(lowerL2, lower / std::sqrt(3.0), 1e-9 * lower);
    positive += lower > 0;
  }
  EXPECT_GT(positive, 1000);
}

// A NaN or negative radius fails closed (eodm.hpp, "Radii"): a collision at every point of the
// map, free or inside an obstacle, in both metrics, single and batch; outside, still outside.
TEST(Exactness, NaNAndNegativeRadiiCollide) {
  std::mt19937 rng(6);
  for (int d : {2, 3}) {
    Compiled c = compile(eodm::test::randomBoxes(d, 4, 3, 5, rng));
    const double nan = std::nan("");
    // Points packed d by d: one inside an obstacle, one in free space, one outside the map.
    double points[3 * 3] = {}, far[3] = {};
    bool haveInside = false, haveFree = false;
    for (int i = 0; i < 16 * 16 * 16 && !(haveInside && haveFree); ++i) {
      const double p[3] = {0.5 + i % 16, 0.5 + i / 16 % 16, d == 3 ? 0.5 + i / 256 : 0.5};
      bool& have = c.map.distance(p) == 0 ? haveInside : haveFree;
      if (!have) std::copy(p, p + d, points + (&have == &haveInside ? 0 : d)), have = true;
    }
    ASSERT_TRUE(haveInside && haveFree);
    for (int a = 0; a < d; ++a) far[a] = 16, points[2 * d + a] = -1;
    for (const double r : {nan, -1.0, -0.0 - 1e-300, -std::numeric_limits<double>::infinity()}) {
      SCOPED_TRACE(std::to_string(d) + "D radius " + std::to_string(r));
      for (const eodm::Metric metric : {eodm::Metric::L1, eodm::Metric::Euclidean}) {
        for (size_t i = 0; i < 2; ++i) {
          EXPECT_EQ(c.map.check(points + i * d, r, metric), eodm::Status::Collision);
          EXPECT_TRUE(c.map.collides(points + i * d, r, metric));
        }
        EXPECT_EQ(c.map.check(far, r, metric), eodm::Status::Collision);
        EXPECT_EQ(c.map.check(points + 2 * d, r, metric), eodm::Status::Outside);
        const double radii[3] = {r, r, r};
        eodm::Status status[3];
        bool hits[3];
        c.map.check(points, radii, 3, status, metric);
        c.map.collides(points, radii, 3, hits, metric);
        EXPECT_EQ(status[0], eodm::Status::Collision);
        EXPECT_EQ(status[1], eodm::Status::Collision);
        EXPECT_EQ(status[2], eodm::Status::Outside);
        EXPECT_TRUE(hits[0] && hits[1] && hits[2]);
      }
      EXPECT_EQ(c.map.check(points, r), eodm::Status::Collision);
    }
  }
}

}  // namespace

namespace {

// The batch calls run groups of 16 queries step by step: every answer, element by element, equals
// the single call's at batch sizes around the group boundary.
TEST(Exactness, BatchCallsEqualSingleCallsAtEveryGroupBoundary) {
  for (int d : {2, 3}) {
    std::mt19937 rng(40 + d);
    const eodmc::NodeList list = eodm::test::randomBoxes(d, d == 2 ? 7 : 5, 20, 8, rng);
    Compiled c = compile(list);
    const auto pts = eodm::test::queryPoints(c.leaves, 33, rng);
    std::uniform_real_distribution<double> radius(0.0, 3.0);
    for (size_t n : {1, 15, 16, 17, 33}) {
      std::vector<double> points, radii;
      for (size_t i = 0; i < n; ++i) {
        points.insert(points.end(), pts[i].begin(), pts[i].begin() + d);
        radii.push_back(i % 4 == 0 ? 0.0 : radius(rng));
      }
      std::vector<eodm::Status> status(n);
      std::unique_ptr<bool[]> hit(new bool[n]);
      std::vector<double> dist(n);
      c.map.check(points.data(), radii.data(), n, status.data());
      c.map.collides(points.data(), radii.data(), n, hit.get());
      c.map.distance(points.data(), n, dist.data());
      for (size_t i = 0; i < n; ++i) {
        const double* p = points.data() + i * d;
        EXPECT_EQ(status[i], c.map.check(p, radii[i])) << "d " << d << " n " << n << " i " << i;
        EXPECT_EQ(hit[i], c.map.collides(p, radii[i])) << "d " << d << " n " << n << " i " << i;
        EXPECT_EQ(dist[i], c.map.distance(p)) << "d " << d << " n " << n << " i " << i;
      }
    }
    // A point outside the world among inside ones: NaN there, as from the single call.
    std::vector<double> points(3 * d, 0.0), dist(3);
    std::copy(pts[0].begin(), pts[0].begin() + d, points.begin());
    points[d] = -1e9;
    std::copy(pts[1].begin(), pts[1].begin() + d, points.begin() + 2 * d);
    c.map.distance(points.data(), 3, dist.data());
    EXPECT_EQ(dist[0], c.map.distance(points.data()));
    EXPECT_TRUE(std::isnan(dist[1]) && std::isnan(c.map.distance(points.data() + d)));
    EXPECT_EQ(dist[2], c.map.distance(points.data() + 2 * d));
  }
}

}  // namespace
