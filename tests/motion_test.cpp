// Motion checks (docs/math.md §11) against a segment oracle of their own: per box, the distance
// along the segment is convex in t, so a ternary search finds its least value and a bisection
// its first crossing of r, to machine precision, without the runtime's piecewise solution.
// Random maps in 2D and 3D, both metrics; grazing segments at exactly r, a = b, segments leaving
// the extent and segments along faces.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <sstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "eodm/eodm.hpp"
#include "eodm_builder.hpp"
#include "compiled_map.hpp"
#include "octree.hpp"
#include "oracle.hpp"

namespace {

using eodm::Metric;
using eodm::Motion;
using eodm::Status;
using eodm::test::OracleBox;

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string text(double v) {
  std::ostringstream out;
  out << std::setprecision(17) << v;
  return out.str();
}

double toBox(const double* p, const OracleBox& b, int d, Metric metric) {
  return metric == Metric::L1 ? eodm::test::l1ToBox(p, b, d) : eodm::test::euclideanToBox(p, b, d);
}

struct SegmentOracle {
  const eodm::test::Oracle& obstacles;
  double lo[3], hi[3];  // the extent
  int d;

  // The distance from the point at t to box b.
  double along(const double* a, const double* b, double t, const OracleBox& box, Metric metric) const {
    double p[3] = {0, 0, 0};
    for (int k = 0; k < d; ++k) p[k] = a[k] + t * (b[k] - a[k]);
    return toBox(p, box, d, metric);
  }

  // The first t in [0, end] at which the distance to `box` is at most `r`, or +inf.
  double firstWithin(const double* a, const double* b, double end, const OracleBox& box, double r, Metric metric) const {
    if (along(a, b, 0, box, metric) <= r) return 0;
    double l = 0, h = end;
    for (int i = 0; i < 200; ++i) {  // the least value (convex in t)
      const double m1 = l + (h - l) / 3, m2 = h - (h - l) / 3;
      if (along(a, b, m1, box, metric) <= along(a, b, m2, box, metric)) h = m2;
      else l = m1;
    }
    const double tmin = 0.5 * (l + h);
    if (along(a, b, tmin, box, metric) > r) return kInf;
    double lo = 0, hi = tmin;  // decreasing on [0, tmin]: the first crossing
    for (int i = 0; i < 200; ++i) {
      const double mid = 0.5 * (lo + hi);
      (along(a, b, mid, box, metric) <= r ? hi : lo) = mid;
    }
    return hi;
  }

  double distanceAt(const double* a, const double* b, double t, Metric metric) const {
    double best = kInf;
    for (const OracleBox& box : obstacles.boxes) best = std::min(best, along(a, b, t, box, metric));
    return best;
  }

  // Where the segment leaves the closed extent, 1 when it stays.
  double exit(const double* a, const double* b) const {
    double t = 1;
    for (int k = 0; k < d; ++k) {
      const double dir = b[k] - a[k];
      if (dir > 0) t = std::min(t, (hi[k] - a[k]) / dir);
      if (dir < 0) t = std::min(t, (lo[k] - a[k]) / dir);
    }
    return std::max(t, 0.0);
  }

  double firstContact(const double* a, const double* b, double r, Metric metric) const {
    const double end = exit(a, b);
    double best = kInf;
    for (const OracleBox& box : obstacles.boxes) best = std::min(best, firstWithin(a, b, end, box, r, metric));
    return best;
  }
};

eodm::Map compile(const eodmc::NodeList& list, eodmc::AlignedBytes& bytes) {
  eodmc::BuildOptions options;
  options.maxLongListLength = 24;
  bytes = eodmc::serialize(eodmc::buildEodm(eodmc::buildOctree(list), list, nullptr, options));
  return eodm::Map::view(bytes.data(), bytes.size());
}

// The map's answer against the oracle: the contact is no later than the first t within
// r(1 + 1e-9) and no earlier than the first t within r(1 - 1e-9), so grazing contacts (where t
// is ill-conditioned) are judged by distance, not by t.
int checkSegment(const eodm::Map& map, const SegmentOracle& oracle, const double* a, const double* b, double r,
                 Metric metric, const std::string& what) {
  const Motion got = map.firstContact(a, b, r, metric);
  const double tol = 1e-9 * (1 + r);
  const double late = oracle.firstContact(a, b, r + tol, metric);
  const double early = oracle.firstContact(a, b, std::max(0.0, r - tol), metric);
  const double exit = oracle.exit(a, b);
  std::string why;
  if (std::isfinite(early) && got.status != Status::Collision) why = "missed a contact at " + std::to_string(early);
  else if (got.status == Status::Collision && !std::isfinite(late)) why = "a contact where there is none";
  else if (got.status == Status::Collision && !(got.t >= late - 1e-9 && (got.t <= early + 1e-9 || !std::isfinite(early))))
    why = "contact, oracle between " + text(late - got.t) + " and " + text(early - got.t) + " after it, at distance " +
          text(oracle.distanceAt(a, b, got.t, metric));
  else if (got.status == Status::Outside && !(exit < 1 && std::fabs(got.t - exit) <= 1e-9)) why = "outside at " + std::to_string(got.t);
  else if (got.status == Status::Free && (exit < 1 || std::isfinite(early))) why = "free";
  if (got.status != Status::Collision && std::isfinite(late) && !std::isfinite(early)) why.clear();  // within the tolerance
  if (map.collides(a, b, r, metric) != (got.status != Status::Free)) why = "collides() disagrees with firstContact()";
  if (why.empty()) return 0;
  ADD_FAILURE() << std::setprecision(17) << what << (metric == Metric::L1 ? " [l1]" : " [euclidean]") << " from (" << a[0] << ", " << a[1]
                << ", " << a[2] << ") to (" << b[0] << ", " << b[1] << ", " << b[2] << ") r " << r << ": " << why
                << " (status " << eodm::toString(got.status) << ", t " << got.t << ")";
  return 1;
}

double coordinate(std::mt19937& rng, double n) {
  switch (rng() % 4) {
    case 0: return std::floor(std::uniform_real_distribution<double>(0, n + 1)(rng));       // grid
    case 1: return std::floor(std::uniform_real_distribution<double>(0, 2 * n + 1)(rng)) / 2;  // half-grid
    default: return std::uniform_real_distribution<double>(0, n)(rng);
  }
}

// EODM_SOAK_MAPS=N runs N maps instead of 60 (a longer search for misses, outside the suite).
int soakMaps(int usual) {
  const char* n = std::getenv("EODM_SOAK_MAPS");
  return n ? std::max(1, std::atoi(n)) : usual;
}

TEST(Motion, RandomSegmentsEqualTheOracle) {
  std::mt19937 rng(31);
  int checked = 0, failures = 0, contacts = 0;
  for (int i = 0; i < soakMaps(60); ++i) {
    const int d = 2 + i % 2;
    const int levels = 3 + i % 4;
    const eodmc::NodeList list = eodm::test::randomBoxes(d, levels, 1 + rng() % 10, 1 + rng() % 6, rng);
    const eodm::test::Oracle obstacles = eodm::test::oracleOf(list);
    eodmc::AlignedBytes bytes;
    const eodm::Map map = compile(list, bytes);
    const double n = std::ldexp(1.0, levels);
    SegmentOracle oracle{obstacles, {0, 0, 0}, {n, n, n}, d};
    for (int k = 0; k < 60; ++k) {
      double a[3] = {0, 0, 0}, b[3] = {0, 0, 0};
      for (int c = 0; c < d; ++c) a[c] = coordinate(rng, n), b[c] = coordinate(rng, n);
      if (k % 5 == 0)  // short motions
        for (int c = 0; c < d; ++c) b[c] = std::min(n, std::max(0.0, a[c] + std::uniform_real_distribution<double>(-2, 2)(rng)));
      if (k % 6 == 5) b[rng() % d] = rng() % 2 ? n + 3 : -2;  // leaving the extent
      const double r = k % 7 == 0 ? 0.0 : k % 7 == 1 ? std::floor(rng() % 3) : std::uniform_real_distribution<double>(0, 3)(rng);
      for (Metric metric : {Metric::L1, Metric::Euclidean}) {
        failures += checkSegment(map, oracle, a, b, r, metric, "map " + std::to_string(i));
        contacts += map.firstContact(a, b, r, metric).status == Status::Collision;
        ++checked;
        if (failures > 10) FAIL();
      }
    }
  }
  EXPECT_GT(contacts, checked / 5);
  EXPECT_LT(contacts, checked);
}

// A segment parallel to a face at exactly r touches it (contact is a collision); a hair farther
// misses. Along the face itself (r = 0) it touches at once.
TEST(Motion, GrazingSegmentsAtExactlyR) {
  for (int d : {2, 3}) {
    eodmc::NodeList list;
    list.dimension = d;
    list.levels = 5;
    const uint32_t lo[3] = {10, 10, 10}, hi[3] = {14, 14, 14};
    eodm::test::addBox(list, lo, hi);
    eodmc::AlignedBytes bytes;
    const eodm::Map map = compile(list, bytes);
    for (Metric metric : {Metric::L1, Metric::Euclidean}) {
      for (double r : {0.0, 1.0, 2.5}) {
        // Along y at x = 14 + r, through the box's y range, z inside the box.
        double a[3] = {14 + r, 2, 12}, b[3] = {14 + r, 30, 12};
        const Motion m = map.firstContact(a, b, r, metric);
        EXPECT_EQ(m.status, Status::Collision) << d << "D r " << r;
        // It first touches where y reaches the box's low face at distance r (L1: y = 10 - 0 once
        // x's gap is r; L2 likewise): the point (14 + r, 10, 12), t = 8 / 28.
        EXPECT_NEAR(m.t, 8.0 / 28.0, 1e-12) << d << "D r " << r;
        double far[3] = {14 + r + 1e-6, 2, 12}, farEnd[3] = {14 + r + 1e-6, 30, 12};
        EXPECT_EQ(map.firstContact(far, farEnd, r, metric).status, Status::Free) << d << "D r " << r;
      }
      // Along a face: touching from the start.
      double a[3] = {14, 11, 12}, b[3] = {14, 13, 12};
      EXPECT_EQ(map.firstContact(a, b, 0.0, metric).status, Status::Collision);
      EXPECT_EQ(map.firstContact(a, b, 0.0, metric).t, 0.0);
    }
  }
}

// A motion that does not move is the sphere check at its point.
TEST(Motion, StillSegmentsAreSphereChecks) {
  std::mt19937 rng(32);
  for (int i = 0; i < 20; ++i) {
    const int d = 2 + i % 2;
    const eodmc::NodeList list = eodm::test::randomBoxes(d, 5, 1 + rng() % 8, 1 + rng() % 6, rng);
    eodmc::AlignedBytes bytes;
    const eodm::Map map = compile(list, bytes);
    const auto pts = eodm::test::queryPoints(eodmc::buildOctree(list), 100, rng);
    for (const auto& p : pts)
      for (Metric metric : {Metric::L1, Metric::Euclidean})
        for (double r : {0.0, 0.5, 1.0, 2.0}) {
          const bool sphere = map.collides(p.data(), r, metric);
          EXPECT_EQ(map.collides(p.data(), p.data(), r, metric), sphere) << "map " << i << " r " << r;
          if (sphere) {
            EXPECT_EQ(map.firstContact(p.data(), p.data(), r, metric).t, 0.0);
          }
        }
  }
}

// A segment leaving the extent is Outside where it leaves, unless it touches first; one that
// starts outside, or has a NaN or infinite end, is Outside at 0; a NaN or negative radius is a
// collision at 0; a segment 10^12 long ends at the extent in a bounded number of steps.
TEST(Motion, LeavingTheExtentAndBadInput) {
  eodmc::NodeList list;
  list.dimension = 3;
  list.levels = 5;
  const uint32_t lo[3] = {10, 10, 10}, hi[3] = {14, 14, 14};
  eodm::test::addBox(list, lo, hi);
  eodmc::AlignedBytes bytes;
  const eodm::Map map = compile(list, bytes);
  const double a[3] = {2, 2, 2}, out[3] = {2, 2, 66};
  Motion m = map.firstContact(a, out, 0.5);
  EXPECT_EQ(m.status, Status::Outside);
  EXPECT_NEAR(m.t, 30.0 / 64.0, 1e-12);
  EXPECT_TRUE(map.collides(a, out, 0.5, Metric::L1));
  const double through[3] = {30, 30, 30}, beyond[3] = {40, 40, 40};
  m = map.firstContact(a, beyond, 0.0);
  EXPECT_EQ(m.status, Status::Collision);
  EXPECT_NEAR(m.t, 8.0 / 38.0, 1e-12);
  EXPECT_EQ(map.firstContact(beyond, a, 0.0).status, Status::Outside);
  EXPECT_EQ(map.firstContact(beyond, a, 0.0).t, 0.0);
  const double nan = std::nan(""), inf = kInf;
  const double bad[][3] = {{nan, 1, 1}, {1, inf, 1}, {1, 1, -inf}};
  for (const auto& p : bad) {
    EXPECT_EQ(map.firstContact(p, a, 1.0).status, Status::Outside);
    EXPECT_EQ(map.firstContact(a, p, 1.0).status, Status::Outside);
    EXPECT_TRUE(map.collides(a, p, 1.0, Metric::Euclidean));
  }
  for (double r : {nan, -1.0, -inf}) {
    EXPECT_EQ(map.firstContact(a, through, r).status, Status::Collision);
    EXPECT_EQ(map.firstContact(a, through, r, Metric::Euclidean).t, 0.0);
  }
  const double huge[3] = {2, 2, 1e12}, hugeDown[3] = {1e12, -1e12, 3};
  EXPECT_EQ(map.firstContact(a, huge, 1.0).status, Status::Outside);
  EXPECT_EQ(map.firstContact(a, hugeDown, 1.0, Metric::Euclidean).status, Status::Outside);
  // So long that the squares of its components overflow (map_fuzzer found it): an infinite
  // length made no piece ever short enough to solve, and the halving ran on without end.
  const double overflowing[3] = {1e200, 1e200, 1e200};
  for (const Metric metric : {Metric::L1, Metric::Euclidean}) {
    EXPECT_NE(map.firstContact(a, overflowing, 1.0, metric).status, Status::Free);  // it meets a box or leaves
    EXPECT_TRUE(map.collides(a, overflowing, 1.0, metric));
  }
  EXPECT_EQ(map.firstContact(a, through, inf).status, Status::Collision);  // an infinite sphere holds everything
}

TEST(Motion, BatchesEqualSingleCalls) {
  std::mt19937 rng(33);
  const eodmc::NodeList list = eodm::test::randomBoxes(3, 5, 12, 6, rng);
  eodmc::AlignedBytes bytes;
  const eodm::Map map = compile(list, bytes);
  std::vector<double> from, to, radii;
  for (int i = 0; i < 100; ++i) {
    for (int c = 0; c < 3; ++c) from.push_back(coordinate(rng, 32)), to.push_back(coordinate(rng, 32));
    radii.push_back(std::uniform_real_distribution<double>(0, 2)(rng));
  }
  for (Metric metric : {Metric::L1, Metric::Euclidean}) {
    std::vector<Motion> motions(100);
    std::unique_ptr<bool[]> hits(new bool[100]);
    map.firstContact(from.data(), to.data(), radii.data(), 100, motions.data(), metric);
    map.collides(from.data(), to.data(), radii.data(), 100, hits.get(), metric);
    for (int i = 0; i < 100; ++i) {
      const Motion one = map.firstContact(&from[3 * i], &to[3 * i], radii[i], metric);
      EXPECT_EQ(motions[i].status, one.status);
      EXPECT_TRUE(motions[i].t == one.t || (std::isnan(one.t) && std::isnan(motions[i].t)));
      EXPECT_EQ(hits[i], one.status != Status::Free);
    }
  }
}

}  // namespace
