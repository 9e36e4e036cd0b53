// An update recompiles exactly the tiles whose reach a change meets, and its atlas is the one a
// fresh build of the new source makes (the same records, the same files), answering as the new
// source's single map; refresh() moves a reader to it keeping the tiles that did not change; an
// update killed at any step, by TERM or KILL, leaves the previous generation or the new one
// whole, and the next run leaves nothing behind.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "atlas_compare.hpp"
#include "atlas_files.hpp"
#include "atlas_sources.hpp"
#include "eodm/atlas.hpp"
#include "eodm/atlas_format.hpp"
#include "eodm/content_hash.hpp"
#include "eodm/format.hpp"
#include "eodmc/atlas_builder.hpp"
#include "eodmc/eodmc.hpp"
#include "oracle.hpp"

namespace {

namespace fmt = eodm::format;
using eodm::test::AtlasCounts;
using eodm::test::VoxelBox;

eodmc::AtlasBuildOptions optionsFor(int tileLevels, uint32_t halo) {
  eodmc::AtlasBuildOptions o;
  o.tileLevels = tileLevels;
  o.halo = halo;
  o.jobs = 2;
  return o;
}

// The records whose reach (own part grown by the halo, docs/atlas.md) meets the box with volume,
// from the manifest's grid alone.
std::vector<bool> tilesReaching(const eodm::Atlas& atlas, const VoxelBox& box) {
  const fmt::AtlasHeader& h = atlas.header();
  const int64_t world = int64_t{1} << h.levels, edge = int64_t{1} << h.tileLevels, halo = h.halo;
  std::vector<bool> out(atlas.tileCount());
  for (size_t i = 0; i < atlas.tileCount(); ++i) {
    bool meets = true;
    for (int a = 0; a < h.dimension; ++a) {
      const int64_t t = atlas.tile(i).index[a];
      const int64_t ownLo = t == h.tileLo[a] ? 0 : t * edge;
      const int64_t ownHi = t + 1 == int64_t{h.tileLo[a]} + h.tileDims[a] ? world : (t + 1) * edge;
      meets &= box.lo[a] < std::min(world, ownHi + halo) && box.hi[a] > std::max<int64_t>(0, ownLo - halo);
    }
    out[i] = meets;
  }
  return out;
}

bool sameRecord(const fmt::TileRecord& a, const fmt::TileRecord& b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// A source's frame as the atlas tests vary it: an extent inside the world, world units.
void placeInWorld(eodmc::NodeList& list, int variant) {
  const uint32_t n = 1u << list.levels;
  if (variant % 3 == 1) list.extent = eodmc::Extent{{1, 2, 0}, {n - 3, n - 1, list.dimension == 3 ? n : 0}};
  if (variant % 4 == 2) list.voxelSize = 0.05, list.origin[0] = -3.2, list.origin[1] = 1.7;
}

struct SingleMap {
  eodmc::AlignedBytes bytes;
  eodm::Map map;
  explicit SingleMap(const eodmc::NodeList& list) : bytes(eodmc::compile(list)), map(eodm::Map::view(bytes.data(), bytes.size())) {}
};

// A small box, inside the extent, whose centre voxel is free in `before`: adding it adds obstacles.
VoxelBox freeBox(const eodmc::NodeList& list, const eodm::Map& before, std::mt19937& rng) {
  const int d = list.dimension;
  for (int attempt = 0;; ++attempt) {
    VoxelBox b{{0, 0, 0}, {0, 0, 0}};
    double centre[3] = {0, 0, 0};
    for (int a = 0; a < d; ++a) {
      const uint32_t lo = list.extent ? list.extent->lo[a] : 0, hi = list.extent ? list.extent->hi[a] : 1u << list.levels;
      const uint32_t side = std::uniform_int_distribution<uint32_t>(1, 3)(rng);
      b.lo[a] = std::uniform_int_distribution<uint32_t>(lo, hi - side)(rng);
      b.hi[a] = b.lo[a] + side;
      centre[a] = list.origin[a] + (b.lo[a] + 0.5) * list.voxelSize;
    }
    if (before.distance(centre) > 0 || attempt > 1000) return b;
  }
}

TEST(AtlasUpdate, RecompilesOnlyTheTilesAChangeReaches) {
  std::mt19937 rng(31);
  AtlasCounts counts;
  long tiles = 0, recompiled = 0, rehashed = 0;
  for (int i = 0; i < 20; ++i) {
    const int d = i % 2 ? 3 : 2;
    const int levels = d == 2 ? 5 + i % 3 : 4 + i % 3;
    const int tileLevels = levels - 1 - (i / 2) % 3;  // 2 to 8 tiles per axis
    const uint32_t halo = (i / 3) % 3 == 0 ? 0 : 1 + rng() % 4;
    std::vector<VoxelBox> boxes = eodm::test::randomVoxelBoxes(d, levels, 3 + rng() % 8, 1u << (levels - 2), rng);
    eodmc::NodeList before = eodm::test::listOfBoxes(d, levels, boxes);
    placeInWorld(before, i);
    const SingleMap old(before);
    // Even cases add a box where the map was free, odd ones take the first box away.
    const bool adds = i % 4 < 2;
    const VoxelBox change = adds ? freeBox(before, old.map, rng) : boxes.front();
    if (adds) boxes.push_back(change);
    else boxes.erase(boxes.begin());
    eodmc::NodeList after = eodm::test::listOfBoxes(d, levels, boxes);
    placeInWorld(after, i);
    const std::string what = std::to_string(d) + "D #" + std::to_string(i) + " tiles 2^" + std::to_string(tileLevels) + " halo " +
                             std::to_string(halo) + (adds ? " (box added)" : " (box removed)");

    const std::string dir = eodm::test::freshAtlasDirectory();
    const eodmc::AtlasBuildOptions options = optionsFor(tileLevels, halo);
    eodmc::buildAtlas(before, dir, options);
    const eodm::Atlas first = eodm::Atlas::open(dir);
    const std::vector<fmt::TileRecord> was(&first.tile(0), &first.tile(0) + first.tileCount());
    const eodmc::AtlasResult r = eodmc::updateAtlas(after, dir, options);
    ASSERT_TRUE(r.published) << what;
    const eodm::Atlas now = eodm::Atlas::open(dir);
    ASSERT_EQ(now.generation(), 2u) << what;
    ASSERT_EQ(now.tileCount(), was.size()) << what;

    // Exactly the tiles whose reach the change meets have a new digest; the others keep their
    // record (and file) as they were.
    const std::vector<bool> reached = tilesReaching(now, change);
    size_t expected = 0;
    for (size_t t = 0; t < now.tileCount(); ++t) {
      expected += reached[t];
      const bool newDigest = now.tile(t).sourceLo != was[t].sourceLo || now.tile(t).sourceHi != was[t].sourceHi;
      EXPECT_EQ(newDigest, reached[t]) << what << ": tile " << t;
      if (!reached[t]) {
        EXPECT_TRUE(sameRecord(now.tile(t), was[t])) << what << ": tile " << t;
      }
      rehashed += now.tile(t).hashLo != was[t].hashLo;
    }
    EXPECT_EQ(r.compiledTiles, expected) << what;
    tiles += static_cast<long>(now.tileCount());
    recompiled += static_cast<long>(r.compiledTiles);

    // The atlas a fresh build of the new source makes: the same records, so the same files.
    const std::string fresh = eodm::test::freshAtlasDirectory();
    eodmc::buildAtlas(after, fresh, options);
    const eodm::Atlas built = eodm::Atlas::open(fresh);
    ASSERT_EQ(built.tileCount(), now.tileCount()) << what;
    for (size_t t = 0; t < now.tileCount(); ++t) EXPECT_TRUE(sameRecord(now.tile(t), built.tile(t))) << what << ": tile " << t;

    // And it answers as the new source's single map.
    const SingleMap single(after);
    eodm::test::expectAtlasIsTheMap(now, single.map, after, tileLevels, 250, 700 + i, what, counts);
  }
  std::printf("%ld tiles, %ld recompiled (%ld with a new file); %ld points, %ld distances (%ld bit for bit), %ld checks\n", tiles,
              recompiled, rehashed, counts.points, counts.distanceChecks, counts.bitwise, counts.collisionChecks);
}

// A small 2D atlas and a change to it, for the tests of readers and interruptions.
struct TwoSources {
  eodmc::NodeList a, b;
  std::vector<VoxelBox> added;
};

TwoSources twoSources(uint32_t seed, int added = 2) {
  std::mt19937 rng(seed);
  TwoSources s;
  std::vector<VoxelBox> boxes = eodm::test::randomVoxelBoxes(2, 6, 14, 10, rng);
  s.a = eodm::test::listOfBoxes(2, 6, boxes);
  for (int i = 0; i < added; ++i) s.added.push_back(eodm::test::randomVoxelBoxes(2, 6, 1, 4, rng).front());
  boxes.insert(boxes.end(), s.added.begin(), s.added.end());
  s.b = eodm::test::listOfBoxes(2, 6, boxes);
  return s;
}

TEST(AtlasUpdate, AnUnchangedSourcePublishesNothing) {
  const TwoSources s = twoSources(3);
  const std::string dir = eodm::test::freshAtlasDirectory();
  eodmc::buildAtlas(s.a, dir, optionsFor(3, 2));
  const eodmc::AtlasResult r = eodmc::updateAtlas(s.a, dir, optionsFor(3, 2));
  EXPECT_FALSE(r.published);
  EXPECT_EQ(r.compiledTiles, 0u);
  EXPECT_EQ(eodm::Atlas::open(dir).generation(), 1u);
  EXPECT_EQ(eodm::test::namesIn(dir + "/generations"), std::vector<std::string>{"1.eodm-atlas"});
}

TEST(AtlasUpdate, RefusesASourceOfOtherVoxels) {
  TwoSources s = twoSources(4);
  const std::string dir = eodm::test::freshAtlasDirectory();
  eodmc::buildAtlas(s.a, dir, optionsFor(3, 2));
  s.b.voxelSize = 0.5;
  try {
    eodmc::updateAtlas(s.b, dir, optionsFor(3, 2));
    ADD_FAILURE() << "an update to other voxels went through";
  } catch (const eodmc::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("build a new atlas"), std::string::npos) << e.what();
  }
  EXPECT_EQ(eodm::Atlas::open(dir).generation(), 1u);
  EXPECT_THROW(eodmc::updateAtlas(s.a, dir + "/nowhere", optionsFor(3, 2)), std::runtime_error);
}

TEST(AtlasUpdate, RefreshMovesAReaderAndKeepsTheTilesThatStayed) {
  const TwoSources s = twoSources(5);
  const SingleMap mapA(s.a), mapB(s.b);
  const std::string dir = eodm::test::freshAtlasDirectory();
  eodmc::buildAtlas(s.a, dir, optionsFor(3, 1));
  eodm::Atlas reader = eodm::Atlas::open(dir);
  for (size_t i = 0; i < reader.tileCount(); ++i) reader.tileMap(i);  // every tile mapped
  const eodm::Atlas untouched = eodm::Atlas::open(dir);  // maps nothing before the update
  eodm::AtlasOptions first;
  first.generation = 1;
  eodm::Atlas pinned = eodm::Atlas::open(dir, first);
  EXPECT_FALSE(reader.refresh()) << "nothing changed yet";

  eodmc::updateAtlas(s.b, dir, optionsFor(3, 1));
  AtlasCounts counts;
  eodm::test::expectAtlasIsTheMap(reader, mapA.map, s.a, 3, 300, 1, "before refresh", counts);
  const eodm::Atlas now = eodm::Atlas::open(dir);
  size_t same = 0;
  for (size_t i = 0; i < now.tileCount(); ++i) same += now.tile(i).hashLo == reader.tile(i).hashLo;
  ASSERT_LT(same, now.tileCount());

  EXPECT_TRUE(reader.refresh());
  EXPECT_EQ(reader.generation(), 2u);
  EXPECT_EQ(reader.mappedTiles(), same) << "the tiles whose file stayed are still mapped";
  eodm::test::expectAtlasIsTheMap(reader, mapB.map, s.b, 3, 300, 2, "after refresh", counts);
  EXPECT_FALSE(reader.refresh());

  // A reader that does not refresh keeps its generation whole, tiles mapped after the update
  // included; one opened at generation 1 stays there.
  eodm::test::expectAtlasIsTheMap(untouched, mapA.map, s.a, 3, 300, 3, "not refreshed", counts);
  EXPECT_FALSE(pinned.refresh());
  eodm::test::expectAtlasIsTheMap(pinned, mapA.map, s.a, 3, 300, 4, "generation 1", counts);
}

TEST(AtlasUpdate, RefreshThatFailsStaysWhereItWas) {
  const TwoSources s = twoSources(6);
  const SingleMap mapA(s.a);
  const std::string dir = eodm::test::freshAtlasDirectory();
  eodmc::buildAtlas(s.a, dir, optionsFor(3, 1));
  eodm::Atlas reader = eodm::Atlas::open(dir);
  // A manifest replaced (by rename, as writers do) with one that does not check.
  std::ifstream in(dir + "/manifest.eodm-atlas", std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), {});
  bytes[150] ^= 1;
  std::ofstream(dir + "/bad", std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  ASSERT_EQ(::rename((dir + "/bad").c_str(), (dir + "/manifest.eodm-atlas").c_str()), 0);
  EXPECT_THROW(reader.refresh(), eodm::Error);
  AtlasCounts counts;
  eodm::test::expectAtlasIsTheMap(reader, mapA.map, s.a, 3, 200, 5, "after a failed refresh", counts);
}

// Stops an update at each of its steps in a child process, by `sig`: the atlas then holds the
// previous generation or the new one, whole, and the next update finishes with no debris.
void killAtEachStep(int sig) {
  const TwoSources s = twoSources(7, 3);
  const SingleMap mapA(s.a), mapB(s.b);
  AtlasCounts counts;
  int killed = 0;
  for (int k = 0;; ++k) {
    const std::string dir = eodm::test::freshAtlasDirectory();
    eodmc::AtlasBuildOptions options = optionsFor(3, 1);
    options.jobs = 1;  // the child forks with no threads and makes none
    eodmc::buildAtlas(s.a, dir, options);
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      int steps = 0;
      options.step = [&](const char*) {
        if (steps++ == k) ::raise(sig);
      };
      try {
        eodmc::updateAtlas(s.b, dir, options);
      } catch (...) {
        ::_exit(2);
      }
      ::_exit(0);
    }
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    const bool stopped = WIFSIGNALED(status) && WTERMSIG(status) == sig;
    if (!stopped) {
      ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "step " << k;
    }
    killed += stopped;

    const eodm::Atlas now = eodm::Atlas::open(dir);
    const std::string what = "killed at step " + std::to_string(k);
    ASSERT_TRUE(now.generation() == 1 || now.generation() == 2) << what;
    for (size_t i = 0; i < now.tileCount(); ++i) EXPECT_NO_THROW(now.tileMap(i)) << what;
    eodm::test::expectAtlasIsTheMap(now, now.generation() == 1 ? mapA.map : mapB.map, now.generation() == 1 ? s.a : s.b, 3,
                                    150, 10 + k, what, counts);
    const eodmc::AtlasResult next = eodmc::updateAtlas(s.b, dir, options);
    const eodm::Atlas after = eodm::Atlas::open(dir);
    EXPECT_EQ(next.published, now.generation() == 1) << what;
    eodm::test::expectAtlasIsTheMap(after, mapB.map, s.b, 3, 150, 20 + k, what + ", then run again", counts);
    EXPECT_EQ(eodm::test::debrisIn(dir, after.generation()), std::vector<std::string>{}) << what;
    if (!stopped) break;
  }
  EXPECT_GE(killed, 5) << "three tiles, their sync, the generation file and the manifest";
}

TEST(AtlasUpdate, KilledAtEachStepLeavesAWholeGeneration) {
  killAtEachStep(SIGKILL);
  killAtEachStep(SIGTERM);
}

TEST(AtlasUpdate, DebrisOfAnInterruptedWriterIsRemoved) {
  const TwoSources s = twoSources(8);
  const std::string dir = eodm::test::freshAtlasDirectory();
  eodmc::buildAtlas(s.a, dir, optionsFor(3, 1));
  const std::string tile = eodm::Atlas::open(dir).tilePath(0);
  const std::vector<std::string> debris = {dir + "/manifest.eodm-atlas.tmp.4242.0", tile + ".tmp.Ab12Cd",
                                           dir + "/generations/1.eodm-atlas.tmp.4242.1",
                                           dir + "/generations/5.eodm-atlas"};  // written, never published
  const std::vector<std::string> kept = {dir + "/tiles/NOTES.txt", dir + "/README"};
  for (const std::string& f : debris) std::ofstream(f) << "left behind";
  for (const std::string& f : kept) std::ofstream(f) << "the user's";
  EXPECT_EQ(eodm::test::debrisIn(dir, 1).size(), debris.size());
  eodmc::updateAtlas(s.b, dir, optionsFor(3, 1));
  EXPECT_EQ(eodm::Atlas::open(dir).generation(), 2u) << "generation 5 was never published";
  EXPECT_EQ(eodm::test::debrisIn(dir, 2), std::vector<std::string>{});
  for (const std::string& f : kept) EXPECT_TRUE(std::ifstream(f).good()) << f;
}

// Going back to a source whose tiles are still in tiles/: a file of the right name and size but
// damaged bytes is written again, not trusted.
TEST(AtlasUpdate, ADamagedTileUnderItsNameIsWrittenAgain) {
  const TwoSources s = twoSources(12);
  const std::string dir = eodm::test::freshAtlasDirectory();
  eodmc::buildAtlas(s.a, dir, optionsFor(3, 1));
  const eodm::Atlas a = eodm::Atlas::open(dir);
  eodmc::updateAtlas(s.b, dir, optionsFor(3, 1));
  const eodm::Atlas b = eodm::Atlas::open(dir);
  size_t changed = 0;
  while (changed < a.tileCount() && a.tile(changed).hashLo == b.tile(changed).hashLo) ++changed;
  ASSERT_LT(changed, a.tileCount());
  {
    std::fstream tile(a.tilePath(changed), std::ios::in | std::ios::out | std::ios::binary);
    tile.seekp(static_cast<std::streamoff>(a.tile(changed).byteSize - 1));
    tile.put('\x5a');
  }
  const eodmc::AtlasResult r = eodmc::updateAtlas(s.a, dir, optionsFor(3, 1));
  EXPECT_GE(r.newFiles, 1u);
  const eodm::Atlas back = eodm::Atlas::open(dir);
  for (size_t i = 0; i < back.tileCount(); ++i) EXPECT_NO_THROW(back.tileMap(i)) << "tile " << i;
}

TEST(AtlasUpdate, OneWriterAtATime) {
  const TwoSources s = twoSources(9);
  const std::string dir = eodm::test::freshAtlasDirectory();
  eodmc::buildAtlas(s.a, dir, optionsFor(3, 1));
  eodmc::AtlasBuildOptions options = optionsFor(3, 1);
  std::string second;
  options.step = [&](const char* step) {
    if (std::string(step) != "tiles" || !second.empty()) return;
    try {
      eodmc::updateAtlas(s.a, dir, optionsFor(3, 1));
      second = "went through";
    } catch (const std::runtime_error& e) {
      second = e.what();
    }
  };
  eodmc::updateAtlas(s.b, dir, options);
  EXPECT_NE(second.find("another eodmc is writing this atlas"), std::string::npos) << second;
  EXPECT_EQ(eodm::Atlas::open(dir).generation(), 2u);
}

#ifdef EODMC_PATH
// The eodmc binary stopped by TERM or KILL at random moments of updates that recompile most
// tiles into new files, with named temporaries (EODMC_NAMED_TEMPORARIES) so that a kill can
// leave some: after each the atlas is the previous source's or the new one's, whole; TERM leaves
// no temporary; and the next completed run leaves no debris.
TEST(AtlasUpdate, EodmcStoppedAtRandomMomentsLeavesAWholeGeneration) {
  std::mt19937 rng(77);
  const int runs = 16;
  const std::string dir = eodm::test::freshAtlasDirectory();
  std::vector<std::string> lin;
  std::vector<std::array<double, 3>> points;
  for (int i = 0; i < 200; ++i)
    points.push_back({std::uniform_real_distribution<double>(0, 128)(rng), std::uniform_real_distribution<double>(0, 128)(rng),
                      std::uniform_real_distribution<double>(0, 128)(rng)});
  std::vector<std::vector<double>> want;  // per source
  for (int k = 0; k < runs + 3; ++k) {
    const eodmc::NodeList list = eodm::test::listOfBoxes(3, 7, eodm::test::randomVoxelBoxes(3, 7, 60, 24, rng));
    lin.push_back(dir + "-" + std::to_string(k) + ".lin");
    eodm::test::writeLinFile(list, lin.back());
    const SingleMap single(list);
    want.emplace_back();
    for (const auto& p : points) want.back().push_back(single.map.distance(p.data()));
  }
  auto run = [&](const std::vector<std::string>& args) {
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::setenv("EODMC_NAMED_TEMPORARIES", "1", 1);
      std::vector<char*> argv{const_cast<char*>("eodmc")};
      for (const std::string& s : args) argv.push_back(const_cast<char*>(s.c_str()));
      argv.push_back(nullptr);
      ::execv(EODMC_PATH, argv.data());
      ::_exit(127);
    }
    return pid;
  };
  auto finish = [](pid_t pid) {
    int status = 0;
    ::waitpid(pid, &status, 0);
    return status;
  };
  // Which source the atlas holds: all its answers are that source's (-1: none's).
  auto holds = [&](const eodm::Atlas& atlas) {
    for (size_t k = 0; k < want.size(); ++k) {
      bool all = true;
      for (size_t i = 0; i < points.size() && all; ++i)
        all = std::fabs(atlas.distance(points[i].data()) - want[k][i]) <= 1e-12 * std::max(1.0, want[k][i]);
      if (all) return static_cast<int>(k);
    }
    return -1;
  };
  ASSERT_EQ(finish(run({"atlas", "build", lin[0], "-o", dir, "--tile-size", "16", "--halo", "2", "-q"})), 0);
  const auto start = std::chrono::steady_clock::now();
  ASSERT_EQ(finish(run({"atlas", "update", dir, lin[1], "-q"})), 0);
  const double full = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  int interrupted = 0, held = 1;
  for (int k = 2; k < runs + 2; ++k) {
    const int sig = k % 2 ? SIGKILL : SIGTERM;
    const pid_t pid = run({"atlas", "update", dir, lin[k], "-q"});
    // Within the first half of a full update's time, so that on a loaded machine, where one
    // update may take less than another, the kills still land inside most of them.
    std::this_thread::sleep_for(std::chrono::duration<double>(std::uniform_real_distribution<double>(0, 0.5 * full)(rng)));
    ::kill(pid, sig);
    const int status = finish(pid);
    interrupted += WIFSIGNALED(status);
    const std::string what = std::string(sig == SIGKILL ? "KILL" : "TERM") + " of the update to source " + std::to_string(k);
    const eodm::Atlas now = eodm::Atlas::open(dir);
    for (size_t i = 0; i < now.tileCount(); ++i) ASSERT_NO_THROW(now.tileMap(i)) << what;
    const int source = holds(now);
    EXPECT_TRUE(source == held || source == k) << what << ": generation " << now.generation() << " holds source " << source;
    held = source;
    if (sig == SIGTERM) {
      for (const std::string& f : eodm::test::debrisIn(dir, now.generation()))
        EXPECT_EQ(f.find(".tmp."), std::string::npos) << what << " left " << f;
    }
  }
  ASSERT_EQ(finish(run({"atlas", "update", dir, lin[runs + 2], "-q"})), 0);
  const eodm::Atlas last = eodm::Atlas::open(dir);
  EXPECT_EQ(holds(last), runs + 2);
  EXPECT_EQ(eodm::test::debrisIn(dir, last.generation()), std::vector<std::string>{});
  std::printf("a full update took %.2f s; %d of %d runs were stopped by their signal\n", full, interrupted, runs);
  EXPECT_GE(interrupted, 1) << "the kills should land inside updates";
}
#endif

}  // namespace

namespace {

// Several sources as one world: a base scan and a list of what changed since (a .lin delta), the
// way a mapping process hands an update its news.
TEST(AtlasSources, ADeltaListUpdatesTheTilesItReaches) {
  const TwoSources s = twoSources(10, 1);
  eodmc::NodeList base = s.a, delta = eodm::test::listOfBoxes(2, 6, s.added);
  base.sourceFlags = eodm::format::kSourceHasUnknown;  // read with reading rules, as a scan is
  base.occupiedThreshold = 0.7;
  const eodmc::NodeList both = eodmc::mergeSources({base, delta}, {"base", "delta.lin"});
  EXPECT_EQ(both.nodes.size(), base.nodes.size() + delta.nodes.size());
  EXPECT_EQ(both.sourceFlags, base.sourceFlags) << "the first source's reading rules";
  const std::string dir = eodm::test::freshAtlasDirectory();
  eodmc::buildAtlas(base, dir, optionsFor(3, 1));
  const eodmc::AtlasResult r = eodmc::updateAtlas(both, dir, optionsFor(3, 1));
  EXPECT_LE(r.compiledTiles, 4u) << "one small box reaches at most four tiles";
  const SingleMap single(both);
  AtlasCounts counts;
  eodm::test::expectAtlasIsTheMap(eodm::Atlas::open(dir), single.map, both, 3, 300, 30, "base and delta", counts);
}

// Scans cropped differently: each source holds its part of one world of boxes in a frame of its
// own (its origin a whole number of voxels from the others', its own levels and extent), which
// splits their nodes differently. Merged, they are the world of the union: the same distances as
// the union built in one frame, at random points of the box around their extents, and the atlas
// of the merge is that map.
TEST(AtlasSources, SourcesInFramesOfOneLatticeMergeIntoTheirUnion) {
  std::mt19937 rng(21);
  AtlasCounts counts;
  for (int round = 0; round < 12; ++round) {
    const int d = 2 + round % 2, levels = 6;
    const double voxel = 0.25;
    const double base[3] = {-3.0, 1.5, 0.25};  // the union's world: origin, voxels of `voxel`
    std::vector<eodmc::NodeList> parts;
    std::vector<VoxelBox> all;
    std::vector<std::string> names;
    for (int k = 0; k < 3; ++k) {
      // Part k: a window of the union's world, at an offset of any whole number of voxels.
      uint32_t shift[3] = {0, 0, 0}, size[3] = {1, 1, 1};
      for (int a = 0; a < d; ++a)
        shift[a] = std::uniform_int_distribution<uint32_t>(0, 40)(rng),
        size[a] = std::uniform_int_distribution<uint32_t>(8, 64 - shift[a] < 8 ? 8 : 64 - shift[a])(rng);
      std::vector<VoxelBox> local = eodm::test::randomVoxelBoxes(d, 5, 6, 12, rng);
      std::vector<VoxelBox> kept;
      for (VoxelBox b : local) {
        bool inside = true;
        for (int a = 0; a < d; ++a) inside = inside && b.hi[a] <= size[a] && shift[a] + b.hi[a] <= 64;
        if (!inside) continue;
        kept.push_back(b);
        for (int a = 0; a < d; ++a) b.lo[a] += shift[a], b.hi[a] += shift[a];
        all.push_back(b);
      }
      eodmc::NodeList part = eodm::test::listOfBoxes(d, 5 + k % 2, kept);
      part.voxelSize = voxel;
      eodmc::Extent extent{};
      for (int a = 0; a < d; ++a) {
        part.origin[a] = base[a] + shift[a] * voxel;
        extent.lo[a] = 0, extent.hi[a] = std::min(size[a], 1u << part.levels);
      }
      if (d == 2) part.origin[2] = base[2];
      part.extent = extent;
      parts.push_back(part);
      names.push_back("part" + std::to_string(k));
    }
    const eodmc::NodeList merged = eodmc::mergeSources(parts, names);
    // The oracle: the union's boxes in the union's own frame, with the merge's extent.
    eodmc::NodeList one = eodm::test::listOfBoxes(d, levels + 1, all);
    one.voxelSize = voxel;
    std::copy(base, base + 3, one.origin);
    double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
    eodmc::Extent extent{};
    for (int a = 0; a < d; ++a) {
      const double mlo = merged.origin[a] + merged.extent->lo[a] * voxel, mhi = merged.origin[a] + merged.extent->hi[a] * voxel;
      extent.lo[a] = static_cast<uint32_t>(std::lround((mlo - base[a]) / voxel));
      extent.hi[a] = static_cast<uint32_t>(std::lround((mhi - base[a]) / voxel));
      lo[a] = mlo, hi[a] = mhi;
    }
    one.extent = extent;
    const eodmc::AlignedBytes mergedBytes = eodmc::compile(merged), oneBytes = eodmc::compile(one);
    const eodm::Map got = eodm::Map::view(mergedBytes.data(), mergedBytes.size());
    const eodm::Map want = eodm::Map::view(oneBytes.data(), oneBytes.size());
    int wrong = 0;
    for (int i = 0; i < 4000; ++i) {
      double p[3] = {0, 0, 0};
      for (int a = 0; a < d; ++a) {
        p[a] = std::uniform_real_distribution<double>(lo[a], hi[a])(rng);
        if (i % 4 == 0) p[a] = lo[a] + std::round((p[a] - lo[a]) / voxel * 2) * voxel / 2;  // grid lines, half voxels
      }
      if (d == 2) p[2] = 0;
      for (const eodm::Metric metric : {eodm::Metric::L1, eodm::Metric::Euclidean}) {
        const double g = got.distance(p, metric), w = want.distance(p, metric);
        if (!(std::fabs(g - w) <= 1e-9 * std::max(1.0, w)) && ++wrong <= 5)
          ADD_FAILURE() << "round " << round << " at (" << p[0] << ", " << p[1] << ", " << p[2] << "): " << g
                        << " against the union's " << w;
      }
    }
    EXPECT_EQ(wrong, 0) << "round " << round;
    const std::string dir = eodm::test::freshAtlasDirectory();
    eodmc::AtlasBuildOptions options;
    options.tileLevels = 3;
    options.halo = round % 3;
    eodmc::buildAtlas(merged, dir, options);
    eodm::test::expectAtlasIsTheMap(eodm::Atlas::open(dir), got, merged, options.tileLevels, 2000, 7 + round,
                                    "merged round " + std::to_string(round), counts);
  }
}

TEST(AtlasSources, SourcesOfAnotherFrameOrOtherRulesAreRefused) {
  const TwoSources s = twoSources(11);
  auto refused = [](std::vector<eodmc::NodeList> lists, const std::string& says) {
    try {
      eodmc::mergeSources(std::move(lists), {"first", "second"});
      return std::string("merged");
    } catch (const eodmc::InputError& e) {
      return std::string(e.what()).find(says) != std::string::npos ? std::string() : std::string(e.what());
    }
  };
  eodmc::NodeList other = s.b;
  other.voxelSize = 0.1;
  EXPECT_EQ(refused({s.a, other}, "second: its world"), "");
  other = s.b;
  other.origin[1] = 3.5;  // half a voxel off: on no common lattice
  EXPECT_EQ(refused({s.a, other}, "not a whole number of voxels apart"), "");
  other = s.b;
  other.dimension = 3;
  EXPECT_EQ(refused({s.a, other}, "share a dimension and a voxel size"), "");
  eodmc::NodeList scan = s.a, otherScan = s.b;
  scan.sourceFlags = otherScan.sourceFlags = eodm::format::kSourceHasUnknown;
  scan.occupiedThreshold = 0.7, otherScan.occupiedThreshold = 0.5;
  EXPECT_EQ(refused({scan, otherScan}, "other occupancy rules"), "");
}

}  // namespace
