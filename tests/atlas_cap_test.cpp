// An atlas under a cap on mapped bytes (AtlasOptions::maxMappedBytes): the least recently used
// tiles are unmapped to stay under it, the answers stay those of the atlas without a cap, and
// eight threads unmapping each other's tiles get a single thread's answers (scripts/sanitize.sh
// runs that under ThreadSanitizer).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "atlas_compare.hpp"
#include "atlas_files.hpp"
#include "eodm/atlas.hpp"
#include "eodmc/atlas_builder.hpp"
#include "eodmc/eodmc.hpp"

namespace {

using eodm::test::VoxelBox;

// 2D, 2^levels voxels, tiles of 16 with a 2x2 box at each tile's middle and random boxes about.
std::string cappedWorld(int levels, uint32_t seed, eodmc::NodeList* out = nullptr) {
  std::mt19937 rng(seed);
  std::vector<VoxelBox> boxes = eodm::test::randomVoxelBoxes(2, levels, 8 << (levels - 6), 6, rng);
  for (uint32_t x = 0; x < (1u << levels); x += 16)
    for (uint32_t y = 0; y < (1u << levels); y += 16) boxes.push_back({{x + 7, y + 7, 0}, {x + 9, y + 9, 0}});
  const eodmc::NodeList list = eodm::test::listOfBoxes(2, levels, boxes);
  const std::string dir = eodm::test::freshAtlasDirectory();
  eodmc::AtlasBuildOptions options;
  options.tileLevels = 4;
  options.halo = 2;
  eodmc::buildAtlas(list, dir, options);
  if (out) *out = list;
  return dir;
}

uint64_t largestTile(const eodm::Atlas& atlas) {
  uint64_t most = 0;
  for (size_t i = 0; i < atlas.tileCount(); ++i) most = std::max(most, atlas.tile(i).byteSize);
  return most;
}

TEST(AtlasCap, StaysUnderTheCapWithTheSameAnswers) {
  eodmc::NodeList list;
  const std::string dir = cappedWorld(7, 1, &list);
  const eodm::Atlas free = eodm::Atlas::open(dir);
  eodm::AtlasOptions options;
  options.maxMappedBytes = 3 * largestTile(free);
  const eodm::Atlas capped = eodm::Atlas::open(dir, options);
  std::mt19937 rng(2);
  uint64_t most = 0;
  int wrong = 0;
  for (int i = 0; i < 20000; ++i) {
    const double p[2] = {std::uniform_real_distribution<double>(0, 128)(rng), std::uniform_real_distribution<double>(0, 128)(rng)};
    const eodm::Metric metric = i % 2 ? eodm::Metric::Euclidean : eodm::Metric::L1;
    const double d = free.distance(p, metric);
    wrong += capped.distance(p, metric) != d;
    wrong += capped.check(p, 0.7, metric) != free.check(p, 0.7, metric);
    wrong += capped.closest(p, metric).distance != free.closest(p, metric).distance;
    most = std::max(most, capped.mappedBytes());
  }
  EXPECT_EQ(wrong, 0);
  EXPECT_LE(most, options.maxMappedBytes) << "one query holds at most one tile while it maps another";
  EXPECT_LT(capped.mappedTiles(), capped.tileCount());
  EXPECT_EQ(free.mappedTiles(), free.tileCount());
  eodm::test::AtlasCounts counts;
  const eodmc::AlignedBytes bytes = eodmc::compile(list);
  eodm::test::expectAtlasIsTheMap(capped, eodm::Map::view(bytes.data(), bytes.size()), list, 4, 2000, 3, "capped", counts);
}

// Which tiles stay mapped is seen through their files: a tile whose file is gone still answers
// while it is mapped, and throws once it was unmapped.
TEST(AtlasCap, TheLeastRecentlyUsedTileGoesFirst) {
  const std::string dir = cappedWorld(6, 4);
  const eodm::Atlas free = eodm::Atlas::open(dir);
  // Three tiles, each asked at its middle box, which it decides alone.
  const size_t t1 = 0, t2 = 5, t3 = 10;
  auto middle = [&](size_t t, double* p) {  // beside the box, 0.5 from it unless another is nearer
    p[0] = free.tile(t).index[0] * 16.0 + 9.5;
    p[1] = free.tile(t).index[1] * 16.0 + 8.0;
    return free.distance(p);
  };
  eodm::AtlasOptions options;
  const uint64_t b1 = free.tile(t1).byteSize, b2 = free.tile(t2).byteSize, b3 = free.tile(t3).byteSize;
  options.maxMappedBytes = std::max(b1 + b2, b2 + b3);  // two of them, never three
  const eodm::Atlas capped = eodm::Atlas::open(dir, options);
  double p[2];
  double want = middle(t1, p);
  ASSERT_LE(want, 0.5);
  EXPECT_EQ(capped.distance(p), want);
  want = middle(t2, p);
  EXPECT_EQ(capped.distance(p), want);
  EXPECT_EQ(capped.mappedTiles(), 2u);
  want = middle(t3, p);
  EXPECT_EQ(capped.distance(p), want);  // maps t3, unmapping t1, the least recently used
  EXPECT_EQ(capped.mappedTiles(), 2u);
  EXPECT_EQ(capped.mappedBytes(), b2 + b3);
  for (size_t t : {t1, t2, t3}) ASSERT_EQ(::unlink(capped.tilePath(t).c_str()), 0);
  want = middle(t2, p);
  EXPECT_EQ(capped.distance(p), want) << "t2 is still mapped";
  middle(t1, p);
  EXPECT_THROW(capped.distance(p), eodm::Error) << "t1 was unmapped and its file is gone";
}

TEST(AtlasCap, EightThreadsUnmappingEachOthersTiles) {
  const std::string dir = cappedWorld(7, 5);
  std::vector<std::array<double, 2>> points;
  std::vector<double> want;
  {
    const eodm::Atlas one = eodm::Atlas::open(dir);
    std::mt19937 rng(6);
    for (int i = 0; i < 3000; ++i) {
      points.push_back({std::uniform_real_distribution<double>(0, 128)(rng), std::uniform_real_distribution<double>(0, 128)(rng)});
      want.push_back(one.distance(points.back().data(), eodm::Metric::Euclidean));
    }
  }
  eodm::AtlasOptions options;
  options.maxMappedBytes = 1;  // every mapping unmaps every tile not in use
  const eodm::Atlas atlas = eodm::Atlas::open(dir, options);
  std::vector<int> wrong(8, 0);
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t)
    threads.emplace_back([&, t] {
      for (size_t i = static_cast<size_t>(t); i < points.size() * 2; i += 3) {
        const size_t k = i % points.size();
        wrong[t] += atlas.distance(points[k].data(), eodm::Metric::Euclidean) != want[k];
      }
    });
  for (std::thread& th : threads) th.join();
  for (int t = 0; t < 8; ++t) EXPECT_EQ(wrong[t], 0) << "thread " << t;
  EXPECT_LE(atlas.mappedTiles(), 8u) << "the last mapping unmapped all but the tiles then in use";
}

}  // namespace
