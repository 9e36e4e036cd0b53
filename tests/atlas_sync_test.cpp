// Generations kept and removed (gc), what one atlas lacks of another (diff), and a copy brought
// to another's generation (pull) while a reader queries it in a loop, seeing only whole
// generations; a pull stopped at any step leaves the copy's previous generation.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "atlas_compare.hpp"
#include "atlas_files.hpp"
#include "eodm/atlas.hpp"
#include "eodm/content_hash.hpp"
#include "eodmc/atlas_builder.hpp"
#include "eodmc/atlas_sync.hpp"
#include "eodmc/eodmc.hpp"

namespace {

using eodm::test::VoxelBox;

eodmc::AtlasBuildOptions options() {
  eodmc::AtlasBuildOptions o;
  o.tileLevels = 3;
  o.halo = 1;
  return o;
}

// Generation g of a changing 2D world: the same base, and box g moved about.
std::vector<eodmc::NodeList> worlds(int count, uint32_t seed) {
  std::mt19937 rng(seed);
  const std::vector<VoxelBox> base = eodm::test::randomVoxelBoxes(2, 6, 12, 10, rng);
  std::vector<eodmc::NodeList> out;
  for (int g = 0; g < count; ++g) {
    std::vector<VoxelBox> boxes = base;
    const std::vector<VoxelBox> extra = eodm::test::randomVoxelBoxes(2, 6, 2, 5, rng);
    boxes.insert(boxes.end(), extra.begin(), extra.end());
    out.push_back(eodm::test::listOfBoxes(2, 6, boxes));
  }
  return out;
}

std::set<std::string> tileFiles(const std::string& dir) {
  std::set<std::string> out;
  for (const std::string& n : eodm::test::namesIn(dir + "/tiles")) out.insert(n);
  return out;
}

std::set<std::string> namedBy(const eodm::Atlas& atlas) {
  std::set<std::string> out;
  for (size_t i = 0; i < atlas.tileCount(); ++i) out.insert(eodm::format::toHex({atlas.tile(i).hashLo, atlas.tile(i).hashHi}) + ".eodm");
  return out;
}

eodm::Atlas generation(const std::string& dir, uint64_t g) {
  eodm::AtlasOptions o;
  o.generation = g;
  return eodm::Atlas::open(dir, o);
}

TEST(AtlasGc, KeepsWhatTheKeptGenerationsName) {
  const std::vector<eodmc::NodeList> w = worlds(4, 1);
  const std::string dir = eodm::test::freshAtlasDirectory();
  eodmc::buildAtlas(w[0], dir, options());
  for (int g = 1; g < 4; ++g) eodmc::updateAtlas(w[g], dir, options());
  ASSERT_EQ(eodm::Atlas::open(dir).generation(), 4u);
  std::vector<std::set<std::string>> names;
  for (uint64_t g = 1; g <= 4; ++g) names.push_back(namedBy(generation(dir, g)));
  std::set<std::string> all;
  for (const std::set<std::string>& n : names) all.insert(n.begin(), n.end());
  ASSERT_EQ(tileFiles(dir), all) << "every generation's files, the shared ones once";

  const eodmc::AtlasGcResult two = eodmc::collectAtlas(dir, 2);
  EXPECT_EQ(two.kept, (std::vector<uint64_t>{4, 3}));
  EXPECT_EQ(two.removedGenerations, (std::vector<uint64_t>{1, 2}));
  std::set<std::string> need = names[2];
  need.insert(names[3].begin(), names[3].end());
  EXPECT_EQ(tileFiles(dir), need);
  // The kept generations open and map every tile; the removed ones are gone.
  eodm::test::AtlasCounts counts;
  for (uint64_t g : {3u, 4u}) {
    const eodm::Atlas atlas = generation(dir, g);
    for (size_t i = 0; i < atlas.tileCount(); ++i) EXPECT_NO_THROW(atlas.tileMap(i)) << "generation " << g << " tile " << i;
    const eodmc::AlignedBytes bytes = eodmc::compile(w[g - 1]);
    eodm::test::expectAtlasIsTheMap(atlas, eodm::Map::view(bytes.data(), bytes.size()), w[g - 1], 3, 200, g, "kept generation", counts);
  }
  EXPECT_THROW(generation(dir, 2), eodm::Error);

  const eodmc::AtlasGcResult one = eodmc::collectAtlas(dir, 1);
  EXPECT_EQ(one.kept, std::vector<uint64_t>{4});
  EXPECT_EQ(tileFiles(dir), names[3]);
  EXPECT_EQ(eodmc::collectAtlas(dir, 1).removedTiles, 0u) << "a second gc has nothing to do";
}

TEST(AtlasGc, RefusesWhenAKeptGenerationCannotBeRead) {
  const std::vector<eodmc::NodeList> w = worlds(3, 2);
  const std::string dir = eodm::test::freshAtlasDirectory();
  eodmc::buildAtlas(w[0], dir, options());
  eodmc::updateAtlas(w[1], dir, options());
  eodmc::updateAtlas(w[2], dir, options());
  const std::set<std::string> before = tileFiles(dir);
  std::ofstream(dir + "/generations/2.eodm-atlas", std::ios::trunc) << "not a manifest";
  EXPECT_THROW(eodmc::collectAtlas(dir, 2), eodm::Error);
  EXPECT_EQ(tileFiles(dir), before) << "nothing removed";
  EXPECT_EQ(eodm::test::namesIn(dir + "/generations").size(), 3u);
  // Keeping only the current generation does not need it.
  EXPECT_NO_THROW(eodmc::collectAtlas(dir, 1));
}

TEST(AtlasGc, AGenerationFileMustSayItsGeneration) {
  const std::vector<eodmc::NodeList> w = worlds(2, 7);
  const std::string dir = eodm::test::freshAtlasDirectory();
  eodmc::buildAtlas(w[0], dir, options());
  eodmc::updateAtlas(w[1], dir, options());
  std::ifstream in(dir + "/generations/1.eodm-atlas", std::ios::binary);
  std::ofstream(dir + "/generations/2.eodm-atlas", std::ios::binary | std::ios::trunc) << in.rdbuf();
  try {
    generation(dir, 2);
    ADD_FAILURE() << "generation 1's manifest opened as generation 2";
  } catch (const eodm::Error& e) {
    EXPECT_NE(std::string(e.what()).find("2.eodm-atlas: byte 120: generation 1, but the file is named for generation 2"),
              std::string::npos) << e.what();
  }
}

TEST(AtlasDiff, ListsTheTilesAndBytesToShip) {
  const std::vector<eodmc::NodeList> w = worlds(2, 3);
  const std::string a = eodm::test::freshAtlasDirectory(), b = eodm::test::freshAtlasDirectory();
  eodmc::buildAtlas(w[0], a, options());
  eodmc::buildAtlas(w[0], b, options());
  eodmc::updateAtlas(w[1], b, options());
  const eodm::Atlas from = eodm::Atlas::open(a), to = eodm::Atlas::open(b);
  size_t changed = 0;
  uint64_t bytes = 0;
  std::set<std::string> shipped;
  for (size_t i = 0; i < to.tileCount(); ++i) {
    if (to.tile(i).hashLo == from.tile(i).hashLo && to.tile(i).hashHi == from.tile(i).hashHi) continue;
    ++changed;
    if (shipped.insert(eodm::format::toHex({to.tile(i).hashLo, to.tile(i).hashHi})).second) bytes += to.tile(i).byteSize;
  }
  ASSERT_GT(changed, 0u);
  const eodmc::AtlasDiff diff = eodmc::diffAtlases(a, b);
  EXPECT_EQ(diff.fromGeneration, 1u);
  EXPECT_EQ(diff.toGeneration, 2u);
  EXPECT_EQ(diff.changed.size(), changed);
  EXPECT_EQ(diff.shipFiles, shipped.size());
  EXPECT_EQ(diff.shipBytes, bytes);
  EXPECT_FALSE(diff.same);
  // Into a directory with no atlas, everything ships; from B to itself, nothing.
  const eodmc::AtlasDiff fresh = eodmc::diffAtlases(a + "/none", b);
  EXPECT_EQ(fresh.changed.size(), to.tileCount());
  EXPECT_EQ(fresh.shipFiles, namedBy(to).size());
  const eodmc::AtlasDiff same = eodmc::diffAtlases(b, b);
  EXPECT_TRUE(same.same);
  EXPECT_EQ(same.shipFiles, 0u);
  EXPECT_TRUE(same.changed.empty());
}

// The reader of a robot: refreshes between rounds of queries on DST and checks every answer of
// a round against the single map of the generation it is on.
struct Reader {
  Reader(const std::string& d, const std::vector<std::vector<double>>& w, const std::vector<std::array<double, 2>>& p)
      : dir(d), want(w), points(p) {}
  const std::string& dir;
  const std::vector<std::vector<double>>& want;  // per generation (index g - 1)
  const std::vector<std::array<double, 2>>& points;
  std::atomic<bool> stop{false};
  std::atomic<uint64_t> latest{0};  // the generation of the last round, for the test to wait on
  long rounds = 0, wrong = 0, errors = 0;
  std::set<uint64_t> seen;

  void run() {
    eodm::Atlas atlas = eodm::Atlas::open(dir);
    while (!stop) {
      try {
        atlas.refresh();
        const uint64_t g = atlas.generation();
        seen.insert(g);
        for (size_t i = 0; i < points.size(); ++i) {
          const double got = atlas.distance(points[i].data(), eodm::Metric::Euclidean), w = want[g - 1][i];
          wrong += !(got == w || std::fabs(got - w) <= 1e-12 * std::max(1.0, w));
        }
        ++rounds;
        latest = g;
      } catch (const eodm::Error&) {
        ++errors;  // a tile missing: never, as the pull copies tiles before the manifest
      }
    }
  }
};

TEST(AtlasPull, AReaderOfTheCopySeesOnlyWholeGenerations) {
  const int generations = 6;
  const std::vector<eodmc::NodeList> w = worlds(generations, 4);
  std::mt19937 rng(8);
  std::vector<std::array<double, 2>> points;
  for (int i = 0; i < 400; ++i)
    points.push_back({std::uniform_real_distribution<double>(0, 64)(rng), std::uniform_real_distribution<double>(0, 64)(rng)});
  std::vector<std::vector<double>> want;
  for (const eodmc::NodeList& list : w) {
    const eodmc::AlignedBytes bytes = eodmc::compile(list);
    const eodm::Map map = eodm::Map::view(bytes.data(), bytes.size());
    want.emplace_back();
    for (const auto& p : points) want.back().push_back(map.distance(p.data(), eodm::Metric::Euclidean));
  }
  const std::string src = eodm::test::freshAtlasDirectory(), dst = eodm::test::freshAtlasDirectory() + "/robot";
  eodmc::buildAtlas(w[0], src, options());
  EXPECT_EQ(eodmc::pullAtlas(src, dst).copiedFiles, eodm::Atlas::open(src).tileCount());

  Reader reader(dst, want, points);
  const eodm::Atlas stale = eodm::Atlas::open(dst);  // never refreshed: generation 1 to the end
  std::thread thread([&] { reader.run(); });
  for (int g = 1; g < generations; ++g) {
    eodmc::updateAtlas(w[g], src, options());
    const eodmc::AtlasDiff diff = eodmc::diffAtlases(dst, src);
    const eodmc::AtlasPullResult r = eodmc::pullAtlas(src, dst);
    EXPECT_EQ(r.generation, static_cast<uint64_t>(g + 1));
    EXPECT_EQ(r.copiedFiles, diff.shipFiles);
    EXPECT_EQ(r.copiedBytes, diff.shipBytes);
    std::this_thread::sleep_for(std::chrono::milliseconds(30));  // let the reader see it
  }
  // The last generation is reached by the reader's next refresh, however slow the machine (a
  // bounded wait: a reader that never moves fails the test below).
  for (int i = 0; i < 2000 && reader.latest != static_cast<uint64_t>(generations); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  reader.stop = true;
  thread.join();
  EXPECT_EQ(reader.wrong, 0) << "answers of a mixed generation";
  EXPECT_EQ(reader.errors, 0);
  EXPECT_GE(reader.seen.size(), 2u);
  EXPECT_EQ(*reader.seen.rbegin(), static_cast<uint64_t>(generations));
  for (size_t i = 0; i < points.size(); ++i) EXPECT_EQ(stale.distance(points[i].data(), eodm::Metric::Euclidean), want[0][i]);
  EXPECT_FALSE(eodmc::pullAtlas(src, dst).published) << "already there";
  std::printf("the reader ran %ld rounds of %zu queries over generations", reader.rounds, points.size());
  for (uint64_t g : reader.seen) std::printf(" %llu", static_cast<unsigned long long>(g));
  std::printf("\n");
}

TEST(AtlasPull, StoppedAtEachStepLeavesTheCopysGeneration) {
  const std::vector<eodmc::NodeList> w = worlds(2, 5);
  const std::string src = eodm::test::freshAtlasDirectory();
  eodmc::buildAtlas(w[0], src, options());
  const std::string base = eodm::test::freshAtlasDirectory() + "/robot";
  eodmc::pullAtlas(src, base);
  eodmc::updateAtlas(w[1], src, options());
  int stopped = 0;
  for (int k = 0;; ++k) {
    const std::string dst = eodm::test::freshAtlasDirectory() + "/robot";
    eodmc::pullAtlas(base, dst);  // generation 1
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      int steps = 0;
      try {
        eodmc::pullAtlas(src, dst, [&](const char*) {
          if (steps++ == k) ::raise(SIGKILL);
        });
      } catch (...) {
        ::_exit(2);
      }
      ::_exit(0);
    }
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    const bool killed = WIFSIGNALED(status);
    stopped += killed;
    const eodm::Atlas now = eodm::Atlas::open(dst);
    ASSERT_TRUE(now.generation() == 1 || now.generation() == 2) << "step " << k;
    for (size_t i = 0; i < now.tileCount(); ++i) EXPECT_NO_THROW(now.tileMap(i)) << "step " << k;
    eodmc::pullAtlas(src, dst);
    EXPECT_EQ(eodm::Atlas::open(dst).generation(), 2u);
    EXPECT_EQ(eodm::test::debrisIn(dst, 2), std::vector<std::string>{}) << "step " << k;
    if (!killed) break;
  }
  EXPECT_GE(stopped, 3);
}

TEST(AtlasPull, RefusesToGoBackOrToCopyADamagedTile) {
  const std::vector<eodmc::NodeList> w = worlds(2, 6);
  const std::string src = eodm::test::freshAtlasDirectory(), dst = eodm::test::freshAtlasDirectory();
  eodmc::buildAtlas(w[0], src, options());
  eodmc::buildAtlas(w[0], dst, options());
  eodmc::updateAtlas(w[1], dst, options());
  EXPECT_THROW(eodmc::pullAtlas(src, dst), std::runtime_error) << "generation 2 to 1";
  EXPECT_THROW(eodmc::pullAtlas(src, src), std::runtime_error);

  eodmc::updateAtlas(w[1], src, options());
  eodmc::updateAtlas(w[0], src, options());  // generation 3, back to world 0's tiles
  const std::string fresh = eodm::test::freshAtlasDirectory() + "/robot";
  const eodm::Atlas atlas = eodm::Atlas::open(src);
  {
    std::fstream tile(atlas.tilePath(0), std::ios::in | std::ios::out | std::ios::binary);
    tile.seekp(static_cast<std::streamoff>(atlas.tile(0).byteSize - 1));
    tile.put('\x55');
  }
  try {
    eodmc::pullAtlas(src, fresh);
    ADD_FAILURE() << "a damaged tile was copied";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(atlas.tilePath(0)), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::ifstream(fresh + "/manifest.eodm-atlas").good()) << "no manifest without its tiles";
}

}  // namespace
