// An atlas against the single map built from the same source (docs/atlas.md, "Exact"): the points
// it is asked at, and every query compared, as tests/atlas_test.cpp and the update, sync and cap
// tests use it.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "eodm/atlas.hpp"
#include "eodm/eodm.hpp"
#include "eodmc/node_list.hpp"

namespace eodm::test {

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
  for (int a = 0; a < d; ++a) {
    lo[a] = list.extent ? list.extent->lo[a] : 0;
    hi[a] = list.extent ? list.extent->hi[a] : 1u << list.levels;
  }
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

}  // namespace eodm::test
