// An atlas answers as the single map built from the same source: random 2D and 3D maps cut with
// several tile sizes and halos (0 too), compared at uniform points, on tile faces, edges and
// corners and far from obstacles, in both metrics; and bad atlases refused naming the file.
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "eodm/atlas.hpp"
#include "eodm/atlas_format.hpp"
#include "eodm/content_hash.hpp"
#include "eodm/crc32c.hpp"
#include "eodm/eodm.hpp"
#include "eodm/format.hpp"
#include "eodmc/atlas_builder.hpp"
#include "eodmc/eodmc.hpp"
#include "atlas_compare.hpp"
#include "atlas_files.hpp"
#include "fifo_guard.hpp"
#include "oracle.hpp"

namespace {

using eodm::Metric;
using eodm::Status;

std::string freshDirectory() { return eodm::test::freshAtlasDirectory(); }

using Counts = eodm::test::AtlasCounts;

void compareAtlas(const eodmc::NodeList& list, int tileLevels, uint32_t halo, int count, uint32_t seed,
                  const std::string& what, Counts& counts) {
  const eodmc::AlignedBytes bytes = eodmc::compile(list);
  const eodm::Map map = eodm::Map::view(bytes.data(), bytes.size());
  const std::string dir = freshDirectory();
  eodmc::AtlasBuildOptions options;
  options.tileLevels = tileLevels;
  options.halo = halo;
  options.jobs = 2;
  eodmc::buildAtlas(list, dir, options);
  const eodm::Atlas atlas = eodm::Atlas::open(dir);
  ASSERT_EQ(atlas.dimension(), map.dimension());
  eodm::test::expectAtlasIsTheMap(atlas, map, list, tileLevels, count, seed, what, counts);
}

TEST(Atlas, EqualsTheSingleMap2D) {
  std::mt19937 rng(11);
  Counts counts;
  for (int i = 0; i < 24; ++i) {
    const eodm::test::RandomAtlasCase c = eodm::test::randomAtlasCase(2, i, rng);
    compareAtlas(c.list, c.tileLevels, c.halo, 400, 100 + i, c.name, counts);
  }
  std::printf("2D: %ld points, %ld distances (%ld bit for bit, %ld of them on the exact half grid), %ld checks, %ld closest\n",
              counts.points, counts.distanceChecks, counts.bitwise, counts.exactArithmetic, counts.collisionChecks,
              counts.closestChecks);
}

TEST(Atlas, EqualsTheSingleMap3D) {
  std::mt19937 rng(12);
  Counts counts;
  for (int i = 0; i < 16; ++i) {
    const eodm::test::RandomAtlasCase c = eodm::test::randomAtlasCase(3, i, rng);
    compareAtlas(c.list, c.tileLevels, c.halo, 300, 200 + i, c.name, counts);
  }
  std::printf("3D: %ld points, %ld distances (%ld bit for bit, %ld of them on the exact half grid), %ld checks, %ld closest\n",
              counts.points, counts.distanceChecks, counts.bitwise, counts.exactArithmetic, counts.collisionChecks,
              counts.closestChecks);
}


// A NaN or negative radius fails closed in the atlas as in the map (eodm.hpp, "Radii"): at
// every point of the world a Collision, in check() and collides(), single and batch, for points
// and motions, in tiles with obstacles and without, both metrics.
TEST(Atlas, NaNAndNegativeRadiiCollideAsInTheMap) {
  std::mt19937 rng(21);
  for (int i = 0; i < 10; ++i) {
    const int d = 2 + i % 2;
    eodm::test::RandomAtlasCase c = eodm::test::randomAtlasCase(d, i, rng);
    if (i >= 8) {  // one voxel of obstacle in a world of 2^(5d-2d) tiles: most tiles hold none
      c.list = eodm::test::randomBoxes(d, 5, 1, 1, rng);
      c.tileLevels = 2, c.halo = 0, c.name += " (one voxel)";
    }
    SCOPED_TRACE(c.name);
    const eodmc::AlignedBytes bytes = eodmc::compile(c.list);
    const eodm::Map map = eodm::Map::view(bytes.data(), bytes.size());
    const std::string dir = freshDirectory();
    eodmc::AtlasBuildOptions options;
    options.tileLevels = c.tileLevels;
    options.halo = c.halo;
    eodmc::buildAtlas(c.list, dir, options);
    const eodm::Atlas atlas = eodm::Atlas::open(dir);
    uint32_t lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
    eodm::test::extentVoxels(c.list, lo, hi);
    const auto points = eodm::test::atlasPoints(d, lo, hi, c.tileLevels, 60, rng);
    for (const double r : {std::nan(""), -1.0, -1e-300, -std::numeric_limits<double>::infinity()}) {
      for (const Metric metric : {Metric::L1, Metric::Euclidean}) {
        for (size_t k = 0; k < points.size(); ++k) {
          double p[3], q[3];
          for (int a = 0; a < d; ++a) {
            p[a] = c.list.origin[a] + points[k][a] * c.list.voxelSize;
            q[a] = c.list.origin[a] + points[(k + 1) % points.size()][a] * c.list.voxelSize;
          }
          ASSERT_EQ(atlas.check(p, r, metric), map.check(p, r, metric)) << "radius " << r;
          ASSERT_NE(atlas.check(p, r, metric), Status::Free) << "radius " << r;
          ASSERT_EQ(atlas.collides(p, r, metric), map.collides(p, r, metric)) << "radius " << r;
          ASSERT_EQ(atlas.collides(p, q, r, metric), map.collides(p, q, r, metric)) << "radius " << r;
          ASSERT_EQ(atlas.firstContact(p, q, r, metric).status, map.firstContact(p, q, r, metric).status) << "radius " << r;
        }
        double p[3];
        for (int a = 0; a < d; ++a) p[a] = c.list.origin[a] + points[0][a] * c.list.voxelSize;
        const double radii[1] = {r};
        Status status[1];
        bool hit[1];
        atlas.check(p, radii, 1, status, metric);
        atlas.collides(p, radii, 1, hit, metric);
        EXPECT_EQ(status[0], map.check(p, r, metric));
        EXPECT_EQ(hit[0], map.collides(p, r, metric));
      }
    }
  }
}

// A small atlas for the tests of damage: 2D, four tiles with obstacles in each.
struct SmallAtlas {
  std::string dir;
  eodmc::NodeList list;
};

SmallAtlas smallAtlas(int jobs = 1) {
  std::mt19937 rng(5);
  SmallAtlas s{freshDirectory(), eodm::test::randomBoxes(2, 5, 12, 6, rng)};
  eodmc::AtlasBuildOptions options;
  options.tileLevels = 4;
  options.halo = 2;
  options.jobs = jobs;
  eodmc::buildAtlas(s.list, s.dir, options);
  return s;
}

std::vector<char> readAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<char>(std::istreambuf_iterator<char>(in), {});
}

void writeAll(const std::string& path, const std::vector<char>& bytes) {
  ::unlink(path.c_str());  // a new file, as eodmc replaces files: a mapped one is never rewritten
  std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// What a query touching tile 0 throws, or "" when it does not.
std::string errorAtTileZero(const std::string& dir) {
  const eodm::Atlas atlas = eodm::Atlas::open(dir);
  const double p[2] = {3.5, 3.5};
  try {
    atlas.distance(p);
  } catch (const eodm::Error& e) {
    return e.what();
  }
  return "";
}

// Eight threads on a fresh atlas: tiles are mapped on first touch while other threads query
// tiles already mapped, and every answer is the one a single thread gets (run under
// ThreadSanitizer by scripts/sanitize.sh).
TEST(Atlas, EightThreadsMapTilesOnFirstTouch) {
  const SmallAtlas s = smallAtlas();
  std::vector<double> want;
  std::vector<std::array<double, 2>> points;
  {
    const eodm::Atlas one = eodm::Atlas::open(s.dir);
    std::mt19937 rng(9);
    for (int i = 0; i < 4000; ++i) {
      points.push_back({std::uniform_real_distribution<double>(0, 32)(rng), std::uniform_real_distribution<double>(0, 32)(rng)});
      want.push_back(one.distance(points.back().data(), eodm::Metric::Euclidean));
    }
  }
  const eodm::Atlas atlas = eodm::Atlas::open(s.dir);
  std::vector<int> wrong(8, 0);
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t)
    threads.emplace_back([&, t] {
      for (size_t i = static_cast<size_t>(t); i < points.size() * 2; i += 3) {
        const size_t k = i % points.size();
        const double got = atlas.distance(points[k].data(), eodm::Metric::Euclidean);
        wrong[t] += !(got == want[k] || (std::isnan(got) && std::isnan(want[k])));
      }
    });
  for (std::thread& th : threads) th.join();
  for (int t = 0; t < 8; ++t) EXPECT_EQ(wrong[t], 0) << "thread " << t;
  EXPECT_EQ(atlas.mappedTiles(), atlas.tileCount());
}

TEST(Atlas, SameFilesForAnyJobCount) {
  const SmallAtlas one = smallAtlas(1), three = smallAtlas(3);
  EXPECT_EQ(readAll(one.dir + "/manifest.eodm-atlas"), readAll(three.dir + "/manifest.eodm-atlas"));
  const eodm::Atlas a = eodm::Atlas::open(one.dir), b = eodm::Atlas::open(three.dir);
  ASSERT_EQ(a.tileCount(), 4u);
  for (size_t i = 0; i < a.tileCount(); ++i) EXPECT_EQ(readAll(a.tilePath(i)), readAll(b.tilePath(i)));
}

TEST(Atlas, RebuildRaisesTheGeneration) {
  SmallAtlas s = smallAtlas();
  EXPECT_EQ(eodm::Atlas::open(s.dir).header().generation, 1u);
  eodmc::AtlasBuildOptions options;
  options.tileLevels = 3;
  eodmc::buildAtlas(s.list, s.dir, options);
  const eodm::Atlas atlas = eodm::Atlas::open(s.dir);
  EXPECT_EQ(atlas.header().generation, 2u);
  EXPECT_EQ(atlas.tileCount(), 16u);
  EXPECT_EQ(atlas.mappedTiles(), 0u) << "open maps no tile";
}

TEST(Atlas, MissingTileNamesTheFile) {
  const SmallAtlas s = smallAtlas();
  const std::string tile = eodm::Atlas::open(s.dir).tilePath(0);
  ASSERT_EQ(::unlink(tile.c_str()), 0);
  const std::string error = errorAtTileZero(s.dir);
  EXPECT_NE(error.find(tile), std::string::npos) << error;
  EXPECT_NE(error.find("No such file"), std::string::npos) << error;
  // The other tiles still answer.
  const eodm::Atlas atlas = eodm::Atlas::open(s.dir);
  const double far[2] = {28.5, 28.5};
  EXPECT_NO_THROW(atlas.check(far, 0.25));
}

// An absent tile file is a TileMissing saying which tile (a damaged one is not): a caller that
// fetches tiles on demand places the file and the same Atlas then answers as the single map.
TEST(Atlas, AbsentTileIsMissingUntilItsFileIsPlaced) {
  const SmallAtlas s = smallAtlas();
  const eodm::Atlas whole = eodm::Atlas::open(s.dir);
  std::vector<std::vector<char>> files;
  for (size_t i = 0; i < whole.tileCount(); ++i) files.push_back(readAll(whole.tilePath(i)));
  for (size_t i = 0; i < whole.tileCount(); ++i) ASSERT_EQ(::unlink(whole.tilePath(i).c_str()), 0);
  const eodm::Atlas atlas = eodm::Atlas::open(s.dir);
  std::mt19937 rng(4);
  for (int k = 0; k < 200; ++k) {
    const double p[2] = {std::uniform_real_distribution<double>(0, 32)(rng), std::uniform_real_distribution<double>(0, 32)(rng)};
    double got = 0;
    for (size_t fetched = 0;; ++fetched) {
      ASSERT_LE(fetched, atlas.tileCount());
      try {
        got = atlas.distance(p, eodm::Metric::Euclidean);
        break;
      } catch (const eodm::TileMissing& e) {
        ASSERT_LT(e.tile(), atlas.tileCount());
        EXPECT_EQ(atlas.mappedTile(e.tile()), nullptr);
        EXPECT_NE(std::string(e.what()).find(atlas.tilePath(e.tile())), std::string::npos) << e.what();
        writeAll(atlas.tilePath(e.tile()), files[e.tile()]);
      }
    }
    EXPECT_EQ(got, whole.distance(p, eodm::Metric::Euclidean)) << p[0] << " " << p[1];
  }
  for (size_t i = 0; i < atlas.tileCount(); ++i) {
    if (atlas.mappedTile(i)) {
      EXPECT_EQ(atlas.mappedTile(i), &atlas.tileMap(i));
    }
  }
  // A file that is there but not the tile is an Error, not a TileMissing.
  std::vector<char> bytes = files[0];
  bytes.back() ^= 0x10;
  writeAll(atlas.tilePath(0), bytes);
  const eodm::Atlas fresh = eodm::Atlas::open(s.dir);
  const double p[2] = {3.5, 3.5};
  try {
    fresh.distance(p);
    ADD_FAILURE() << "a damaged tile answered";
  } catch (const eodm::TileMissing& e) {
    ADD_FAILURE() << "a damaged tile is not missing: " << e.what();
  } catch (const eodm::Error& e) {
    EXPECT_NE(std::string(e.what()).find("content hash"), std::string::npos) << e.what();
  }
}

TEST(Atlas, TileWhoseHashLiesIsRefused) {
  const SmallAtlas s = smallAtlas();
  const std::string tile = eodm::Atlas::open(s.dir).tilePath(0);
  std::vector<char> bytes = readAll(tile);
  bytes[bytes.size() - 1] ^= 0x10;  // past the header: only the hash can tell
  writeAll(tile, bytes);
  const std::string error = errorAtTileZero(s.dir);
  EXPECT_NE(error.find(tile), std::string::npos) << error;
  EXPECT_NE(error.find("content hash"), std::string::npos) << error;
  // Another tile's file under this one's name: its size or its hash differs.
  writeAll(tile, readAll(eodm::Atlas::open(s.dir).tilePath(3)));
  const std::string swapped = errorAtTileZero(s.dir);
  EXPECT_NE(swapped.find(tile), std::string::npos) << swapped;
}

// A FIFO as the manifest, as a kept generation's manifest or as a tile is refused, naming it,
// before it is opened (eodm/regular_file.hpp), never waited on: the manifest and generations
// are opened as Map::open opens a map, and the tiles by Map::open.
TEST(Atlas, FifosAreRefusedWithoutBlocking) {
  const SmallAtlas s = smallAtlas();
  const std::string tile = eodm::Atlas::open(s.dir).tilePath(0);
  ASSERT_EQ(::unlink(tile.c_str()), 0);
  ASSERT_EQ(::mkfifo(tile.c_str(), 0600), 0);
  const std::string tileError = eodm::test::refusalOf(tile, [&s] {
    const eodm::Atlas atlas = eodm::Atlas::open(s.dir);
    const double p[2] = {3.5, 3.5};  // in tile 0
    atlas.distance(p);
  });
  EXPECT_NE(tileError.find(tile + ": not a regular file (a FIFO)"), std::string::npos) << tileError;
  eodm::AtlasOptions kept;
  kept.generation = 1;
  const std::string generation = s.dir + "/generations/1.eodm-atlas";
  ASSERT_EQ(::unlink(generation.c_str()), 0);
  ASSERT_EQ(::mkfifo(generation.c_str(), 0600), 0);
  const std::string keptError = eodm::test::refusalOf(generation, [&] { eodm::Atlas::open(s.dir, kept); });
  EXPECT_NE(keptError.find(generation + ": not a regular file (a FIFO)"), std::string::npos) << keptError;
  const std::string manifest = s.dir + "/manifest.eodm-atlas";
  ASSERT_EQ(::unlink(manifest.c_str()), 0);
  ASSERT_EQ(::mkfifo(manifest.c_str(), 0600), 0);
  const std::string error = eodm::test::refusalOf(manifest, [&s] { eodm::Atlas::open(s.dir); });
  EXPECT_NE(error.find(manifest + ": not a regular file (a FIFO)"), std::string::npos) << error;
}

// A tile whose own header frame differs from the one its manifest record implies, every checksum
// and the manifest's hash made to agree: refused when mapped, naming the file and the field.
TEST(Atlas, TileWhoseFrameLiesIsRefused) {
  namespace fmt = eodm::format;
  struct Case {
    const char* field;
    void (*change)(fmt::Header&);
  };
  const Case cases[] = {
      {"origin[0]", [](fmt::Header& h) { h.origin[0] += h.voxelSize; }},
      {"origin[1]", [](fmt::Header& h) { h.origin[1] -= 0.5 * h.voxelSize; }},
      {"voxel size", [](fmt::Header& h) { h.voxelSize *= 2; }},
      {"extentLo[1]", [](fmt::Header& h) { h.extentLo[1] += 1; }},
      {"extentHi[0]", [](fmt::Header& h) { h.extentHi[0] -= 1; }},
      {"extentHi[1]", [](fmt::Header& h) { h.extentHi[1] += 1; }},
      {"levels", [](fmt::Header& h) { h.levels += 1; }},
  };
  for (const Case& c : cases) {
    const SmallAtlas s = smallAtlas();
    std::vector<char> tile = readAll(eodm::Atlas::open(s.dir).tilePath(0));
    fmt::Header h;
    std::memcpy(&h, tile.data(), sizeof h);
    c.change(h);
    h.headerCrc = 0;
    h.headerCrc = eodm::crc32c::compute(&h, sizeof h);
    std::memcpy(tile.data(), &h, sizeof h);
    eodm::test::nameAsTile(s.dir, 0, tile);
    const std::string path = eodm::Atlas::open(s.dir).tilePath(0);
    const std::string error = errorAtTileZero(s.dir);
    EXPECT_NE(error.find(path), std::string::npos) << c.field << ": " << error;
    EXPECT_NE(error.find("its header's " + std::string(c.field) + " is "), std::string::npos) << c.field << ": " << error;
  }
  // A real 3D map over the same levels, voxels and origin (a 3D header over 2D sections is
  // refused by Map::open itself).
  const SmallAtlas s = smallAtlas();
  std::mt19937 rng(3);
  const eodmc::AlignedBytes solid = eodmc::compile(eodm::test::randomBoxes(3, 5, 12, 6, rng));
  eodm::test::nameAsTile(s.dir, 0, std::vector<char>(solid.data(), solid.data() + solid.size()));
  const std::string error = errorAtTileZero(s.dir);
  EXPECT_NE(error.find(eodm::Atlas::open(s.dir).tilePath(0) + ": its header's dimension is 3 where"), std::string::npos) << error;
}

// A real tile from another atlas of the same source with a smaller halo, named by a rewritten
// manifest: every hash agrees, its extent does not.
TEST(Atlas, TileOfAnotherAtlasIsRefusedByItsExtent) {
  const SmallAtlas s = smallAtlas();
  const std::string other = freshDirectory();
  eodmc::AtlasBuildOptions options;
  options.tileLevels = 4;
  options.halo = 1;
  eodmc::buildAtlas(s.list, other, options);
  eodm::test::nameAsTile(s.dir, 0, readAll(eodm::Atlas::open(other).tilePath(0)));
  const std::string error = errorAtTileZero(s.dir);
  EXPECT_NE(error.find(eodm::Atlas::open(s.dir).tilePath(0)), std::string::npos) << error;
  EXPECT_NE(error.find("its header's extentHi[0] is 17 where"), std::string::npos) << error;
  EXPECT_NE(error.find("implies 18"), std::string::npos) << error;
}

TEST(Atlas, CorruptManifestNamesFileAndByte) {
  const SmallAtlas s = smallAtlas();
  const std::string manifest = s.dir + "/manifest.eodm-atlas";
  const std::vector<char> good = readAll(manifest);
  struct Damage {
    size_t at;
    const char* says;
  };
  for (const Damage& damage : {Damage{200, "byte 128: record table checksum"}, Damage{40, "byte 132: header checksum"},
                               Damage{0, "byte 0: bad magic"}}) {
    std::vector<char> bad = good;
    bad[damage.at] ^= 0x01;
    writeAll(manifest, bad);
    try {
      eodm::Atlas::open(s.dir);
      ADD_FAILURE() << "a manifest damaged at byte " << damage.at << " was opened";
    } catch (const eodm::Error& e) {
      EXPECT_NE(std::string(e.what()).find(manifest + ": " + damage.says), std::string::npos) << e.what();
    }
  }
  std::vector<char> cut(good.begin(), good.end() - 64);
  writeAll(manifest, cut);
  EXPECT_THROW(eodm::Atlas::open(s.dir), eodm::Error);
  EXPECT_THROW(eodm::Atlas::open(s.dir + "/nowhere"), eodm::Error);
}

// World units that a map's header may not hold are refused in a manifest too, though every
// checksum agrees (eodm/world_units.hpp: the rule of Map::open, verify and the readers).
TEST(Atlas, ManifestWorldUnitsFollowTheMapsRule) {
  const SmallAtlas s = smallAtlas();
  const std::string manifest = s.dir + "/manifest.eodm-atlas";
  const std::vector<char> good = readAll(manifest);
  for (int field = 0; field < 2; ++field) {
    std::vector<char> bad = good;
    eodm::format::AtlasHeader h;
    std::memcpy(&h, bad.data(), sizeof h);
    if (field == 0) h.voxelSize = 1e-320;
    else h.origin[0] = 1e300;
    h.headerCrc = 0;
    h.headerCrc = eodm::crc32c::compute(&h, sizeof h);
    std::memcpy(bad.data(), &h, sizeof h);
    writeAll(manifest, bad);
    try {
      eodm::Atlas::open(s.dir);
      ADD_FAILURE() << (field == 0 ? "a voxel size of 1e-320" : "an origin of 1e300") << " was opened";
    } catch (const eodm::Error& e) {
      EXPECT_NE(std::string(e.what()).find(field == 0 ? "the resolution (voxel size) must be" : "the origin must be finite"),
                std::string::npos)
          << e.what();
    }
  }
  writeAll(manifest, good);
  EXPECT_NO_THROW(eodm::Atlas::open(s.dir));
}

// A real scan: geb079.bt at 10^5 points, atlas against the single map.
TEST(Atlas, RealScanEqualsTheSingleMap) {
  const std::string scan = std::string(EODM_SHARED_DIR) + "/maps/octomap/geb079.bt";
  if (!std::ifstream(scan)) GTEST_SKIP() << scan << " is absent (the shared maps are not here)";
  const eodmc::NodeList source = eodmc::readSource(scan);
  const eodmc::AlignedBytes bytes = eodmc::compile(source);
  const eodm::Map map = eodm::Map::view(bytes.data(), bytes.size());
  const std::string dir = freshDirectory();
  eodmc::AtlasBuildOptions options;
  options.tileLevels = 6;
  options.halo = 8;
  options.jobs = 2;
  const eodmc::AtlasResult built = eodmc::buildAtlas(source, dir, options);
  const eodm::Atlas atlas = eodm::Atlas::open(dir);
  double lo[3], hi[3];
  map.extent(lo, hi);
  std::mt19937 rng(7);
  long same = 0, close = 0, checks = 0, checksSame = 0;
  for (int i = 0; i < 100000; ++i) {
    double p[3];
    for (int a = 0; a < 3; ++a) p[a] = std::uniform_real_distribution<double>(lo[a], hi[a])(rng);
    const Metric metric = i % 2 ? Metric::Euclidean : Metric::L1;
    const double expect = map.distance(p, metric), got = atlas.distance(p, metric);
    same += got == expect;
    close += std::fabs(got - expect) <= 1e-12 * std::max(1.0, expect);
    const double r = 0.05 + 0.5 * (i % 7) / 7.0;
    if (std::fabs(r - expect) > 1e-9) ++checks, checksSame += atlas.check(p, r, metric) == map.check(p, r, metric);
  }
  std::printf("geb079.bt: %u tiles (%zu files, %llu bytes), 100000 points: %ld distances bit for bit, %ld within 1e-12, "
              "%ld of %ld checks equal\n",
              built.header.tileCount, built.distinctFiles, static_cast<unsigned long long>(built.tileBytes), same, close,
              checksSame, checks);
  EXPECT_EQ(close, 100000);
  EXPECT_EQ(checksSame, checks);
}

}  // namespace
