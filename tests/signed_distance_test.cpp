// The signed distance (docs/math.md §10) against a brute force of its own: inside an obstacle,
// minus the distance to the nearest free voxel of the extent, found by testing every voxel.
// Random maps in 2D and 3D, all three encodings, thin walls, chessboards, extents smaller than
// the cube; points at black leaves' centres, corners and faces, surfaces, grid lines and
// half-grid points; the closest point, the gradient and its tie rule on surfaces.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "eodm/eodm.hpp"
#include "eodm/morton.hpp"
#include "eodm_builder.hpp"
#include "compiled_map.hpp"
#include "octree.hpp"
#include "oracle.hpp"

namespace {

using eodm::Metric;
using eodm::test::OracleBox;

constexpr Metric kMetrics[] = {Metric::L1, Metric::Euclidean};

double toBox(const double* p, const OracleBox& b, int d, Metric metric) {
  return metric == Metric::L1 ? eodm::test::l1ToBox(p, b, d) : eodm::test::euclideanToBox(p, b, d);
}

// Every voxel of the extent that no obstacle holds, as a unit box; and the signed distance by
// brute force over them and over the obstacle boxes.
struct SignedOracle {
  eodm::test::Oracle obstacles;
  std::vector<OracleBox> free;

  SignedOracle(const eodmc::NodeList& list) : obstacles(eodm::test::oracleOf(list)) {
    const int d = list.dimension;
    const uint32_t n = 1u << list.levels;
    uint32_t lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
    for (int a = 0; a < d; ++a) lo[a] = list.extent ? list.extent->lo[a] : 0, hi[a] = list.extent ? list.extent->hi[a] : n;
    for (uint32_t z = lo[2]; z < hi[2]; ++z)
      for (uint32_t y = lo[1]; y < hi[1]; ++y)
        for (uint32_t x = lo[0]; x < hi[0]; ++x) {
          const double centre[3] = {x + 0.5, y + 0.5, z + 0.5};
          if (obstacles.distance(centre) == 0.0) continue;
          OracleBox b{};
          const uint32_t c[3] = {x, y, z};
          for (int a = 0; a < d; ++a) b.lo[a] = c[a], b.hi[a] = c[a] + 1.0;
          free.push_back(b);
        }
  }

  double distance(const double* p, Metric metric) const {
    return metric == Metric::L1 ? obstacles.distance(p) : obstacles.euclidean(p);
  }

  double freeDistance(const double* p, Metric metric) const {
    double best = std::numeric_limits<double>::infinity();
    for (const OracleBox& b : free) best = std::min(best, toBox(p, b, obstacles.d, metric));
    return best;
  }

  double signedDistance(const double* p, Metric metric) const {
    const double d = distance(p, metric);
    return d > 0 ? d : -freeDistance(p, metric);
  }
};

bool near(double a, double b) {
  if (std::isinf(a) || std::isinf(b)) return a == b;
  return std::fabs(a - b) <= 1e-9 * std::max(1.0, std::fabs(b));
}

eodm::Map compile(const eodmc::NodeList& list, int encoding, eodmc::AlignedBytes& bytes) {
  const eodmc::LeafSet leaves = eodmc::buildOctree(list);
  eodmc::BuildOptions options;
  if (encoding == 0) options.maxListLength = 0;           // faces everywhere
  if (encoding == 1) options.maxLongListLength = 24;      // lists, faces and mixed cells
  if (encoding == 2) options.maxListLength = 511;         // lists wherever possible
  bytes = eodmc::serialize(eodmc::buildEodm(leaves, list, nullptr, options));
  return eodm::Map::view(bytes.data(), bytes.size());
}

// Points where the signed distance is hard: black leaves' centres, corners, edges and faces
// (deep inside obstacles and on their surfaces), and the generic mix of queryPoints().
std::vector<std::array<double, 3>> signedQueryPoints(const eodmc::NodeList& list, int count, std::mt19937& rng) {
  const eodmc::LeafSet leaves = eodmc::buildOctree(list);
  std::vector<std::array<double, 3>> pts = eodm::test::queryPoints(leaves, count, rng);
  std::vector<const eodmc::Leaf*> black;
  for (const eodmc::Leaf& l : leaves.leaves)
    if (l.black) black.push_back(&l);
  if (black.empty()) return pts;
  for (int i = 0; i < count; ++i) {
    const eodmc::Leaf& l = *black[rng() % black.size()];
    uint32_t base[3] = {0, 0, 0};
    if (list.dimension == 2) eodm::morton::decode<2>(l.morton, base);
    else eodm::morton::decode<3>(l.morton, base);
    const double s = std::ldexp(1.0, l.height);
    std::array<double, 3> p{0, 0, 0};
    for (int a = 0; a < list.dimension; ++a) {
      const int choice = rng() % 5;
      p[a] = base[a] + (choice == 0 ? 0.0 : choice == 1 ? s : choice == 2 ? s / 2 : s * (rng() % 1000) / 1000.0);
    }
    pts.push_back(p);
  }
  return pts;
}

// Every signed answer at the points against the oracle; returns the number of failures.
int checkSigned(const eodm::Map& map, const SignedOracle& oracle, const std::vector<std::array<double, 3>>& pts,
                int d, const std::string& what) {
  int failures = 0;
  auto fail = [&](const double* p, Metric metric, const std::string& why) {
    if (++failures <= 5)
      ADD_FAILURE() << what << (metric == Metric::L1 ? " [l1]" : " [euclidean]") << " at (" << p[0] << ", " << p[1]
                    << ", " << p[2] << "): " << why;
  };
  for (Metric metric : kMetrics) {
    std::vector<double> packed;
    std::vector<double> want;
    for (const auto& pt : pts) {
      const double* p = pt.data();
      packed.insert(packed.end(), p, p + d);
      const double expect = oracle.signedDistance(p, metric);
      want.push_back(expect);
      const double got = map.signedDistance(p, metric);
      if (!near(got, expect)) {
        fail(p, metric, "signed distance " + std::to_string(got) + ", oracle " + std::to_string(expect));
        continue;
      }
      const eodm::Hit h = map.closest(p, metric);
      if (!near(h.signedDistance, expect)) fail(p, metric, "closest's signed distance " + std::to_string(h.signedDistance));
      if (!(expect < 0) || !std::isfinite(expect)) continue;
      // Inside: the closest point is a free point at minus the signed distance.
      double reach[3] = {0, 0, 0}, l1 = 0, squares = 0;
      for (int a = 0; a < d; ++a) reach[a] = h.point[a] - p[a], l1 += std::fabs(reach[a]), squares += reach[a] * reach[a];
      const double length = metric == Metric::L1 ? l1 : std::sqrt(squares);
      if (!near(length, -expect)) fail(p, metric, "closest point at " + std::to_string(length));
      if (!near(oracle.freeDistance(h.point, metric), 0.0)) fail(p, metric, "closest point is not free");
      // The gradient leads to it: moving along it by e < |signed| raises the signed distance by e.
      double g[3] = {0, 0, 0};
      if (!map.gradient(p, metric, g)) {
        fail(p, metric, "no gradient inside");
        continue;
      }
      const double e = std::min(0.25, -expect / 2);
      double q[3] = {p[0], p[1], p[2]};
      for (int a = 0; a < d; ++a) q[a] += e * g[a];
      if (std::fabs(oracle.signedDistance(q, metric) - (expect + e)) > 1e-9 * (1 + std::fabs(expect)))
        fail(p, metric, "the gradient does not lead out: " + std::to_string(oracle.signedDistance(q, metric)));
    }
    std::vector<double> batch(pts.size());
    map.signedDistance(packed.data(), pts.size(), batch.data(), metric);
    for (size_t i = 0; i < pts.size(); ++i)
      if (!near(batch[i], want[i])) fail(pts[i].data(), metric, "batch signed distance " + std::to_string(batch[i]));
  }
  return failures;
}

void checkList(const eodmc::NodeList& list, int count, uint32_t seed, const std::string& what) {
  const SignedOracle oracle(list);
  std::mt19937 rng(seed);
  const auto pts = signedQueryPoints(list, count, rng);
  for (int encoding = 0; encoding < 3; ++encoding) {
    eodmc::AlignedBytes bytes;
    const eodm::Map map = compile(list, encoding, bytes);
    EXPECT_EQ(checkSigned(map, oracle, pts, list.dimension, what + " encoding " + std::to_string(encoding)), 0);
  }
}

TEST(SignedDistance, RandomBoxes) {
  std::mt19937 rng(7);
  for (int i = 0; i < 60; ++i) {
    const int d = 2 + i % 2;
    const int levels = d == 2 ? 2 + i % 5 : 2 + i % 4;
    auto list = eodm::test::randomBoxes(d, levels, 1 + rng() % 12, 1 + rng() % (1 << levels), rng);
    checkList(list, 60, 100 + i, std::to_string(d) + "D boxes #" + std::to_string(i));
  }
}

// Walls one voxel thick: every inside point is within half a voxel of free space.
TEST(SignedDistance, ThinWalls) {
  std::mt19937 rng(8);
  for (int i = 0; i < 16; ++i) {
    const int d = 2 + i % 2;
    eodmc::NodeList list;
    list.dimension = d;
    list.levels = d == 2 ? 5 : 4;
    const uint32_t n = 1u << list.levels;
    for (int w = 0; w < 3; ++w) {
      uint32_t lo[3] = {0, 0, 0}, hi[3] = {n, n, n};
      const int axis = rng() % d;
      lo[axis] = rng() % n, hi[axis] = lo[axis] + 1;
      eodm::test::addBox(list, lo, hi);
    }
    checkList(list, 80, 200 + i, "thin walls #" + std::to_string(i));
  }
}

TEST(SignedDistance, ChessboardsAndFullMaps) {
  for (int d : {2, 3}) {
    checkList(eodm::test::chessboard(d, d == 2 ? 4 : 3, 0), 80, 300 + d, "voxel chessboard");
    checkList(eodm::test::chessboard(d, d == 2 ? 5 : 4, 1), 80, 310 + d, "chessboard of 2-cubes");
    eodmc::NodeList full;
    full.dimension = d;
    full.levels = 3;
    full.nodes.push_back({0, 0});
    checkList(full, 40, 320 + d, "full map (no free point: -inf inside)");
  }
}

// Free space beyond the extent does not count: an obstacle against the extent's face is left
// only through the extent's own free voxels.
TEST(SignedDistance, ExtentSmallerThanTheCube) {
  std::mt19937 rng(9);
  for (int i = 0; i < 24; ++i) {
    const int d = 2 + i % 2;
    eodmc::NodeList list = eodm::test::randomBoxes(d, d == 2 ? 5 : 4, 1 + rng() % 8, 1 + rng() % 9, rng);
    const uint32_t n = 1u << list.levels;
    eodmc::Extent extent;
    for (int a = 0; a < d; ++a) {
      extent.lo[a] = rng() % (n / 2);
      extent.hi[a] = extent.lo[a] + 1 + rng() % (n - extent.lo[a]);
    }
    list.extent = extent;
    const SignedOracle oracle(list);
    std::mt19937 prng(400 + i);
    std::vector<std::array<double, 3>> pts;
    for (const auto& p : signedQueryPoints(list, 80, prng)) {
      bool inside = true;
      for (int a = 0; a < d; ++a) inside &= p[a] >= extent.lo[a] && p[a] <= extent.hi[a];
      if (inside) pts.push_back(p);
    }
    for (int encoding = 0; encoding < 3; ++encoding) {
      eodmc::AlignedBytes bytes;
      const eodm::Map map = compile(list, encoding, bytes);
      EXPECT_EQ(checkSigned(map, oracle, pts, d, "extent map #" + std::to_string(i)), 0);
    }
  }
}

// On a surface the signed distance is 0 and the gradient leads into free space (the tie rule of
// docs/math.md §10): a small step along it ends outside every obstacle.
TEST(SignedDistance, GradientOnSurfacesLeadsOut) {
  std::mt19937 rng(10);
  int surfaces = 0;
  for (int i = 0; i < 40; ++i) {
    const int d = 2 + i % 2;
    auto list = eodm::test::randomBoxes(d, d == 2 ? 5 : 4, 2 + rng() % 10, 1 + rng() % 6, rng);
    const SignedOracle oracle(list);
    eodmc::AlignedBytes bytes;
    const eodm::Map map = compile(list, 1, bytes);
    std::mt19937 prng(500 + i);
    for (const auto& pt : signedQueryPoints(list, 100, prng)) {
      const double* p = pt.data();
      for (Metric metric : kMetrics) {
        if (oracle.signedDistance(p, metric) != 0.0 || oracle.free.empty()) continue;
        ++surfaces;
        EXPECT_EQ(map.signedDistance(p, metric), 0.0);
        double g[3] = {0, 0, 0};
        ASSERT_TRUE(map.gradient(p, metric, g)) << "map " << i;
        double q[3] = {p[0], p[1], p[2]};
        for (int a = 0; a < d; ++a) q[a] += 1e-3 * g[a];
        bool inExtent = true;
        for (int a = 0; a < d; ++a) inExtent &= q[a] >= 0 && q[a] <= (1u << list.levels);
        if (inExtent) { EXPECT_GT(oracle.distance(q, metric), 0.0) << "map " << i << " at (" << p[0] << ", " << p[1] << ", " << p[2] << ")"; }
      }
    }
  }
  EXPECT_GT(surfaces, 200);
}

TEST(SignedDistance, OutsideIsNaN) {
  std::mt19937 rng(11);
  auto list = eodm::test::randomBoxes(3, 4, 3, 5, rng);
  eodmc::AlignedBytes bytes;
  const eodm::Map map = compile(list, 1, bytes);
  const double bad[][3] = {{-0.001, 1, 1}, {1, 16.0001, 1}, {std::nan(""), 1, 1}, {1, 1, -1e300}};
  for (const auto& p : bad)
    for (Metric metric : kMetrics) {
      EXPECT_TRUE(std::isnan(map.signedDistance(p, metric)));
      EXPECT_TRUE(std::isnan(map.closest(p, metric).signedDistance));
    }
}

}  // namespace
