// Damaged and hostile .eodm files: every malformed header is refused with its own
// error, Verify::Full catches any flipped bit, and whatever the section bytes are, a map that
// opened never makes a query crash or read outside the mapping (run under ASan to mean it).
// Also: many threads and many processes reading one map.
#include <gtest/gtest.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "eodm/eodm.hpp"
#include "eodm/crc32c.hpp"
#include "eodm/format.hpp"
#include "eodm_builder.hpp"
#include "compiled_map.hpp"
#include "oracle.hpp"

namespace {

namespace fmt = eodm::format;

// A small 3D map mixing every encoding (lists, faces, black leaves), as aligned bytes.
class Hostile : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::mt19937 rng(77);
    list_ = eodm::test::randomBoxes(3, 6, 14, 12, rng);
    eodmc::BuildOptions options;
    options.maxListLength = 2;  // keep some face leaves too
    options.maxLongListLength = 0;
    const eodmc::AlignedBytes bytes = eodmc::serialize(eodmc::buildEodm(list_, nullptr, options));
    good_ = new std::vector<unsigned char>(bytes.data(), bytes.data() + bytes.size());
  }
  static void TearDownTestSuite() { delete good_; }

  // Opens a copy of `bytes` in memory; "" when it opens, else the error message.
  static std::string openError(const std::vector<unsigned char>& bytes, eodm::Verify verify = eodm::Verify::Header) {
    eodmc::AlignedBytes copy(bytes.size());
    if (!bytes.empty()) std::memcpy(copy.data(), bytes.data(), bytes.size());
    try {
      eodm::Map::view(copy.data(), copy.size(), eodm::OpenOptions{verify});
    } catch (const eodm::Error& e) {
      return e.what();
    }
    return "";
  }

  static fmt::Header header(const std::vector<unsigned char>& b) {
    fmt::Header h;
    std::memcpy(&h, b.data(), sizeof h);
    return h;
  }

  // `good_` with the header replaced by h (checksum recomputed unless told otherwise), so that
  // the field checks, not the checksum, have to find the problem.
  static std::vector<unsigned char> withHeader(fmt::Header h, bool fixChecksum = true) {
    if (fixChecksum) {
      h.headerCrc = 0;
      h.headerCrc = eodm::crc32c::compute(&h, sizeof h);
    }
    std::vector<unsigned char> b = *good_;
    std::memcpy(b.data(), &h, sizeof h);
    return b;
  }

  static eodmc::NodeList list_;
  static std::vector<unsigned char>* good_;
};

eodmc::NodeList Hostile::list_;
std::vector<unsigned char>* Hostile::good_ = nullptr;

TEST_F(Hostile, TheGoodFileOpensFully) { EXPECT_EQ(openError(*good_, eodm::Verify::Full), ""); }

TEST_F(Hostile, TruncatedAtEverySectionBoundaryAndAtRandom) {
  const fmt::Header h = header(*good_);
  std::set<size_t> cuts = {0, 1, 8, fmt::kHeaderSize - 1, fmt::kHeaderSize};
  for (const fmt::SectionEntry& s : h.sections) {
    cuts.insert(s.offset);
    cuts.insert(s.offset + s.size / 2);
    if (s.offset + s.size > 0) cuts.insert(s.offset + s.size - 1);
  }
  std::mt19937 rng(1);
  for (int i = 0; i < 50; ++i) cuts.insert(rng() % good_->size());
  for (size_t cut : cuts) {
    if (cut >= good_->size()) continue;
    std::vector<unsigned char> b(good_->begin(), good_->begin() + cut);
    const std::string e = openError(b);
    EXPECT_NE(e, "") << "a file cut at " << cut << " opened";
  }
  // Appended bytes are refused too: the header states the size.
  std::vector<unsigned char> longer = *good_;
  longer.resize(longer.size() + 64);
  EXPECT_NE(openError(longer).find("appended"), std::string::npos);
}

TEST_F(Hostile, EverySingleBitFlipInTheHeaderIsRefused) {
  for (size_t byte = 0; byte < fmt::kHeaderSize; ++byte)
    for (int bit = 0; bit < 8; ++bit) {
      std::vector<unsigned char> b = *good_;
      b[byte] ^= static_cast<unsigned char>(1u << bit);
      EXPECT_NE(openError(b), "") << "flip of bit " << bit << " of header byte " << byte << " went unnoticed";
    }
}

TEST_F(Hostile, EachBadHeaderFieldHasItsOwnError) {
  const fmt::Header good = header(*good_);
  struct Case {
    const char* what;
    void (*mutate)(fmt::Header&);
    const char* expect;
  };
  const Case cases[] = {
      {"magic", [](fmt::Header& h) { h.magic[1] = 'X'; }, "bad magic"},
      {"byte-swapped magic", [](fmt::Header& h) { std::memcpy(h.magic, "MDOE\n\r\n\x1a", 8); }, "big-endian"},
      {"major version", [](fmt::Header& h) { h.versionMajor = 3; }, "is not supported (this reader knows 2.x)"},
      {"version 1", [](fmt::Header& h) { h.versionMajor = 1; }, "rebuild the map"},
      {"header size", [](fmt::Header& h) { h.headerSize = 384; }, "header size"},
      {"file size", [](fmt::Header& h) { h.fileSize += 64; }, "truncated or appended"},
      {"dimension", [](fmt::Header& h) { h.dimension = 4; }, "dimension 4"},
      {"levels 0", [](fmt::Header& h) { h.levels = 0; }, "levels 0"},
      {"levels 17", [](fmt::Header& h) { h.levels = 17; }, "levels 17"},
      {"top levels", [](fmt::Header& h) { h.topLevels = 9; }, "top table levels"},
      {"bound shift", [](fmt::Header& h) { h.boundShift = 40; }, "bound shift"},
      {"lower grid levels", [](fmt::Header& h) { h.topLowerLevels = 200; }, "lower grid levels"},
      {"section count", [](fmt::Header& h) { h.sectionCount = 3; }, "section count"},
      {"voxel size", [](fmt::Header& h) { h.voxelSize = -1; }, "voxel size"},
      {"voxel size NaN", [](fmt::Header& h) { h.voxelSize = std::nan(""); }, "voxel size"},
      {"origin", [](fmt::Header& h) { h.origin[1] = INFINITY; }, "origin"},
      // The readers' one rule for units (eodm/world_units.hpp), as eodmc build applies it.
      {"voxel size subnormal", [](fmt::Header& h) { h.voxelSize = 1e-320; }, "the resolution (voxel size) must be"},
      {"voxel size whose world is infinite", [](fmt::Header& h) { h.voxelSize = 1e304; }, "the resolution (voxel size)"},
      {"origin 1e300", [](fmt::Header& h) { h.origin[0] = 1e300; }, "within 2^40 voxels of 0"},
      {"origin 2^41 voxels away", [](fmt::Header& h) { h.origin[2] = -0x1p41 * h.voxelSize; }, "within 2^40 voxels"},
      {"leaf count 0", [](fmt::Header& h) { h.leafCount = 0; }, "leaf count"},
      {"leaf count huge", [](fmt::Header& h) { h.leafCount = ~uint64_t{0}; }, "leaf count"},
      {"white count", [](fmt::Header& h) { h.whiteCount += 1; }, "do not add up"},
      {"section id", [](fmt::Header& h) { h.sections[2].id = 9; }, "has id"},
      {"misaligned", [](fmt::Header& h) { h.sections[1].offset += 8; }, "aligned"},
      {"overlap", [](fmt::Header& h) { h.sections[6].offset = h.sections[5].offset; }, "overlaps"},
      {"into the header", [](fmt::Header& h) { h.sections[0].offset = 0; }, "overlaps the header"},
      {"huge offset", [](fmt::Header& h) { h.sections[4].offset = ~uint64_t{0} & ~uint64_t{63}; }, "past the end"},
      {"huge size", [](fmt::Header& h) { h.sections[4].size = ~uint64_t{0}; }, "past the end"},
      {"negative size", [](fmt::Header& h) { h.sections[6].size = uint64_t(-64); }, "past the end"},
      {"partial record", [](fmt::Header& h) { h.sections[0].size -= 4; }, "whole number of records"},
      {"record count", [](fmt::Header& h) { h.nodeCount -= 1; }, "expected"},
      {"node count", [](fmt::Header& h) { h.nodeCount = 0; }, "node count"},
      {"too many sections", [](fmt::Header& h) { h.sectionCount = fmt::kMaxSections + 1; }, "section count"},
  };
  for (const Case& c : cases) {
    fmt::Header h = good;
    c.mutate(h);
    const std::string e = openError(withHeader(h));
    EXPECT_NE(e.find(c.expect), std::string::npos) << c.what << ": got \"" << e << "\"";
    EXPECT_NE(e.find("byte "), std::string::npos) << c.what << ": no byte offset in \"" << e << "\"";
  }
  // A valid-looking change without a new checksum is caught by the checksum.
  fmt::Header h = good;
  h.origin[0] += 1.0;
  EXPECT_NE(openError(withHeader(h, false)).find("header checksum"), std::string::npos);
}

// The top table and the lower grid are bounded together, (topLevels + topLowerLevels) * d <=
// format::kMaxGridBits, which a header within each of their own bounds can pass: a map of
// kMaxGridBits / d + 1 levels whose lower grid claims every level the top table leaves is refused
// for its lower grid's levels, not for a section size they would make wrong later.
TEST_F(Hostile, ALowerGridPastTheReadersBoundIsRefused) {
  for (int d : {2, 3}) {
    const int levels = fmt::kMaxGridBits / d + 1;
    std::mt19937 rng(static_cast<unsigned>(5 + d));
    const eodmc::AlignedBytes bytes = eodmc::serialize(eodmc::buildEodm(eodm::test::randomBoxes(d, levels, 40, 16, rng)));
    std::vector<unsigned char> b(bytes.data(), bytes.data() + bytes.size());
    fmt::Header h = header(b);
    ASSERT_GE(h.topLevels, 1) << d << "D";
    h.topLowerLevels = static_cast<uint8_t>(levels - h.topLevels);  // within levels - topLevels
    ASSERT_LE(h.topLowerLevels * d, fmt::kMaxGridBits) << d << "D: the lower grid's levels alone are within the bound";
    h.headerCrc = 0;
    h.headerCrc = eodm::crc32c::compute(&h, sizeof h);
    std::memcpy(b.data(), &h, sizeof h);
    const std::string e = openError(b);
    EXPECT_NE(e.find("lower grid levels " + std::to_string(h.topLowerLevels)), std::string::npos) << d << "D: " << e;
  }
}

// Any flipped bit after the header: a section's by its checksum, the padding's by its zeros.
TEST_F(Hostile, FullVerificationCatchesAnyFlippedBit) {
  std::mt19937 rng(3);
  for (int i = 0; i < 1500; ++i) {
    std::vector<unsigned char> b = *good_;
    const size_t byte = fmt::kHeaderSize + rng() % (b.size() - fmt::kHeaderSize);
    b[byte] ^= static_cast<unsigned char>(1u << (rng() % 8));
    const fmt::Header h = header(b);
    bool inSection = false;  // padding between sections: no checksum covers it, it must be zero
    for (const fmt::SectionEntry& s : h.sections) inSection |= byte >= s.offset && byte < s.offset + s.size;
    const std::string e = openError(b, eodm::Verify::Full);
    EXPECT_NE(e.find(inSection ? "checksum" : "padding byte is not zero"), std::string::npos) << "byte " << byte << ": " << e;
  }
}

// A flipped byte in any section is caught by Verify::Full, which names that section.
TEST_F(Hostile, FullVerificationNamesTheSectionOfAFlippedByte) {
  const fmt::Header h = header(*good_);
  int flipped = 0;
  for (uint32_t i = 0; i < h.sectionCount; ++i) {
    const fmt::SectionEntry& s = h.sections[i];
    if (s.size == 0) continue;
    std::vector<unsigned char> b = *good_;
    b[s.offset + s.size / 2] ^= 0x04;
    const std::string e = openError(b, eodm::Verify::Full);
    EXPECT_NE(e.find(std::string("section ") + fmt::kSections[i].name + " "), std::string::npos) << e;
    ++flipped;
  }
  EXPECT_GE(flipped, 8) << "the test map should fill most sections";
}

// Damage that keeps every checksum right (a buggy writer, not a flipped bit) is still found by
// Verify::Full's index checks, each with its own message.
TEST_F(Hostile, FullVerificationFindsBadIndicesBehindGoodChecksums) {
  struct Case {
    fmt::SectionId section;
    size_t recordSize, field;  // which bytes of the first record to overwrite
    uint32_t value;
    const char* expect;
  };
  const Case cases[] = {
      {fmt::SectionId::Lists, 4, 4, 0x00FFFFFFu, "names a box past Boxes"},
      {fmt::SectionId::Lists, 4, 0, 0x00FFFFFFu, "list past the Lists section"},
      {fmt::SectionId::Nodes, 8, 0, 0xE0000000u, "unknown kind"},
      {fmt::SectionId::Bricks, 16, 8, 0x00FFFFFFu, "list past the Lists section"},
      {fmt::SectionId::TopCells, 8, 0, 0x0FFFFFFFu, "names a node past Nodes"},
      {fmt::SectionId::Inner2, 16, 0, 0x7FFFFFF0u, "Inner2 child does not exist"},
      {fmt::SectionId::Cell2, 20, 4, 0x7FFFFFF0u, "Cell2 edge function does not exist"},
  };
  for (const Case& c : cases) {
    std::vector<unsigned char> b = *good_;
    fmt::Header h = header(b);
    fmt::SectionEntry& s = h.sections[static_cast<uint32_t>(c.section) - 1];
    ASSERT_GE(s.size, c.recordSize) << "the test map has no record in this section: " << c.expect;
    std::memcpy(b.data() + s.offset + c.field, &c.value, 4);
    s.crc32c = eodm::crc32c::compute(b.data() + s.offset, s.size);
    h.headerCrc = 0;
    h.headerCrc = eodm::crc32c::compute(&h, sizeof h);
    std::memcpy(b.data(), &h, sizeof h);
    EXPECT_EQ(openError(b), "") << "the default open does not read the sections";
    EXPECT_NE(openError(b, eodm::Verify::Full).find(c.expect), std::string::npos)
        << "got \"" << openError(b, eodm::Verify::Full) << "\"";
  }
}

// A Euclidean part (format 2.3) naming the box just past the last one, boxCount itself, with
// every checksum right: Verify::Full refuses it as it refuses a list's own entry there.
TEST_F(Hostile, FullVerificationRefusesAEuclideanEntryAtTheBoxCount) {
  std::vector<unsigned char> b = *good_;
  fmt::Header h = header(b);
  fmt::SectionEntry& s = h.sections[static_cast<uint32_t>(fmt::SectionId::Lists) - 1];
  uint32_t* words = reinterpret_cast<uint32_t*>(b.data() + s.offset);
  const uint64_t count = s.size / 4;
  // The lists one after another from word 0: a count, its boxes, then the part's count (or
  // kNoEuclideanList) and its boxes. The first part that names a box is altered.
  uint64_t entry = 0;
  for (uint64_t w = 0; w < count && entry == 0;) {
    const uint64_t part = w + 1 + words[w];
    ASSERT_LT(part, count);
    const uint32_t n = words[part];
    if (n != fmt::kNoEuclideanList && n > 0) entry = part + 1;
    w = part + 1 + (n == fmt::kNoEuclideanList ? 0 : n);
  }
  ASSERT_GT(entry, 0u) << "the test map should hold a Euclidean part that names a box";
  words[entry] = h.boxCount;
  s.crc32c = eodm::crc32c::compute(b.data() + s.offset, s.size);
  h.headerCrc = 0;
  h.headerCrc = eodm::crc32c::compute(&h, sizeof h);
  std::memcpy(b.data(), &h, sizeof h);
  const std::string e = openError(b, eodm::Verify::Full);
  EXPECT_NE(e.find("Euclidean list entry names a box past Boxes"), std::string::npos) << "got \"" << e << "\"";
  words[entry] = h.boxCount - 1;  // the last box is a box: no such message
  s.crc32c = eodm::crc32c::compute(b.data() + s.offset, s.size);
  h.headerCrc = 0;
  h.headerCrc = eodm::crc32c::compute(&h, sizeof h);
  std::memcpy(b.data(), &h, sizeof h);
  EXPECT_EQ(openError(b, eodm::Verify::Full).find("past Boxes"), std::string::npos);
}

TEST_F(Hostile, DamagedSectionsNeverCrashAQuery) {
  std::mt19937 rng(4);
  const eodmc::LeafSet leaves = eodmc::buildOctree(list_);
  const auto points = eodm::test::queryPoints(leaves, 150, rng);
  // EODM_HOSTILE_ROUNDS raises the count for a longer hunt (say 20000 under ASan).
  const char* env = std::getenv("EODM_HOSTILE_ROUNDS");
  const int rounds = env ? std::atoi(env) : 300;
  for (int i = 0; i < rounds; ++i) {
    eodmc::AlignedBytes b(good_->size());
    std::memcpy(b.data(), good_->data(), good_->size());
    // Overwrite a run of section bytes with garbage, or set words to extreme values.
    const int edits = 1 + static_cast<int>(rng() % 8);
    for (int k = 0; k < edits; ++k) {
      const size_t at = fmt::kHeaderSize + rng() % (b.size() - fmt::kHeaderSize - 4);
      const uint32_t values[] = {0u, 0xFFFFFFFFu, 0x7FFFFFFFu, 0x80000000u, static_cast<uint32_t>(rng())};
      const uint32_t v = values[rng() % 5];
      std::memcpy(b.data() + at, &v, 4);
    }
    const eodm::Map map = eodm::Map::view(b.data(), b.size());  // the header is intact
    for (const auto& p : points) {
      (void)map.distance(p.data());
      (void)map.check(p.data(), 1.5);
      (void)map.closest(p.data());
      (void)map.distance(p.data(), eodm::Metric::Euclidean);
      (void)map.check(p.data(), 1.5, eodm::Metric::Euclidean);
      double g[3];
      (void)map.gradient(p.data(), eodm::Metric::Euclidean, g);
    }
  }
}

TEST_F(Hostile, EightThreadsAgreeWithOne) {
  eodmc::AlignedBytes bytes(good_->size());
  std::memcpy(bytes.data(), good_->data(), good_->size());
  const eodm::Map map = eodm::Map::view(bytes.data(), bytes.size());
  std::mt19937 rng(5);
  const auto points = eodm::test::queryPoints(eodmc::buildOctree(list_), 4000, rng);
  std::vector<double> expected;
  std::vector<eodm::Status> expectedCheck;
  for (const auto& p : points) {
    expected.push_back(map.distance(p.data()));
    expectedCheck.push_back(map.check(p.data(), 1.5));
  }
  std::vector<int> mismatches(8, 0);
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t)
    threads.emplace_back([&, t] {
      for (int round = 0; round < 5; ++round)
        for (size_t i = 0; i < points.size(); ++i) {
          const size_t j = (i * 7 + t * 131 + round) % points.size();
          if (map.distance(points[j].data()) != expected[j]) ++mismatches[t];
          if (map.check(points[j].data(), 1.5) != expectedCheck[j]) ++mismatches[t];
        }
    });
  for (auto& th : threads) th.join();
  for (int t = 0; t < 8; ++t) EXPECT_EQ(mismatches[t], 0) << "thread " << t;
}

// Pss / Rss of this process's mappings of `path`, from /proc/self/smaps.
std::pair<long, long> pssAndRss(const std::string& path) {
  std::ifstream smaps("/proc/self/smaps");
  std::string line;
  bool inMapping = false;
  long pss = 0, rss = 0;
  while (std::getline(smaps, line)) {
    if (!line.empty() && std::isxdigit(static_cast<unsigned char>(line[0])) && line.find('-') < 16) {
      inMapping = line.size() >= path.size() && line.compare(line.size() - path.size(), path.size(), path) == 0;
    } else if (inMapping && line.rfind("Pss:", 0) == 0) {
      pss += std::stol(line.substr(4));
    } else if (inMapping && line.rfind("Rss:", 0) == 0) {
      rss += std::stol(line.substr(4));
    }
  }
  return {pss, rss};
}

TEST_F(Hostile, FourProcessesShareTheMappedPages) {
  // A map large enough that its pages are worth counting.
  std::mt19937 rng(6);
  const eodmc::NodeList big = eodm::test::randomBoxes(3, 8, 300, 12, rng);
  const eodmc::AlignedBytes bytes = eodmc::serialize(eodmc::buildEodm(big));
  const std::string path = ::testing::TempDir() + "eodm_shared_" + std::to_string(::getpid()) + ".eodm";
  eodmc::writeFileAtomically(path, bytes.data(), bytes.size());
  const auto points = eodm::test::queryPoints(eodmc::buildOctree(big), 3000, rng);
  double expected = 0;
  {
    const eodm::Map map = eodm::Map::open(path);
    for (const auto& p : points) expected += map.distance(p.data());
  }

  // Each child maps the file, touches every page, answers the queries, waits until all four
  // have mapped it, then reports through its exit code whether it agreed and was sharing.
  int ready[2], go[2], leave[2];
  ASSERT_EQ(::pipe(ready), 0);
  ASSERT_EQ(::pipe(go), 0);
  ASSERT_EQ(::pipe(leave), 0);
  std::vector<pid_t> children;
  for (int c = 0; c < 4; ++c) {
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      const eodm::Map map = eodm::Map::open(path);
      volatile unsigned sum = 0;
      const unsigned char* data = static_cast<const unsigned char*>(map.data());
      for (size_t i = 0; i < map.byteSize(); i += 4096) sum += data[i];
      double total = 0;
      for (const auto& p : points) total += map.distance(p.data());
      char token = 'r';
      if (::write(ready[1], &token, 1) != 1) ::_exit(3);
      if (::read(go[0], &token, 1) != 1) ::_exit(4);  // all four hold the mapping now
      const auto [pss, rss] = pssAndRss(path);
      // Keep the mapping until every child has measured: an early exit would lower the others'
      // count of sharers.
      if (::write(ready[1], &token, 1) != 1) ::_exit(3);
      if (::read(leave[0], &token, 1) != 1) ::_exit(4);
      const bool agrees = total == expected;
      const bool shared = rss > 0 && pss * 2 < rss;  // four sharers: Pss ~ Rss / 4
      if (!shared) std::fprintf(stderr, "child: Pss %ld kB, Rss %ld kB for %s\n", pss, rss, path.c_str());
      ::_exit(agrees ? (shared ? 0 : 2) : 1);
    }
    children.push_back(pid);
  }
  // Only the children write `ready`: should one die, the reads below see end of file instead
  // of waiting for ever.
  ::close(ready[1]);
  for (int c = 0; c < 4; ++c) {
    char token;
    ASSERT_EQ(::read(ready[0], &token, 1), 1);
  }
  const char tokens[4] = {'g', 'g', 'g', 'g'};
  ASSERT_EQ(::write(go[1], tokens, 4), 4);  // measure
  for (int c = 0; c < 4; ++c) {
    char token;
    ASSERT_EQ(::read(ready[0], &token, 1), 1);
  }
  ASSERT_EQ(::write(leave[1], tokens, 4), 4);  // exit
  for (pid_t pid : children) {
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_NE(WEXITSTATUS(status), 1) << "a process disagreed with the parent's answers";
    EXPECT_NE(WEXITSTATUS(status), 2) << "a process's pages were not shared (Pss not well under Rss)";
    EXPECT_EQ(WEXITSTATUS(status), 0);
  }
  for (int fd : {ready[0], go[0], go[1], leave[0], leave[1]}) ::close(fd);
  ::unlink(path.c_str());
}

}  // namespace
