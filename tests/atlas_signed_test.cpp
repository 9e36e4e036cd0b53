// An atlas's signed distance, gradient and motion checks against the single map built from the
// same source (docs/atlas.md, "Signed distance" and "Motions"): random 2D and 3D maps cut with
// several tile sizes and halos (0 too), extents smaller than the world, thin walls on tile
// borders, an extent with no free point, bad motions, and a shared scan.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "eodm/atlas.hpp"
#include "eodm/eodm.hpp"
#include "eodmc/atlas_builder.hpp"
#include "eodmc/eodmc.hpp"
#include "atlas_compare.hpp"
#include "atlas_files.hpp"
#include "oracle.hpp"

namespace {

using eodm::Metric;
using eodm::Status;

struct Counts {
  eodm::test::SignedCounts signedCounts;
  eodm::test::MotionCounts motionCounts;
};

struct Built {
  eodmc::AlignedBytes bytes;
  eodm::Map map;
  eodm::Atlas atlas;
};

Built build(const eodmc::NodeList& list, int tileLevels, uint32_t halo) {
  eodmc::AlignedBytes bytes = eodmc::compile(list);
  eodm::Map map = eodm::Map::view(bytes.data(), bytes.size());
  const std::string dir = eodm::test::freshAtlasDirectory();
  eodmc::AtlasBuildOptions options;
  options.tileLevels = tileLevels;
  options.halo = halo;
  options.jobs = 1;
  eodmc::buildAtlas(list, dir, options);
  return Built{std::move(bytes), std::move(map), eodm::Atlas::open(dir)};
}

void compare(const eodmc::NodeList& list, int tileLevels, uint32_t halo, int count, uint32_t seed, const std::string& what,
             Counts& counts) {
  const Built b = build(list, tileLevels, halo);
  ASSERT_EQ(b.atlas.dimension(), b.map.dimension());
  eodm::test::expectAtlasSignedIsTheMap(b.atlas, b.map, list, tileLevels, count, seed, what, counts.signedCounts);
  eodm::test::expectAtlasMotionsAreTheMap(b.atlas, b.map, list, tileLevels, count / 2, seed + 1, what, counts.motionCounts);
}

void print(const char* what, const Counts& c) {
  const auto& s = c.signedCounts;
  const auto& m = c.motionCounts;
  std::printf("%s: %ld points, %ld signed distances (%ld bit for bit, %ld inside), %ld gradients (%ld equal, %ld ties, "
              "%ld on surfaces), %ld closest inside; %ld segments (%ld grazing), %ld motions (%ld bit for bit; %ld "
              "collisions, %ld outside, %ld free)\n",
              what, s.points, s.signedChecks, s.signedBitwise, s.inside, s.gradients, s.gradientsEqual, s.gradientTies,
              s.surfaces, s.closestInside, m.segments, m.grazing, m.motions, m.bitwise, m.collisions, m.outside, m.free);
}

TEST(AtlasSigned, EqualsTheSingleMap2D) {
  std::mt19937 rng(21);
  Counts counts;
  for (int i = 0; i < 24; ++i) {
    const eodm::test::RandomAtlasCase c = eodm::test::randomAtlasCase(2, i, rng);
    compare(c.list, c.tileLevels, c.halo, 300, 300 + i, c.name, counts);
  }
  print("2D", counts);
}

TEST(AtlasSigned, EqualsTheSingleMap3D) {
  std::mt19937 rng(22);
  Counts counts;
  for (int i = 0; i < 16; ++i) {
    const eodm::test::RandomAtlasCase c = eodm::test::randomAtlasCase(3, i, rng);
    compare(c.list, c.tileLevels, c.halo, 200, 400 + i, c.name, counts);
  }
  print("3D", counts);
}

// Walls one voxel thick on tile faces and just beside them, and large blocks spanning several
// tiles (deep insides whose nearest free point is tiles away), with halos 0 and 1.
TEST(AtlasSigned, ThinWallsAndDeepBlocksAcrossTiles) {
  Counts counts;
  for (int d : {2, 3}) {
    for (uint32_t halo : {0u, 1u}) {
      const int levels = d == 2 ? 6 : 5, tileLevels = 3;
      const uint32_t n = 1u << levels;
      std::vector<eodm::test::VoxelBox> boxes;
      for (uint32_t x : {8u, 15u, 16u, 23u}) boxes.push_back({{x, 2, 0}, {x + 1, n - 2, d == 3 ? n : 0}});  // walls
      boxes.push_back({{26, 3, d == 3 ? 3u : 0u}, {n - 1, n - 3, d == 3 ? n - 3 : 0}});                     // a block
      if (d == 3) boxes.push_back({{2, 2, 15}, {14, 30, 17}});  // a slab across a z face
      auto list = eodm::test::listOfBoxes(d, levels, boxes);
      compare(list, tileLevels, halo, 600, 500 + d * 10 + halo, "walls " + std::to_string(d) + "D halo " + std::to_string(halo),
              counts);
    }
  }
  print("walls", counts);
}

// An extent that is all obstacle has no free point: -inf inside, as the single map; and one
// with no obstacle answers +inf and no gradient.
TEST(AtlasSigned, NoFreePointAndNoObstacle) {
  for (int d : {2, 3}) {
    const uint32_t n = 16;
    auto full = eodm::test::listOfBoxes(d, 4, {{{0, 0, 0}, {n, n, d == 3 ? n : 0}}});
    full.extent = eodmc::Extent{{2, 1, 0}, {14, 13, d == 3 ? 9u : 0u}};
    const Built b = build(full, 2, 0);
    auto empty = eodm::test::listOfBoxes(d, 4, {});
    const Built e = build(empty, 2, 1);
    for (Metric metric : {Metric::L1, Metric::Euclidean}) {
      const double p[3] = {5.5, 6.25, 4.0};
      EXPECT_EQ(b.map.signedDistance(p, metric), -std::numeric_limits<double>::infinity());
      EXPECT_EQ(b.atlas.signedDistance(p, metric), -std::numeric_limits<double>::infinity());
      double g[3] = {1, 1, 1};
      EXPECT_FALSE(b.atlas.gradient(p, metric, g));
      EXPECT_EQ(g[0], 0.0);
      EXPECT_EQ(e.atlas.signedDistance(p, metric), std::numeric_limits<double>::infinity());
      EXPECT_FALSE(e.atlas.gradient(p, metric, g));
      const double outside[3] = {100, 5, 5};
      EXPECT_TRUE(std::isnan(b.atlas.signedDistance(outside, metric)));
      EXPECT_FALSE(b.atlas.gradient(outside, metric, g));
    }
  }
}

// Bad motions give the single map's answers: NaN and infinite end points, NaN and negative
// radii, starts outside, segments 10^12 and 10^200 long, an infinite radius; bounded work.
TEST(AtlasSigned, BadMotionsAnswerAsTheMap) {
  std::mt19937 rng(31);
  for (int d : {2, 3}) {
    auto list = eodm::test::randomBoxes(d, 5, 8, 6, rng);
    list.extent = eodmc::Extent{{1, 2, 0}, {29, 31, d == 3 ? 30u : 0u}};
    const Built b = build(list, 2, 1);
    const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
    const std::vector<std::array<double, 3>> ends = {
        {3.5, 4.5, 5.5}, {20.25, 9, 3}, {nan, 4, 4}, {inf, 4, 4}, {-inf, 5, 5}, {1e12, 3, 3}, {-1e200, 7, 7}, {0, 0, 0},
        {29, 31, 30}, {15, 15, 15}};
    long asked = 0;
    for (const auto& a : ends)
      for (const auto& c : ends)
        for (double r : {0.0, 0.5, 3.0, -1.0, nan, inf, 1e300})
          for (Metric metric : {Metric::L1, Metric::Euclidean}) {
            const eodm::Motion want = b.map.firstContact(a.data(), c.data(), r, metric);
            const eodm::Motion got = b.atlas.firstContact(a.data(), c.data(), r, metric);
            ++asked;
            EXPECT_EQ(got.status, want.status) << a[0] << " -> " << c[0] << " r " << r;
            EXPECT_TRUE(got.t == want.t || (std::isnan(got.t) && std::isnan(want.t)) || std::fabs(got.t - want.t) <= 1e-9)
                << a[0] << " -> " << c[0] << " r " << r << ": t " << got.t << ", map " << want.t;
            EXPECT_EQ(b.atlas.collides(a.data(), c.data(), r, metric), b.map.collides(a.data(), c.data(), r, metric));
          }
    EXPECT_EQ(asked, 1400);
  }
}

// A shared scan: geb079.bt cut in 2.56 m tiles with a 0.4 m halo and with none, its signed
// distances and gradients at uniform points and inside obstacles, and motions across tiles.
TEST(AtlasSigned, RealScanEqualsTheSingleMap) {
  const std::string scan = std::string(EODM_SHARED_DIR) + "/maps/octomap/geb079.bt";
  if (!std::ifstream(scan)) GTEST_SKIP() << scan << " is absent (the shared maps are not here)";
  const eodmc::NodeList source = eodmc::readSource(scan);
  for (uint32_t halo : {5u, 0u}) {
    const Built b = build(source, 5, halo);
    Counts counts;
    eodm::test::expectAtlasSignedIsTheMap(b.atlas, b.map, source, 5, 3000, 71 + halo, "geb079 halo " + std::to_string(halo),
                                          counts.signedCounts);
    eodm::test::expectAtlasMotionsAreTheMap(b.atlas, b.map, source, 5, 1500, 81 + halo,
                                            "geb079 halo " + std::to_string(halo), counts.motionCounts);
    print(("geb079.bt, 32-voxel tiles, halo " + std::to_string(halo)).c_str(), counts);
  }
}

}  // namespace
