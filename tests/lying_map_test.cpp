// Maps that lie: damage a buggy or hostile writer could leave, with every checksum recomputed so
// that only the meaning of the bytes is wrong. Verify::Full's geometry (the black set against
// the boxes, every bound against the boxes) catches what it can see; what only the encoding's
// details hold (a candidate list, a face function, a face's minimum) the rebuild from the map's
// own boxes catches (eodmc::rebuildAndCompare, `eodmc verify`). docs/format.md, "What verify
// proves".
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "eodm/crc32c.hpp"
#include "eodm/eodm.hpp"
#include "eodm/format.hpp"
#include "eodm_builder.hpp"
#include "compiled_map.hpp"
#include "map_rebuild.hpp"
#include "memory_budget.hpp"
#include "eodmc/input_error.hpp"
#include "hollow_world_map.hpp"
#include "oracle.hpp"

namespace {

namespace fmt = eodm::format;
using Id = fmt::SectionId;

// A file's bytes with typed access to its header and sections, and the checksums made right again.
struct Bytes {
  std::vector<unsigned char> b;

  fmt::Header& header() { return *reinterpret_cast<fmt::Header*>(b.data()); }
  template <class T>
  T* section(Id id) {
    return reinterpret_cast<T*>(b.data() + header().sections[static_cast<uint32_t>(id) - 1].offset);
  }
  uint64_t records(Id id) {
    return header().sections[static_cast<uint32_t>(id) - 1].size / fmt::section(id).recordSize(header().dimension);
  }
  void fixChecksums() {
    fmt::Header& h = header();
    for (uint32_t i = 0; i < h.sectionCount; ++i)
      h.sections[i].crc32c = eodm::crc32c::compute(b.data() + h.sections[i].offset, h.sections[i].size);
    h.headerCrc = 0;
    h.headerCrc = eodm::crc32c::compute(&h, sizeof h);
  }
  // The box tree's bounds recomputed from the boxes (its shape: format.hpp), as an honest
  // writer of the altered boxes would store them.
  void fixBoxTree() {
    const int d = header().dimension;
    const int32_t* boxes = section<int32_t>(Id::Boxes);
    int32_t* tree = section<int32_t>(Id::BoxTree);
    std::function<void(uint64_t, uint64_t, uint64_t)> bound = [&](uint64_t node, uint64_t first, uint64_t count) {
      int32_t* t = tree + 2 * d * node;
      for (int a = 0; a < d; ++a) t[a] = INT32_MAX, t[d + a] = INT32_MIN;
      for (uint64_t i = first; i < first + count; ++i)
        for (int a = 0; a < d; ++a)
          t[a] = std::min(t[a], boxes[2 * d * i + a]), t[d + a] = std::max(t[d + a], boxes[2 * d * i + d + a]);
      if (count <= fmt::kBoxTreeLeafBoxes) return;
      const uint64_t half = count / 2;
      bound(node + 1, first, half);
      bound(node + 1 + fmt::boxTreeNodes(half), first + half, count - half);
    };
    bound(0, 0, header().boxCount);
  }
};

class LyingMap : public ::testing::Test {
 protected:
  // A 3D map with every encoding: index blocks, bricks, mixed cells, lists and face leaves.
  static void SetUpTestSuite() {
    std::mt19937 rng(5);
    const eodmc::NodeList list = eodm::test::randomBoxes(3, 7, 40, 10, rng);
    eodmc::BuildOptions options;
    options.maxListLength = 2;
    const eodmc::AlignedBytes bytes = eodmc::serialize(eodmc::buildEodm(list, nullptr, options));
    good_ = new Bytes{std::vector<unsigned char>(bytes.data(), bytes.data() + bytes.size())};
  }
  static void TearDownTestSuite() { delete good_; }

  // The error Verify::Full gives for `b`, or "" when it passes.
  static std::string fullError(const Bytes& b) {
    eodmc::AlignedBytes copy(b.b.size());
    std::memcpy(copy.data(), b.b.data(), b.b.size());
    try {
      eodm::Map::view(copy.data(), copy.size(), eodm::OpenOptions{eodm::Verify::Full, "lying"});
    } catch (const eodm::Error& e) {
      return e.what();
    }
    return "";
  }

  // Where the rebuild from the file's own boxes first differs from it, or "".
  static std::string rebuildDifference(const Bytes& b) {
    eodmc::AlignedBytes copy(b.b.size());
    std::memcpy(copy.data(), b.b.data(), b.b.size());
    eodmc::RebuildOptions options;
    options.threads = 1;
    return eodmc::rebuildAndCompare(copy.data(), copy.size(), "lying", options).difference;
  }

  static Bytes altered(const std::function<void(Bytes&)>& change, bool fixBoxTree = false) {
    Bytes b = *good_;
    change(b);
    if (fixBoxTree) b.fixBoxTree();
    b.fixChecksums();
    return b;
  }

  static Bytes* good_;
};

Bytes* LyingMap::good_ = nullptr;

TEST_F(LyingMap, TheHonestMapPassesBothAndHasEveryEncoding) {
  EXPECT_EQ(fullError(*good_), "");
  EXPECT_EQ(rebuildDifference(*good_), "");
  for (Id id : {Id::IndexBlocks, Id::Bricks, Id::Faces, Id::Lists, Id::Cell1, Id::Cell2})
    EXPECT_GT(good_->records(id), 0u) << fmt::section(id).name << ": the test map should have some";
}

// What Verify::Full sees: the structure, the black set and the bounds.
TEST_F(LyingMap, FullVerificationCatchesWrongGeometry) {
  struct Case {
    const char* what;
    std::function<void(Bytes&)> change;
    const char* expect;
    bool fixBoxTree = false;
  };
  auto firstNode = [](Bytes& b, const std::function<bool(const fmt::NodeRecord&)>& which) -> fmt::NodeRecord& {
    fmt::NodeRecord* n = b.section<fmt::NodeRecord>(Id::Nodes);
    for (uint64_t i = 0; i < b.records(Id::Nodes); ++i)
      if (which(n[i])) return n[i];
    ADD_FAILURE() << "no such node in the test map";
    return n[0];
  };
  auto whiteLeaf = [](const fmt::NodeRecord& r) {
    return (r.kind() == fmt::NodeKind::Faces || r.kind() == fmt::NodeKind::List) && r.lower + 4 < r.centre;
  };
  const Case cases[] = {
      {"a top cell's lower bound at the maximum",
       [](Bytes& b) {
         fmt::TopCell* c = b.section<fmt::TopCell>(Id::TopCells);
         for (uint64_t i = 0; i < b.records(Id::TopCells); ++i) c[i].lower = fmt::kUnbounded - 1;
       },
       "top cell's lower bound exceeds"},
      {"every TopLower byte at the maximum",
       [](Bytes& b) {
         uint8_t* bytes = b.section<uint8_t>(Id::TopLower);
         for (uint64_t i = 0; i < b.records(Id::TopLower); ++i) bytes[i] = 255;
       },
       "TopLower byte 255 exceeds the distance over its cell"},
      {"every leaf marked white",
       [](Bytes& b) {
         fmt::NodeRecord* n = b.section<fmt::NodeRecord>(Id::Nodes);
         for (uint64_t i = 0; i < b.records(Id::Nodes); ++i)
           if (n[i].black()) n[i] = fmt::NodeRecord::make(fmt::NodeKind::Bounded, 0, 0, 0);
         fmt::Brick* k = b.section<fmt::Brick>(Id::Bricks);
         for (uint64_t i = 0; i < b.records(Id::Bricks); ++i) k[i].black = 0;
       },
       "the stored boxes hold"},
      {"a brick's black voxels cleared",
       [](Bytes& b) { b.section<fmt::Brick>(Id::Bricks)[0].black = 0; }, "the stored boxes hold"},
      {"a white voxel of a brick made black",
       [](Bytes& b) {
         fmt::Brick& k = b.section<fmt::Brick>(Id::Bricks)[0];
         k.black |= uint64_t{1} << __builtin_ctzll(~k.black);  // its lowest white voxel
       },
       "no stored box covers"},
      {"an index block that names itself",
       [](Bytes& b) { b.section<uint32_t>(Id::IndexBlocks)[0] = fmt::kIndexBlock | 0; }, "index"},
      {"the centre bound one unit low",
       [&](Bytes& b) { firstNode(b, whiteLeaf).centre -= 1; }, "centre bound"},
      {"the lower bound raised",
       [&](Bytes& b) {
         fmt::NodeRecord& r = firstNode(b, whiteLeaf);
         r.lower = static_cast<uint16_t>(r.centre + 3);
       },
       "lower bound exceeds"},
      // Raised only part of the way to the centre's distance: a check against the centre's
      // distance instead of the node's own least one would pass it.
      {"the lower bound raised, still below the centre's",
       [&](Bytes& b) {
         fmt::NodeRecord& r = firstNode(b, whiteLeaf);
         r.lower = static_cast<uint16_t>(r.lower + 2);
       },
       "lower bound exceeds"},
      {"bound shift 16",
       [](Bytes& b) { b.header().boundShift = 16; }, "bound"},
      {"top levels 0", [](Bytes& b) { b.header().topLevels = 0; }, "top"},
      {"an inverted box",
       [](Bytes& b) { std::swap(b.section<int32_t>(Id::Boxes)[0], b.section<int32_t>(Id::Boxes)[3]); },
       "is empty or outside the world"},
      {"an extreme box", [](Bytes& b) { b.section<int32_t>(Id::Boxes)[3] = INT32_MAX; },
       "is empty or outside the world"},
      {"a box grown into free space, its box tree rewritten to match",
       [](Bytes& b) {
         int32_t* box = b.section<int32_t>(Id::Boxes);
         box[0] = std::max(0, box[0] - 3);  // lo x
       },
       "", true},
      {"a box shrunk off its black leaves, its box tree rewritten to match",
       [](Bytes& b) {
         int32_t* box = b.section<int32_t>(Id::Boxes);
         box[3] = box[0] + (box[3] - box[0]) / 2;  // hi x halfway
         if (box[3] == box[0]) ++box[3];
       },
       "", true},
  };
  for (const Case& c : cases) {
    const std::string e = fullError(altered(c.change, c.fixBoxTree));
    EXPECT_NE(e, "") << c.what << ": passed Verify::Full";
    EXPECT_NE(e.find(c.expect), std::string::npos) << c.what << ": got \"" << e << "\"";
    EXPECT_NE(e.find("byte "), std::string::npos) << c.what << ": no byte offset in \"" << e << "\"";
  }
}

// What only the encoding holds: Verify::Full cannot tell, the rebuild can, and names the section.
TEST_F(LyingMap, TheRebuildCatchesWrongEncodings) {
  struct Case {
    const char* what;
    std::function<void(Bytes&)> change;
    const char* expect;
  };
  const Case cases[] = {
      {"a face's minimum raised",
       [](Bytes& b) {
         fmt::FaceEntry& f = b.section<fmt::FaceEntry>(Id::Faces)[0];
         f = fmt::FaceEntry::make(f.ref, f.face(), f.last(), f.minimum() + 6);
       },
       "section Faces"},
      {"a face function's height lowered",
       [](Bytes& b) {
         fmt::Cell2* c = b.section<fmt::Cell2>(Id::Cell2);
         for (uint64_t i = 0; i < b.records(Id::Cell2); ++i)
           if (c[i].eta != fmt::kInfinity && c[i].eta > 2) {
             c[i].eta -= 2;
             return;
           }
       },
       "section Cell2"},
      {"an edge function's end value changed",
       [](Bytes& b) {
         fmt::Cell1* c = b.section<fmt::Cell1>(Id::Cell1);
         for (uint64_t i = 0; i < b.records(Id::Cell1); ++i)
           if (c[i].end[0] != fmt::kInfinity) {
             c[i].end[0] += 1;
             return;
           }
       },
       "section Cell1"},
      {"a candidate list naming another box",
       [](Bytes& b) {
         uint32_t* l = b.section<uint32_t>(Id::Lists);
         l[1] = (l[1] + 1) % b.header().boxCount;
       },
       "section Lists"},
      {"the recorded options changed",
       [](Bytes& b) { b.section<fmt::BuildRecord>(Id::Build)->maxListLength = 16; }, "differs from the rebuild"},
  };
  for (const Case& c : cases) {
    const Bytes b = altered(c.change);
    ASSERT_NE(b.b, good_->b) << c.what << ": the test map has nothing to change";
    const std::string full = fullError(b);
    const std::string e = rebuildDifference(b);
    EXPECT_NE(e.find(c.expect), std::string::npos) << c.what << ": got \"" << e << "\" (Verify::Full: \"" << full << "\")";
  }
}

// Every list node and brick of `m` made to name the list at word 0 of Lists, which becomes
// `count` words entry(0), entry(1), ... and no Euclidean part; the rest of the section one-box
// lists without one, so that it still parses as lists to its end when the section's size less
// `count` + 2 is a multiple of 3.
Bytes allNamingOneList(Bytes m, uint64_t count, const std::function<uint32_t(uint64_t)>& entry) {
  uint32_t* l = m.section<uint32_t>(Id::Lists);
  const uint64_t words = m.records(Id::Lists);
  l[0] = static_cast<uint32_t>(count);
  const uint32_t filler[3] = {1, 0, fmt::kNoEuclideanList};
  for (uint64_t k = 1; k < words; ++k)
    l[k] = k <= count ? entry(k - 1) : k == count + 1 ? fmt::kNoEuclideanList : filler[(k - count - 2) % 3];
  fmt::NodeRecord* n = m.section<fmt::NodeRecord>(Id::Nodes);
  for (uint64_t i = 0; i < m.records(Id::Nodes); ++i)
    if (n[i].kind() == fmt::NodeKind::List) n[i] = fmt::NodeRecord::make(fmt::NodeKind::List, 0, n[i].centre, n[i].lower);
  fmt::Brick* bricks = m.section<fmt::Brick>(Id::Bricks);
  for (uint64_t i = 0; i < m.records(Id::Bricks); ++i) bricks[i].list = 0;
  m.fixChecksums();
  return m;
}

// Many nodes naming one long list: Verify::Full's work is bounded by the file's size, not by the
// nodes times the list. A list of repeated entries, or longer than the box count, is refused as
// the Lists section is read; a list of distinct boxes that every node names is checked and
// sorted once, and passes (the geometry holds: every box is listed), leaving it to the rebuild.
// docs/fuzzing.md has the time of the same construction at scale (EODM_SHARED_LIST_MAP writes
// the passing one there, for `eodmc verify`).
TEST(LyingLists, ManyNodesNamingOneLongListCostTheListOnce) {
  std::mt19937 rng(9);
  const char* scale = std::getenv("EODM_SHARED_LIST_BOXES");
  const int boxes = scale ? std::atoi(scale) : 400;
  eodmc::BuildOptions options;
  options.maxListLength = 64;
  const eodmc::AlignedBytes bytes =
      eodmc::serialize(eodmc::buildEodm(eodm::test::randomBoxes(3, 9, boxes, 1, rng), nullptr, options));
  const Bytes good{std::vector<unsigned char>(bytes.data(), bytes.data() + bytes.size())};
  Bytes probe = good;
  const uint64_t boxCount = probe.header().boxCount, words = probe.records(Id::Lists);
  ASSERT_GT(words, boxCount + 2) << "the test map needs a Lists section longer than its boxes";

  auto fullError = [](const Bytes& b) {
    eodmc::AlignedBytes copy(b.b.size());
    std::memcpy(copy.data(), b.b.data(), b.b.size());
    try {
      eodm::Map::view(copy.data(), copy.size(), eodm::OpenOptions{eodm::Verify::Full, "lying"});
    } catch (const eodm::Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string repeated = fullError(allNamingOneList(good, boxCount, [](uint64_t) { return 0u; }));
  EXPECT_NE(repeated.find("the list at word 0 of Lists names box 0 twice"), std::string::npos) << repeated;
  const std::string tooLong = fullError(allNamingOneList(good, words - 1, [&](uint64_t k) { return k % boxCount; }));
  EXPECT_NE(tooLong.find("boxes, more than the " + std::to_string(boxCount) + " stored"), std::string::npos) << tooLong;

  uint64_t count = boxCount;
  while ((words - count - 2) % 3 != 0) --count;
  const Bytes shared = allNamingOneList(good, count, [&](uint64_t k) { return static_cast<uint32_t>(count - 1 - k); });
  EXPECT_EQ(fullError(shared), "");
  eodmc::AlignedBytes copy(shared.b.size());
  std::memcpy(copy.data(), shared.b.data(), shared.b.size());
  eodmc::RebuildOptions rebuild;
  rebuild.threads = 1;
  const std::string difference = eodmc::rebuildAndCompare(copy.data(), copy.size(), "lying", rebuild).difference;
  EXPECT_NE(difference.find("section"), std::string::npos) << difference;
  if (const char* out = std::getenv("EODM_SHARED_LIST_MAP"))
    std::ofstream(out, std::ios::binary).write(reinterpret_cast<const char*>(shared.b.data()), shared.b.size());
}

// A few KiB that Verify::Full accepts and whose header claims a rebuild of millions of obstacle
// nodes (hollow_world_map.hpp): the rebuild counts them before storing any, and refuses what
// --max-memory cannot hold, or more than the black leaves the file can hold, before allocating.
// EODM_HOLLOW_WORLD_MAP=PATH writes the one of edge 1300 (1,792 bytes, 12 M obstacle nodes: an
// estimate of 11.6 GiB, under the half of 24 GB that capped verify before, docs/fuzzing.md).
TEST(LyingRebuild, TheRebuildIsBoundedBeforeItAllocates) {
  if (const char* out = std::getenv("EODM_HOLLOW_WORLD_MAP")) {
    const std::vector<unsigned char> hollow = eodm::test::hollowWorldMap(1300);
    std::ofstream(out, std::ios::binary).write(reinterpret_cast<const char*>(hollow.data()), hollow.size());
  }
  std::vector<unsigned char> b = eodm::test::hollowWorldMap(2048);
  ASSERT_LT(b.size(), 8192u);
  eodmc::AlignedBytes copy(b.size());
  std::memcpy(copy.data(), b.data(), b.size());
  EXPECT_NO_THROW(eodm::Map::view(copy.data(), copy.size(), eodm::OpenOptions{eodm::Verify::Full, "hollow"}));
  eodmc::RebuildOptions options;
  options.threads = 1;
  options.maxMemory = uint64_t{1} << 30;
  try {
    eodmc::rebuildAndCompare(copy.data(), copy.size(), "hollow", options);
    ADD_FAILURE() << "rebuilt";
  } catch (const eodmc::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("hollow: eodmc verify's rebuild would need about"), std::string::npos) << e.what();
  }
  // Without --max-memory, verify caps the rebuild by the map's size (map_rebuild.hpp): 256 MiB for
  // these few KiB, far below what the header claims.
  auto atMostTheMachines = [](uint64_t cap) {
    const uint64_t machine = eodmc::defaultMemoryBudget();
    return machine == 0 ? cap : std::min(cap, machine);
  };
  options.maxMemory = eodmc::defaultRebuildMemory(copy.size());
  options.maxMemoryText = eodmc::defaultRebuildMemoryText(copy.size());
  EXPECT_EQ(options.maxMemory, atMostTheMachines(uint64_t{256} << 20));
  try {
    eodmc::rebuildAndCompare(copy.data(), copy.size(), "hollow", options);
    ADD_FAILURE() << "rebuilt";
  } catch (const eodmc::InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("hollow: eodmc verify's rebuild would need about"), std::string::npos) << m;
    EXPECT_NE(m.find("the default cap for a map of " + std::to_string(copy.size()) + " bytes"), std::string::npos) << m;
    EXPECT_NE(m.find("raise --max-memory"), std::string::npos) << m;
  }
  EXPECT_EQ(eodmc::defaultRebuildMemory(uint64_t{10} << 20), atMostTheMachines(uint64_t{960} << 20))
      << "96 bytes per byte of a map past 2.8 MB";
  // Larger still: past the 64 x 2^20 black leaves one mixed node can hold, whatever the memory.
  b = eodm::test::hollowWorldMap(8192);
  std::memcpy(copy.data(), b.data(), b.size());
  options.maxMemory = 0;
  try {
    eodmc::rebuildAndCompare(copy.data(), copy.size(), "hollow", options);
    ADD_FAILURE() << "rebuilt";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("more octree nodes (over 67108864)"), std::string::npos) << e.what();
  }
}

// The lists of `m` without their Euclidean parts, as a file before 2.3 lays them out: the
// section shorter, its tail zero, the nodes' and bricks' offsets moved.
Bytes withoutEuclideanParts(Bytes m) {
  const uint32_t* l = m.section<uint32_t>(Id::Lists);
  const uint64_t words = m.records(Id::Lists);
  std::vector<uint32_t> kept;
  std::map<uint64_t, uint32_t> moved;
  for (uint64_t at = 0; at < words;) {
    moved[at] = static_cast<uint32_t>(kept.size());
    kept.insert(kept.end(), l + at, l + at + 1 + l[at]);
    at += fmt::listWords(l, words, at, true);
  }
  uint32_t* w = m.section<uint32_t>(Id::Lists);
  std::fill(w, w + words, 0u);
  std::copy(kept.begin(), kept.end(), w);
  m.header().sections[static_cast<uint32_t>(Id::Lists) - 1].size = 4 * kept.size();
  fmt::NodeRecord* n = m.section<fmt::NodeRecord>(Id::Nodes);
  for (uint64_t i = 0; i < m.records(Id::Nodes); ++i)
    if (n[i].kind() == fmt::NodeKind::List)
      n[i] = fmt::NodeRecord::make(fmt::NodeKind::List, moved.at(n[i].item()), n[i].centre, n[i].lower);
  fmt::Brick* bricks = m.section<fmt::Brick>(Id::Bricks);
  for (uint64_t i = 0; i < m.records(Id::Bricks); ++i) bricks[i].list = moved.at(bricks[i].list);
  return m;
}

// The file as an older minor version wrote it: its sections after the first `sections` gone,
// their bytes zero, its lists without Euclidean parts.
Bytes asMinorVersion(Bytes m, uint16_t minor, uint32_t sections) {
  m = withoutEuclideanParts(m);
  m.section<fmt::BuildRecord>(Id::Build)->maxEuclideanListLength = 0;
  fmt::Header& h = m.header();
  for (uint32_t i = sections; i < h.sectionCount; ++i) {
    std::fill(m.b.begin() + h.sections[i].offset, m.b.begin() + h.sections[i].offset + h.sections[i].size, 0);
    h.sections[i] = {};
  }
  h.sectionCount = sections;
  h.versionMinor = minor;
  m.fixChecksums();
  return m;
}

// A 2.1 file (no TopLower section) opens, verifies and answers as its 2.2 rebuild does, but
// cannot be compared with that rebuild byte for byte.
TEST_F(LyingMap, AFormat21FileAnswersAsBefore) {
  const Bytes b = asMinorVersion(*good_, 1, static_cast<uint32_t>(Id::Build));
  EXPECT_EQ(fullError(b), "");
  const eodm::Map now = eodm::Map::view(good_->b.data(), good_->b.size());
  const eodm::Map old = eodm::Map::view(b.b.data(), b.b.size());
  double lo[3], hi[3];
  now.extent(lo, hi);
  std::mt19937 rng(7);
  for (int i = 0; i < 2000; ++i) {
    double p[3] = {0, 0, 0};
    for (int a = 0; a < now.dimension(); ++a) p[a] = std::uniform_real_distribution<double>(lo[a], hi[a])(rng);
    const double r = std::uniform_real_distribution<double>(0, 6)(rng) * now.voxelSize();
    ASSERT_EQ(now.check(p, r), old.check(p, r)) << i;
  }
  try {
    rebuildDifference(b);
    ADD_FAILURE() << "a 2.1 file was compared with a 2.2 rebuild";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("format 2.1 cannot be compared"), std::string::npos) << e.what();
  }
}

// A 2.2 file, whose lists have no Euclidean parts, gives the same Euclidean answers from the
// box tree as a 2.3 file gives from its lists.
TEST_F(LyingMap, AFormat22FileAnswersEuclideanQueriesFromTheTree) {
  const Bytes b = asMinorVersion(*good_, 2, fmt::kSectionCount);
  EXPECT_EQ(fullError(b), "");
  const eodm::Map now = eodm::Map::view(good_->b.data(), good_->b.size());
  const eodm::Map old = eodm::Map::view(b.b.data(), b.b.size());
  double lo[3], hi[3];
  now.extent(lo, hi);
  std::mt19937 rng(8);
  for (int i = 0; i < 5000; ++i) {
    double p[3] = {0, 0, 0};
    for (int a = 0; a < now.dimension(); ++a) p[a] = std::uniform_real_distribution<double>(lo[a], hi[a])(rng);
    const double d = now.distance(p, eodm::Metric::Euclidean);
    ASSERT_NEAR(d, old.distance(p, eodm::Metric::Euclidean), 1e-12 * std::max(1.0, d)) << i;
    const double r = std::uniform_real_distribution<double>(0, 6)(rng) * now.voxelSize();
    ASSERT_EQ(now.check(p, r, eodm::Metric::Euclidean), old.check(p, r, eodm::Metric::Euclidean)) << i;
  }
}

// A 2.0 file (no Build section) opens and verifies, but cannot be compared with a rebuild.
TEST_F(LyingMap, AFormat20FileSaysItCannotBeRebuilt) {
  const Bytes b = asMinorVersion(*good_, 0, fmt::kRequiredSections);
  EXPECT_EQ(fullError(b), "");
  try {
    rebuildDifference(b);
    ADD_FAILURE() << "a 2.0 file was rebuilt";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("format 2.0 records no build options"), std::string::npos) << e.what();
  }
}

}  // namespace
