// Atlases of point clouds built through a plan on disk (docs/atlas.md, "Planned builds"): the
// tiles byte for byte those the in-memory build cuts from the whole cloud, for any job count;
// the atlas's answers the single map's (eodmc build cloud.pcd) at many points, tile borders
// included; and the plan's commands refusing a missing or damaged plan, a tile past the grid, a
// commit with a tile not built and a source that changed, naming the file and writing nothing.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "atlas_compare.hpp"
#include "atlas_files.hpp"
#include "atlas_plan.hpp"
#include "eodm/atlas.hpp"
#include "eodm/eodm.hpp"
#include "eodmc/atlas_builder.hpp"
#include "eodmc/eodmc.hpp"
#include "pcd_writer.hpp"
#ifdef EODMC_PATH
#include "eodmc_runner.hpp"
#endif

namespace {

namespace fs = std::filesystem;

std::string readAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void writeAll(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
  if (!out) throw std::runtime_error(path + ": cannot write");
}

// A cloud of clusters (several points per voxel, so that --min-points matters), walls and
// scattered points, about `n` points in a box of `side` metres from `lo`.
std::vector<std::array<double, 3>> randomCloud(int n, double side, double lo, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(lo, lo + side), jitter(-0.06, 0.06);
  std::vector<std::array<double, 3>> points;
  while (static_cast<int>(points.size()) < n) {
    const std::array<double, 3> c{u(rng), u(rng), u(rng) * 0.5};
    switch (rng() % 3) {
      case 0:  // a cluster
        for (int k = 0, m = 1 + rng() % 6; k < m; ++k) points.push_back({c[0] + jitter(rng), c[1] + jitter(rng), c[2] + jitter(rng)});
        break;
      case 1:  // a strip of wall
        for (int k = 0; k < 12; ++k) points.push_back({c[0] + 0.05 * k, c[1], c[2] + jitter(rng)});
        break;
      default: points.push_back(c);
    }
  }
  return points;
}

std::string writeCloud(const std::string& dir, const std::string& name, const std::vector<std::array<double, 3>>& points) {
  const std::string path = dir + "/" + name + ".pcd";
  writeAll(path, eodm::test::pcdBinary(eodm::test::xyzCloud(points)));
  return path;
}

// The files of an atlas directory that a build writes: the manifest and the tiles, by name.
std::map<std::string, std::string> atlasFiles(const std::string& dir) {
  std::map<std::string, std::string> files{{"manifest", readAll(dir + "/manifest.eodm-atlas")}};
  for (const std::string& n : eodm::test::namesIn(dir + "/tiles")) files[n] = readAll(dir + "/tiles/" + n);
  return files;
}

struct Case {
  double resolution = 0.1, tileSize = 0.8, halo = 0.3;
  uint32_t minPoints = 1;
  std::optional<uint32_t> margin;
  std::optional<std::array<double, 6>> bbox;
};

eodmc::CompileOptions readingOf(const Case& c) {
  eodmc::CompileOptions o;
  o.resolution = c.resolution;
  if (c.minPoints != 1) o.pointCloud.minPoints = c.minPoints;
  o.occupancy.margin = c.margin;
  o.occupancy.bbox = c.bbox;
  return o;
}

// The cloud's atlas built in memory (readSource: the whole world) and through a plan with each
// job count: the same files; and the planned atlas's answers the single map's.
void expectPlannedIsInMemory(const std::string& cloud, const Case& c, const std::vector<int>& jobs, int points, uint32_t seed,
                             const std::string& what, eodm::test::AtlasCounts& counts) {
  const eodmc::CompileOptions reading = readingOf(c);
  const eodmc::NodeList world = eodmc::readSource(cloud, reading);
  eodmc::AtlasBuildOptions memory;
  memory.tileLevels = eodmc::tileLevelsFor(c.tileSize, world.voxelSize, world.levels);
  memory.halo = eodmc::haloVoxelsFor(c.halo, world.voxelSize, world.levels);
  const std::string inMemory = eodm::test::freshAtlasDirectory();
  eodmc::buildAtlas(world, inMemory, memory);
  const std::map<std::string, std::string> want = atlasFiles(inMemory);
  eodmc::AtlasPlanOptions plan;
  plan.input = reading;
  plan.tileSize = c.tileSize;
  plan.halo = c.halo;
  plan.maxMemory = uint64_t{1} << 30;
  std::string last;
  for (const int j : jobs) {
    last = eodm::test::freshAtlasDirectory();
    eodmc::buildAtlasFromClouds({cloud}, last, plan, j);
    EXPECT_TRUE(atlasFiles(last) == want) << what << ": the planned build with " << j << " jobs wrote other files";
    for (const std::string& n : eodm::test::namesIn(last)) EXPECT_EQ(n.find("plan"), std::string::npos) << what << ": " << n << " left";
  }
  const eodmc::AlignedBytes single = eodmc::compile(cloud, reading);
  const eodm::Map map = eodm::Map::view(single.data(), single.size());
  const eodm::Atlas atlas = eodm::Atlas::open(last);
  eodm::test::expectAtlasIsTheMap(atlas, map, world, memory.tileLevels, points, seed, what, counts);
}

TEST(AtlasPlan, RandomCloudsAreTheInMemoryAtlasAndTheMap) {
  const std::string dir = eodm::test::freshAtlasDirectory();
  std::mt19937 rng(41);
  eodm::test::AtlasCounts counts;
  for (int i = 0; i < 8; ++i) {
    const std::string cloud = writeCloud(dir, "cloud" + std::to_string(i), randomCloud(300 + 100 * i, 1.5 + 0.25 * i, -1.3 * i, rng));
    Case c;
    c.resolution = i % 4 == 3 ? 0.15 : 0.1;
    c.tileSize = i % 3 == 0 ? 0.4 : i % 3 == 1 ? 0.8 : 1.6;
    c.halo = i % 2 ? 0.3 : 0;
    c.minPoints = i % 4 == 1 ? 3 : i % 4 == 2 ? 2 : 1;
    if (i == 5) c.margin = 0;
    if (i == 6) c.margin = 3;
    if (i == 7) c.bbox = std::array<double, 6>{-8.5, -8.5, -4.2, -6.5, -5.5, -3.5};
    expectPlannedIsInMemory(cloud, c, {1, 3}, 300, 500 + i, "cloud #" + std::to_string(i), counts);
  }
  std::printf("%ld points, %ld distances (%ld bit for bit), %ld checks, %ld closest\n", counts.points, counts.distanceChecks,
              counts.bitwise, counts.collisionChecks, counts.closestChecks);
}

TEST(AtlasPlan, FastLioCloudIsTheInMemoryAtlasAndTheMap) {
  const fs::path cloud = fs::path(EODM_SHARED_DIR) / "maps/pointclouds/fastlio_mid360_scans.pcd";
  if (!fs::exists(cloud)) GTEST_SKIP() << cloud << " is absent (the shared maps are not here)";
  eodm::test::AtlasCounts counts;
  Case c;
  c.tileSize = 12.8, c.halo = 0.5;
  expectPlannedIsInMemory(cloud.string(), c, {1, 2}, 3000, 7, "FAST-LIO", counts);
  c.minPoints = 2, c.tileSize = 25.6;
  expectPlannedIsInMemory(cloud.string(), c, {2}, 1500, 8, "FAST-LIO --min-points 2", counts);
  std::printf("%ld points, %ld distances (%ld bit for bit), %ld checks, %ld closest\n", counts.points, counts.distanceChecks,
              counts.bitwise, counts.collisionChecks, counts.closestChecks);
}

TEST(AtlasPlan, TileStepIsIdempotentAndCommitWaitsForEveryTile) {
  const std::string dir = eodm::test::freshAtlasDirectory();
  std::mt19937 rng(3);
  const std::string cloud = writeCloud(dir, "cloud", randomCloud(600, 2, 0, rng));
  eodmc::AtlasPlanOptions options;
  options.input = readingOf(Case{});
  options.tileSize = 0.8, options.halo = 0.2;
  const eodmc::AtlasPlan made = eodmc::makeAtlasPlan({cloud}, dir + "/plan", options);
  const eodmc::AtlasPlan plan = eodmc::readAtlasPlan(dir + "/plan");
  ASSERT_EQ(plan.grid.count, made.grid.count);
  ASSERT_GT(plan.grid.count, 4u);
  const std::string atlas = dir + "/atlas";
  for (uint64_t i = 0; i + 1 < plan.grid.count; ++i) eodmc::buildPlannedTile(plan, i, 0);
  try {
    eodmc::commitAtlasPlan(plan, atlas);
    ADD_FAILURE() << "a commit with a tile not built";
  } catch (const eodmc::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("tile " + std::to_string(plan.grid.count - 1) + " is not built"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(atlas)) << "the refused commit made the atlas directory";
  const eodmc::PlannedTile first = eodmc::buildPlannedTile(plan, plan.grid.count - 1, 0);
  const std::string bytes = readAll(first.path);
  const eodmc::PlannedTile again = eodmc::buildPlannedTile(plan, plan.grid.count - 1, 0);
  EXPECT_EQ(again.path, first.path);
  EXPECT_FALSE(again.written);
  EXPECT_EQ(readAll(again.path), bytes);
  const eodmc::AtlasResult r = eodmc::commitAtlasPlan(plan, atlas);
  EXPECT_EQ(r.header.generation, 1u);
  EXPECT_EQ(eodmc::commitAtlasPlan(plan, atlas).header.generation, 2u);
  for (const std::string& n : eodm::test::namesIn(dir))
    EXPECT_EQ(n.find(".tmp."), std::string::npos) << n << ": a temporary left";
}

#ifdef EODMC_PATH

using eodm::test::contains;
using eodm::test::quote;

class AtlasPlanCommands : public ::testing::Test {
 protected:
  void SetUp() override {
    std::mt19937 rng(9);
    cloud_ = writeCloud(scratch_.path(), "cloud", randomCloud(800, 2.5, 0.2, rng));
    const eodm::test::RunResult r = scratch_.eodmc("atlas plan " + quote(cloud_) + " -o " + quote(plan()) +
                                                   " --resolution 0.1 --tile-size 0.8 --halo 0.2 -q");
    ASSERT_EQ(r.status, 0) << r.err;
  }
  std::string plan() const { return (scratch_ / "plan").string(); }
  std::string at(const std::string& name) const { return (scratch_ / name).string(); }
  uint64_t tiles() const { return eodmc::readAtlasPlan(plan()).grid.count; }

  eodm::test::ScratchDir scratch_;
  std::string cloud_;
};

TEST_F(AtlasPlanCommands, AllTilesThenCommitIsTheAtlasBuild) {
  const uint64_t n = tiles();
  for (uint64_t i = 0; i < n; ++i) ASSERT_EQ(scratch_.eodmc("atlas build-tile " + quote(plan()) + " " + std::to_string(i) + " -q").status, 0);
  const eodm::test::RunResult c = scratch_.eodmc("atlas commit " + quote(plan()) + " " + quote(at("atlas")));
  ASSERT_EQ(c.status, 0) << c.err;
  EXPECT_TRUE(contains(c.out, "generation 1")) << c.out;
  const eodm::test::RunResult b = scratch_.eodmc("atlas build " + quote(cloud_) + " -o " + quote(at("built")) +
                                                 " --resolution 0.1 --tile-size 0.8 --halo 0.2 --jobs 2 -q");
  ASSERT_EQ(b.status, 0) << b.err;
  EXPECT_TRUE(atlasFiles(at("atlas")) == atlasFiles(at("built")));
}

TEST_F(AtlasPlanCommands, DamagedTileIsRefusedAtCommit) {
  const uint64_t n = tiles();
  for (uint64_t i = 0; i < n; ++i) ASSERT_EQ(scratch_.eodmc("atlas build-tile " + quote(plan()) + " " + std::to_string(i) + " -q").status, 0);
  const std::vector<std::string> files = eodm::test::namesIn(plan() + "/tiles");
  ASSERT_FALSE(files.empty());
  const std::string tile = plan() + "/tiles/" + files.front();
  std::string bytes = readAll(tile);
  bytes[bytes.size() / 2] ^= 0x10;
  writeAll(tile, bytes);
  const eodm::test::RunResult r = scratch_.eodmc("atlas commit " + quote(plan()) + " " + quote(at("atlas")));
  EXPECT_NE(r.status, 0);
  EXPECT_TRUE(contains(r.err, files.front() + " is missing or damaged")) << r.err;
  EXPECT_FALSE(fs::exists(at("atlas")));
}

TEST_F(AtlasPlanCommands, AbsentOrDamagedPlanIsRefusedNamingTheFile) {
  eodm::test::RunResult r = scratch_.eodmc("atlas build-tile " + quote(at("nowhere")) + " 0");
  EXPECT_NE(r.status, 0);
  EXPECT_TRUE(contains(r.err, "nowhere/plan.txt")) << r.err;
  const std::string text = readAll(plan() + "/plan.txt");
  for (const size_t at : {size_t{0}, text.size() / 2, text.size() - 3}) {
    std::string damaged = text;
    damaged[at] ^= 0x1;
    writeAll(plan() + "/plan.txt", damaged);
    r = scratch_.eodmc("atlas build-tile " + quote(plan()) + " 0");
    EXPECT_NE(r.status, 0);
    EXPECT_TRUE(contains(r.err, "plan/plan.txt")) << r.err;
    EXPECT_TRUE(eodm::test::namesIn(plan() + "/records").empty());
  }
  writeAll(plan() + "/plan.txt", text.substr(0, text.size() / 3));
  r = scratch_.eodmc("atlas commit " + quote(plan()) + " " + quote(at("atlas")));
  EXPECT_NE(r.status, 0);
  EXPECT_TRUE(contains(r.err, "plan/plan.txt")) << r.err;
  EXPECT_FALSE(fs::exists(at("atlas")));
}

TEST_F(AtlasPlanCommands, TilePastTheGridIsRefused) {
  const uint64_t n = tiles();
  for (const std::string& i : {std::to_string(n), std::string("18446744073709551615"), std::string("-1"), std::string("x")}) {
    const eodm::test::RunResult r = scratch_.eodmc("atlas build-tile " + quote(plan()) + " " + i);
    EXPECT_NE(r.status, 0) << i;
    EXPECT_FALSE(r.err.empty()) << i;
  }
  const eodm::test::RunResult r = scratch_.eodmc("atlas build-tile " + quote(plan()) + " " + std::to_string(n));
  EXPECT_TRUE(contains(r.err, "no tile " + std::to_string(n) + ": the plan has " + std::to_string(n) + " tiles")) << r.err;
  EXPECT_TRUE(eodm::test::namesIn(plan() + "/tiles").empty());
}

TEST_F(AtlasPlanCommands, CommitWithATileMissingNamesItAndWritesNothing) {
  ASSERT_EQ(scratch_.eodmc("atlas build-tile " + quote(plan()) + " 0 -q").status, 0);
  const eodm::test::RunResult r = scratch_.eodmc("atlas commit " + quote(plan()) + " " + quote(at("atlas")));
  EXPECT_NE(r.status, 0);
  EXPECT_TRUE(contains(r.err, "records/1.rec: tile 1 is not built")) << r.err;
  EXPECT_TRUE(contains(r.err, "eodmc atlas build-tile")) << r.err;
  EXPECT_FALSE(fs::exists(at("atlas")));
}

TEST_F(AtlasPlanCommands, DamagedBucketAndChangedSourceAreRefused) {
  const eodmc::AtlasPlan p = eodmc::readAtlasPlan(plan());
  ASSERT_FALSE(p.buckets.empty());
  const uint64_t tile = p.buckets.begin()->first;
  const std::string bucket = plan() + "/buckets/" + std::to_string(tile) + ".pts";
  const std::string bytes = readAll(bucket);
  writeAll(bucket, bytes.substr(0, bytes.size() - 6));
  eodm::test::RunResult r = scratch_.eodmc("atlas build-tile " + quote(plan()) + " " + std::to_string(tile));
  EXPECT_NE(r.status, 0);
  EXPECT_TRUE(contains(r.err, bucket)) << r.err;
  std::string outside = bytes;
  outside[0] = outside[1] = static_cast<char>(0xff);  // x = 65535: past every reach
  writeAll(bucket, outside);
  r = scratch_.eodmc("atlas build-tile " + quote(plan()) + " " + std::to_string(tile));
  EXPECT_NE(r.status, 0);
  EXPECT_TRUE(contains(r.err, bucket + ": byte 0: a point outside tile")) << r.err;
  EXPECT_TRUE(eodm::test::namesIn(plan() + "/records").empty());
  EXPECT_TRUE(eodm::test::namesIn(plan() + "/tiles").empty());
  writeAll(bucket, bytes);
  ASSERT_EQ(scratch_.eodmc("atlas build-tile " + quote(plan()) + " " + std::to_string(tile) + " -q").status, 0);

  std::ofstream(cloud_, std::ios::app) << "\n";
  for (const std::string& command : {"atlas build-tile " + quote(plan()) + " 0", "atlas commit " + quote(plan()) + " " + quote(at("atlas"))}) {
    r = scratch_.eodmc(command);
    EXPECT_NE(r.status, 0) << command;
    EXPECT_TRUE(contains(r.err, "cloud.pcd: changed since the plan")) << r.err;
  }
  EXPECT_FALSE(fs::exists(at("atlas")));
}

TEST_F(AtlasPlanCommands, PlanIsWrittenOnceAndWholeOrNotAtAll) {
  const std::string before = readAll(plan() + "/plan.txt");
  eodm::test::RunResult r = scratch_.eodmc("atlas plan " + quote(cloud_) + " -o " + quote(plan()) + " --resolution 0.2 --tile-size 1");
  EXPECT_NE(r.status, 0);
  EXPECT_TRUE(contains(r.err, "plan: exists")) << r.err;
  EXPECT_EQ(readAll(plan() + "/plan.txt"), before);
  // A cloud of NaN points only makes no map: no plan, no temporary.
  const std::string nan = writeCloud(scratch_.path(), "nan", {{NAN, 0, 0}, {0, NAN, 1}});
  r = scratch_.eodmc("atlas plan " + quote(nan) + " -o " + quote(at("nanplan")) + " --resolution 0.1 --tile-size 1");
  EXPECT_NE(r.status, 0);
  EXPECT_TRUE(contains(r.err, "nan.pcd")) << r.err;
  for (const std::string& n : eodm::test::namesIn(scratch_.path()))
    EXPECT_EQ(n.rfind("nanplan", 0), std::string::npos) << n;
  // Rays cross tiles: refused by the plan, saying why.
  r = scratch_.eodmc("atlas plan " + quote(cloud_) + " -o " + quote(at("rays")) +
                     " --resolution 0.1 --tile-size 1 --free-space rays --unknown occupied");
  EXPECT_NE(r.status, 0);
  EXPECT_TRUE(contains(r.err, "--free-space rays is not planned")) << r.err;
  EXPECT_FALSE(fs::exists(at("rays")));
  // A failed atlas build of a cloud leaves no directory.
  r = scratch_.eodmc("atlas build " + quote(nan) + " -o " + quote(at("nanatlas")) + " --resolution 0.1 --tile-size 1");
  EXPECT_NE(r.status, 0);
  EXPECT_FALSE(fs::exists(at("nanatlas")));
}

// A cloud four times --max-memory builds under it: a 60 m square of ground at 0.1 m, sixteen
// points a voxel (5,760,000 points, 69.1 MB), under a cap of 16 MiB that the single map's
// reading (~64 bytes for each of its 360,000 voxels) cannot stay under. MemoryWatch ends the
// build with status 1 past the cap; the status is the measure, not a time. (Sanitizer builds
// use far more memory for their own bookkeeping: skipped there.)
TEST_F(AtlasPlanCommands, CloudFourTimesTheCapBuildsUnderIt) {
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  GTEST_SKIP() << "the sanitizers' own memory passes any small cap";
#endif
  const std::string big = at("ground.pcd");
  const int n = 600, per = 16;
  {
    std::ofstream out(big, std::ios::binary);
    const uint64_t points = uint64_t{n} * n * per;
    out << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " << points << "\nHEIGHT 1\n"
        << "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << points << "\nDATA binary\n";
    std::mt19937 rng(4);
    std::uniform_real_distribution<float> inside(0.05f, 0.95f);
    std::vector<float> row;
    for (int x = 0; x < n; ++x) {
      row.clear();
      for (int y = 0; y < n; ++y)
        for (int k = 0; k < per; ++k) row.insert(row.end(), {(x + inside(rng)) * 0.1f, (y + inside(rng)) * 0.1f, inside(rng) * 0.1f});
      out.write(reinterpret_cast<const char*>(row.data()), static_cast<std::streamsize>(row.size() * sizeof(float)));
    }
    ASSERT_TRUE(out.good());
  }
  ASSERT_GT(fs::file_size(big), uint64_t{4} * (16 << 20));
  eodm::test::RunResult r = scratch_.eodmc("atlas build " + quote(big) + " -o " + quote(at("ground.atlas")) +
                                           " --resolution 0.1 --tile-size 6.4 --halo 0.5 --jobs 2 --max-memory 16M -q");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(at("ground.atlas") + "/manifest.eodm-atlas"));
  r = scratch_.eodmc("build " + quote(big) + " -o " + quote(at("ground.eodm")) + " --resolution 0.1 --max-memory 16M -q");
  EXPECT_NE(r.status, 0) << "the single map was expected to need more than the cap";
  EXPECT_TRUE(contains(r.err, "--max-memory")) << r.err;
}

TEST_F(AtlasPlanCommands, RaysAndOtherSourcesStayWithTheInMemoryBuild) {
  // atlas build with rays reads the cloud in memory, as before the plans.
  eodm::test::RunResult r = scratch_.eodmc("atlas build " + quote(cloud_) + " -o " + quote(at("rays")) +
                                           " --resolution 0.1 --tile-size 0.8 --free-space rays --unknown occupied -q");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(at("rays") + "/manifest.eodm-atlas"));
  writeAll(at("box.lin"), "levels 3\n8 8 8\n0 3\n");
  r = scratch_.eodmc("atlas plan " + quote(at("box.lin")) + " -o " + quote(at("linplan")) + " --tile-size 2");
  EXPECT_NE(r.status, 0);
  EXPECT_TRUE(contains(r.err, "box.lin: an atlas plan is made of point clouds")) << r.err;
  EXPECT_FALSE(fs::exists(at("linplan")));
}

#endif

}  // namespace
