// An atlas against the single map built from the same source (docs/atlas.md, "Exact"): the points
// it is asked at, and every query compared, as tests/atlas_test.cpp and the update, sync and cap
// tests use it.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "eodm/atlas.hpp"
#include "eodm/eodm.hpp"
#include "eodm/morton.hpp"
#include "eodmc/node_list.hpp"
#include "oracle.hpp"

namespace eodm::test {

// The source's extent in voxels (the whole cube when it has none), per axis [lo, hi).
inline void extentVoxels(const eodmc::NodeList& list, uint32_t* lo, uint32_t* hi) {
  for (int a = 0; a < list.dimension; ++a) {
    lo[a] = list.extent ? list.extent->lo[a] : 0;
    hi[a] = list.extent ? list.extent->hi[a] : 1u << list.levels;
  }
}

// Points of every kind in the extent [lo, hi) (voxels): uniform, on tile faces (and just off
// them), on the half-voxel grid, on the extent's boundary; tile edges and corners come from
// several axes landing on faces at once.
inline std::vector<std::array<double, 3>> atlasPoints(int d, const uint32_t* lo, const uint32_t* hi, int tileLevels, int count,
                                                      std::mt19937& rng) {
  std::vector<std::array<double, 3>> out;
  const double edge = std::ldexp(1.0, tileLevels);
  for (int i = 0; i < count; ++i) {
    std::array<double, 3> p{0, 0, 0};
    for (int a = 0; a < d; ++a) {
      std::uniform_real_distribution<double> u(lo[a], hi[a]);
      const double x = u(rng);
      switch (rng() % 6) {
        case 0: p[a] = x; break;
        case 1: case 2: p[a] = std::min<double>(hi[a], std::round(x / edge) * edge); break;  // a tile face
        case 3: p[a] = std::min<double>(hi[a], std::max<double>(lo[a], std::round(x / edge) * edge + ((rng() % 2) ? 1e-7 : -1e-7))); break;
        case 4: p[a] = std::floor(x) + 0.5 * (rng() % 2); break;
        default: p[a] = (rng() % 2) ? lo[a] : hi[a]; break;
      }
    }
    out.push_back(p);
  }
  return out;
}

struct AtlasCounts {
  long points = 0, distanceChecks = 0, bitwise = 0, exactArithmetic = 0, collisionChecks = 0, closestChecks = 0;
};

// Every query of `atlas` at `count` points of every kind (atlasPoints) against the single map of
// the same source, in both metrics: distances bit for bit where the arithmetic is exact and
// within 1e-12 elsewhere, checks and collides equal (contact decided exactly only on the exact
// grid), closest at the distance with its point at that distance, the batch check equal.
inline void expectAtlasIsTheMap(const eodm::Atlas& atlas, const eodm::Map& map, const eodmc::NodeList& list, int tileLevels,
                                int count, uint32_t seed, const std::string& what, AtlasCounts& counts) {
  const int d = list.dimension;
  uint32_t lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  extentVoxels(list, lo, hi);
  std::mt19937 rng(seed);
  int failures = 0;
  auto fail = [&](const std::array<double, 3>& p, const std::string& why) {
    if (++failures <= 5)
      ADD_FAILURE() << what << " at (" << p[0] << ", " << p[1] << ", " << p[2] << "): " << why;
  };
  std::vector<double> packed, radii;
  std::vector<eodm::Status> want;
  for (const auto& v : atlasPoints(d, lo, hi, tileLevels, count, rng)) {
    std::array<double, 3> p{0, 0, 0};
    for (int a = 0; a < d; ++a) p[a] = list.origin[a] + v[a] * list.voxelSize;
    ++counts.points;
    for (eodm::Metric metric : {eodm::Metric::L1, eodm::Metric::Euclidean}) {
      const char* name = metric == eodm::Metric::L1 ? "L1" : "euclidean";
      const double expect = map.distance(p.data(), metric), got = atlas.distance(p.data(), metric);
      ++counts.distanceChecks;
      // The same real number, but the tile's encoding may sum it in another order than the
      // single map's: bit for bit where the arithmetic is exact (voxel units on the half grid),
      // within a few units in the last place elsewhere (docs/atlas.md, "Exact").
      bool exactArithmetic = list.voxelSize == 1 && list.origin[0] == 0 && list.origin[1] == 0 && list.origin[2] == 0;
      for (int a = 0; a < d; ++a) exactArithmetic &= v[a] * 2 == std::floor(v[a] * 2);
      const bool same = got == expect || (std::isnan(got) && std::isnan(expect));
      counts.bitwise += same;
      counts.exactArithmetic += exactArithmetic;
      if (!same && (exactArithmetic || !(std::fabs(got - expect) <= 1e-12 * std::max(1.0, std::fabs(expect))))) {
        char text[160];
        std::snprintf(text, sizeof text, "%s distance %.17g, single map %.17g", name, got, expect);
        fail(p, text);
        continue;
      }
      if (!std::isfinite(expect)) continue;
      for (double r : {expect * (1 - 1e-9) - 1e-9, expect * (1 + 1e-9) + 1e-9, expect}) {
        if (r < 0 || (r == expect && !exactArithmetic)) continue;  // contact is decided exactly only there
        const Status s = map.check(p.data(), r, metric);
        ++counts.collisionChecks;
        if (atlas.check(p.data(), r, metric) != s) fail(p, std::string(name) + " check r=" + std::to_string(r));
        if (atlas.collides(p.data(), r, metric) != (s != eodm::Status::Free)) fail(p, std::string(name) + " collides");
        if (metric == eodm::Metric::L1) {
          packed.insert(packed.end(), p.begin(), p.begin() + d);
          radii.push_back(r);
          want.push_back(s);
        }
      }
      const eodm::Hit h = atlas.closest(p.data(), metric);
      ++counts.closestChecks;
      if (!h.found() || std::fabs(h.distance - expect) > 1e-9 * std::max(1.0, expect)) {
        fail(p, std::string(name) + " closest " + std::to_string(h.distance));
        continue;
      }
      double l1 = 0, squares = 0;
      for (int a = 0; a < d; ++a) l1 += std::fabs(p[a] - h.point[a]), squares += (p[a] - h.point[a]) * (p[a] - h.point[a]);
      const double to = metric == eodm::Metric::L1 ? l1 : std::sqrt(squares);
      if (expect > 0 && std::fabs(to - expect) > 1e-9 * std::max(1.0, expect)) fail(p, std::string(name) + " closest point");
    }
  }
  std::vector<eodm::Status> got(radii.size());
  atlas.check(packed.data(), radii.data(), radii.size(), got.data());
  for (size_t i = 0; i < radii.size(); ++i)
    if (got[i] != want[i] && ++failures <= 5) ADD_FAILURE() << what << ": batch check " << i;
  EXPECT_EQ(failures, 0) << what;
}

// Points inside and on the list's obstacles (voxels): in a node, on its faces, edges and
// corners, and its centre (deep inside a large one).
inline std::vector<std::array<double, 3>> obstaclePoints(const eodmc::NodeList& list, int count, std::mt19937& rng) {
  std::vector<std::array<double, 3>> out;
  if (list.nodes.empty()) return out;
  const int d = list.dimension;
  for (int i = 0; i < count; ++i) {
    const eodmc::BlackNode& n = list.nodes[rng() % list.nodes.size()];
    uint32_t base[3] = {0, 0, 0};
    if (d == 2) eodm::morton::decode<2>(n.morton, base);
    else eodm::morton::decode<3>(n.morton, base);
    const double size = std::ldexp(1.0, list.levels - n.depth);
    std::array<double, 3> p{0, 0, 0};
    const int kind = static_cast<int>(rng() % 4);
    for (int a = 0; a < d; ++a) {
      const double u = std::uniform_real_distribution<double>(0, size)(rng);
      switch (kind) {
        case 0: p[a] = base[a] + u; break;                                              // anywhere in it
        case 1: p[a] = base[a] + ((rng() % 3) ? std::floor(u) + 0.5 : std::floor(u)); break;  // the half grid
        case 2: p[a] = base[a] + ((rng() % 2) ? 0.0 : size); break;                     // a corner
        default: p[a] = base[a] + 0.5 * size; break;                                    // the centre
      }
    }
    out.push_back(p);
  }
  return out;
}

struct SignedCounts {
  long points = 0, inside = 0, signedChecks = 0, signedBitwise = 0, gradients = 0, gradientsEqual = 0, gradientTies = 0,
       surfaces = 0, closestInside = 0;
};

// The signed distance, the gradient and closest() inside obstacles of `atlas` against the
// single map, in both metrics, at the points of atlasPoints and obstaclePoints: signed
// distances within 1e-9 relative (counted bit for bit), the batch form equal to the single
// one, gradients equal to the map's or, where the nearest point is not unique, the vector of
// another nearest point (p - s g is an obstacle point outside, a free point inside, at |s|
// from p), and on a surface equal (the free voxels' rule is deterministic).
inline void expectAtlasSignedIsTheMap(const eodm::Atlas& atlas, const eodm::Map& map, const eodmc::NodeList& list,
                                      int tileLevels, int count, uint32_t seed, const std::string& what,
                                      SignedCounts& counts) {
  const int d = list.dimension;
  uint32_t lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  extentVoxels(list, lo, hi);
  std::mt19937 rng(seed);
  std::vector<std::array<double, 3>> voxels = atlasPoints(d, lo, hi, tileLevels, count, rng);
  for (const auto& v : obstaclePoints(list, count, rng)) voxels.push_back(v);
  int failures = 0;
  auto fail = [&](const std::array<double, 3>& p, const std::string& why) {
    if (++failures <= 8) ADD_FAILURE() << what << " at (" << p[0] << ", " << p[1] << ", " << p[2] << "): " << why;
  };
  auto near = [](double x, double y) {
    return x == y || (std::isnan(x) && std::isnan(y)) || std::fabs(x - y) <= 1e-9 * std::max(1.0, std::fabs(y));
  };
  std::vector<double> packed;
  std::vector<double> want[2];
  for (const auto& v : voxels) {
    std::array<double, 3> p{0, 0, 0};
    for (int a = 0; a < d; ++a) p[a] = list.origin[a] + v[a] * list.voxelSize;
    packed.insert(packed.end(), p.begin(), p.begin() + d);
    ++counts.points;
    for (eodm::Metric metric : {eodm::Metric::L1, eodm::Metric::Euclidean}) {
      const bool l1 = metric == eodm::Metric::L1;
      const char* name = l1 ? "L1" : "euclidean";
      const double expect = map.signedDistance(p.data(), metric), got = atlas.signedDistance(p.data(), metric);
      want[l1 ? 0 : 1].push_back(expect);
      ++counts.signedChecks;
      counts.signedBitwise += got == expect || (std::isnan(got) && std::isnan(expect));
      counts.inside += expect < 0;
      char text[200];
      if (!near(got, expect)) {
        std::snprintf(text, sizeof text, "%s signed distance %.17g, single map %.17g", name, got, expect);
        fail(p, text);
        continue;
      }
      double gm[3] = {0, 0, 0}, ga[3] = {0, 0, 0};
      const bool hm = map.gradient(p.data(), metric, gm), ha = atlas.gradient(p.data(), metric, ga);
      ++counts.gradients;
      if (hm != ha) {
        fail(p, std::string(name) + " gradient " + (ha ? "found" : "not found") + ", the map's " + (hm ? "found" : "not"));
        continue;
      }
      bool equal = true;
      for (int a = 0; a < d; ++a) equal &= std::fabs(gm[a] - ga[a]) <= 1e-9;
      counts.gradientsEqual += hm && equal;
      if (hm && expect == 0) {
        ++counts.surfaces;
        if (!equal) fail(p, std::string(name) + " gradient on a surface differs from the map's");
      } else if (hm && !equal) {
        // Another nearest point: q = p - s g lies at |s| from p by construction; it must be an
        // obstacle point outside, a free point inside.
        double q[3] = {0, 0, 0};
        for (int a = 0; a < d; ++a) q[a] = p[a] - expect * ga[a];
        const double tolerance = 1e-9 * std::max(1.0, std::fabs(expect));
        const bool valid = expect > 0 ? map.distance(q, metric) <= tolerance : map.signedDistance(q, metric) >= -tolerance;
        ++counts.gradientTies;
        if (!valid) {
          std::snprintf(text, sizeof text, "%s gradient (%g, %g, %g), the map's (%g, %g, %g), leads to no nearest point",
                        name, ga[0], ga[1], ga[2], gm[0], gm[1], gm[2]);
          fail(p, text);
        }
      }
      if (expect <= 0) {
        const eodm::Hit h = atlas.closest(p.data(), metric), hmap = map.closest(p.data(), metric);
        ++counts.closestInside;
        if (!near(h.signedDistance, hmap.signedDistance) || h.found() != hmap.found()) {
          std::snprintf(text, sizeof text, "%s closest signed distance %.17g, single map %.17g", name, h.signedDistance,
                        hmap.signedDistance);
          fail(p, text);
        } else if (std::isfinite(expect) && expect < 0) {
          double l1n = 0, squares = 0;
          for (int a = 0; a < d; ++a) l1n += std::fabs(p[a] - h.point[a]), squares += (p[a] - h.point[a]) * (p[a] - h.point[a]);
          const double to = l1 ? l1n : std::sqrt(squares);
          const double tolerance = 1e-9 * std::max(1.0, -expect);
          if (std::fabs(to + expect) > tolerance || map.signedDistance(h.point, metric) < -tolerance)
            fail(p, std::string(name) + " closest point inside is not a nearest free point");
        }
      }
    }
  }
  for (int k = 0; k < 2; ++k) {
    std::vector<double> got(voxels.size());
    atlas.signedDistance(packed.data(), voxels.size(), got.data(), k == 0 ? eodm::Metric::L1 : eodm::Metric::Euclidean);
    for (size_t i = 0; i < got.size(); ++i)
      if (!near(got[i], want[k][i]) && ++failures <= 8) ADD_FAILURE() << what << ": batch signed distance " << i;
  }
  EXPECT_EQ(failures, 0) << what;
}

struct MotionCounts {
  long segments = 0, motions = 0, collisions = 0, outside = 0, free = 0, bitwise = 0, grazing = 0;
};

// Segments of every kind in the extent [lo, hi) (voxels), with their radii: between points of
// atlasPoints (crossing tile borders), a = b, ends beyond the extent, and grazing ones that pass
// an obstacle box at exactly r along an axis.
struct VoxelSegment {
  std::array<double, 3> a, b;
  double r;
  bool grazing;
};

inline std::vector<VoxelSegment> atlasSegments(const eodmc::NodeList& list, const uint32_t* lo, const uint32_t* hi,
                                               int tileLevels, int count, std::mt19937& rng) {
  const int d = list.dimension;
  std::vector<VoxelSegment> out;
  const auto ends = atlasPoints(d, lo, hi, tileLevels, 2 * count, rng);
  const double edge = std::ldexp(1.0, tileLevels);
  for (int i = 0; i < count; ++i) {
    VoxelSegment s{ends[2 * i], ends[2 * i + 1], 0, false};
    const int kind = static_cast<int>(rng() % 6);
    if (kind == 0) s.b = s.a;  // a = b
    if (kind == 1)             // the end beyond the extent
      for (int a = 0; a < d; ++a) s.b[a] = s.a[a] + (s.b[a] - s.a[a]) * 3 + (rng() % 2 ? 7.0 : -7.0);
    if (kind == 2)  // short, across a tile border
      for (int a = 0; a < d; ++a) s.b[a] = std::min<double>(hi[a], std::max<double>(lo[a], s.a[a] + (rng() % 5) - 2.0));
    s.r = (rng() % 4 == 0) ? 0.0 : std::uniform_real_distribution<double>(0, 0.75 * edge)(rng);
    if (kind == 3) s.r = std::floor(s.r * 2) / 2;  // on the half grid
    out.push_back(s);
  }
  // Grazing: along axis 0 past a node's face at gap r on axis 1 (the other axes inside it).
  for (int i = 0; i < count / 4 && !list.nodes.empty(); ++i) {
    const eodmc::BlackNode& n = list.nodes[rng() % list.nodes.size()];
    uint32_t base[3] = {0, 0, 0};
    if (d == 2) eodm::morton::decode<2>(n.morton, base);
    else eodm::morton::decode<3>(n.morton, base);
    const double size = std::ldexp(1.0, list.levels - n.depth);
    VoxelSegment s{{0, 0, 0}, {0, 0, 0}, 0.5 * (1 + rng() % 4), true};
    s.a[0] = base[0] - 3.0 - (rng() % 4), s.b[0] = base[0] + size + 3.0;
    s.a[1] = s.b[1] = (rng() % 2) ? base[1] + size + s.r : base[1] - s.r;
    if (d == 3) s.a[2] = s.b[2] = base[2] + std::floor(0.5 * size);
    if (rng() % 2) std::swap(s.a, s.b);
    out.push_back(s);
  }
  return out;
}

// Every motion of atlasSegments asked of `atlas` and of the single map, in both metrics:
// firstContact's status equal and its t within 1e-9 (counted bit for bit), collides equal, and
// the batch forms equal to the single calls.
inline void expectAtlasMotionsAreTheMap(const eodm::Atlas& atlas, const eodm::Map& map, const eodmc::NodeList& list,
                                        int tileLevels, int count, uint32_t seed, const std::string& what,
                                        MotionCounts& counts) {
  const int d = list.dimension;
  uint32_t lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  extentVoxels(list, lo, hi);
  std::mt19937 rng(seed);
  const std::vector<VoxelSegment> segments = atlasSegments(list, lo, hi, tileLevels, count, rng);
  int failures = 0;
  std::vector<double> from, to, radii;
  for (const VoxelSegment& s : segments) {
    std::array<double, 3> a{0, 0, 0}, b{0, 0, 0};
    for (int k = 0; k < d; ++k)
      a[k] = list.origin[k] + s.a[k] * list.voxelSize, b[k] = list.origin[k] + s.b[k] * list.voxelSize;
    const double r = s.r * list.voxelSize;
    from.insert(from.end(), a.begin(), a.begin() + d), to.insert(to.end(), b.begin(), b.begin() + d), radii.push_back(r);
    ++counts.segments;
    counts.grazing += s.grazing;
    for (eodm::Metric metric : {eodm::Metric::L1, eodm::Metric::Euclidean}) {
      const eodm::Motion want = map.firstContact(a.data(), b.data(), r, metric), got = atlas.firstContact(a.data(), b.data(), r, metric);
      ++counts.motions;
      counts.collisions += want.status == eodm::Status::Collision;
      counts.outside += want.status == eodm::Status::Outside;
      counts.free += want.status == eodm::Status::Free;
      const bool same = got.status == want.status && (got.t == want.t || (std::isnan(got.t) && std::isnan(want.t)));
      counts.bitwise += same;
      const bool close = got.status == want.status && (same || std::fabs(got.t - want.t) <= 1e-9);
      const bool collides = atlas.collides(a.data(), b.data(), r, metric);
      if ((!close || collides != map.collides(a.data(), b.data(), r, metric)) && ++failures <= 8)
        ADD_FAILURE() << what << ": " << (metric == eodm::Metric::L1 ? "L1" : "euclidean") << " motion (" << a[0] << ", "
                      << a[1] << ", " << a[2] << ") -> (" << b[0] << ", " << b[1] << ", " << b[2] << ") r " << r
                      << ": atlas " << eodm::toString(got.status) << " t " << got.t << (collides ? " collides" : " free")
                      << ", single map " << eodm::toString(want.status) << " t " << want.t;
    }
  }
  for (eodm::Metric metric : {eodm::Metric::L1, eodm::Metric::Euclidean}) {
    std::vector<eodm::Motion> got(segments.size());
    std::unique_ptr<bool[]> hits(new bool[segments.size()]);
    atlas.firstContact(from.data(), to.data(), radii.data(), segments.size(), got.data(), metric);
    atlas.collides(from.data(), to.data(), radii.data(), segments.size(), hits.get(), metric);
    for (size_t i = 0; i < segments.size(); ++i) {
      const eodm::Motion one = atlas.firstContact(from.data() + d * i, to.data() + d * i, radii[i], metric);
      const bool same = got[i].status == one.status && (got[i].t == one.t || (std::isnan(got[i].t) && std::isnan(one.t)));
      if ((!same || hits[i] != atlas.collides(from.data() + d * i, to.data() + d * i, radii[i], metric)) && ++failures <= 8)
        ADD_FAILURE() << what << ": batch motion " << i;
    }
  }
  EXPECT_EQ(failures, 0) << what;
}

// Case i of the atlas suites' random worlds in d dimensions: boxes in a cube of 2^levels, every
// third with a smaller extent and every fourth with another frame, tiles of 2^tileLevels and a
// halo of 0 for a third of them. The same rng gives the same cases.
struct RandomAtlasCase {
  eodmc::NodeList list;
  int tileLevels;
  uint32_t halo;
  std::string name;
};

inline RandomAtlasCase randomAtlasCase(int d, int i, std::mt19937& rng) {
  const int levels = (d == 2 ? 4 : 3) + i % 4;
  RandomAtlasCase c;
  c.list = randomBoxes(d, levels, 1 + rng() % (d == 2 ? 12 : 10), 1 + rng() % (1 << (levels - 1)), rng);
  const uint32_t n = 1u << levels;
  if (i % 3 == 1)
    c.list.extent = d == 2 ? eodmc::Extent{{1, 2, 0}, {n - 3, n - 1, 0}} : eodmc::Extent{{1, 0, 2}, {n - 1, n - 2, n}};
  if (i % 4 == 2) {
    if (d == 2) c.list.voxelSize = 0.05, c.list.origin[0] = -3.2, c.list.origin[1] = 1.7;
    else c.list.voxelSize = 0.1, c.list.origin[2] = -0.8;
  }
  c.tileLevels = 1 + i % (levels - 1);
  c.halo = (i / 2) % 3 == 0 ? 0 : 1 + rng() % (d == 2 ? 5 : 4);
  c.name = std::to_string(d) + "D #" + std::to_string(i) + " tiles 2^" + std::to_string(c.tileLevels) + " halo " +
           std::to_string(c.halo);
  return c;
}

}  // namespace eodm::test
