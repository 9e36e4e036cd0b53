// The file round trip and the first line of defence of Map::open (hostile_file_test.cpp hardens
// it further): answers from the mapped file equal those of the in-memory build, and files that are not
// well-formed maps give a clean eodm::Error.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <random>
#include <string>

#include "eodm/crc32c.hpp"
#include "eodm/eodm.hpp"
#include "eodm/format.hpp"
#include "eodm_builder.hpp"
#include "compiled_map.hpp"
#include "fifo_guard.hpp"
#include "oracle.hpp"

namespace {

std::string tempPath(const std::string& name) {
  return ::testing::TempDir() + "eodm_" + std::to_string(::getpid()) + "_" + name;
}

void writeBytes(const std::string& path, const unsigned char* data, size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
}

TEST(MapFile, MappedAnswersEqualInMemory) {
  for (int d = 2; d <= 3; ++d) {
    std::mt19937 rng(40 + d);
    const eodmc::NodeList list = eodm::test::randomBoxes(d, 6, 12, 9, rng);
    const eodmc::LeafSet leaves = eodmc::buildOctree(list);
    const eodmc::AlignedBytes bytes = eodmc::serialize(eodmc::buildEodm(leaves, list));
    const std::string path = tempPath("roundtrip" + std::to_string(d) + ".eodm");
    eodmc::writeFileAtomically(path, bytes.data(), bytes.size());
    const eodm::Map memory = eodm::Map::view(bytes.data(), bytes.size());
    const eodm::Map mapped = eodm::Map::open(path);
    EXPECT_EQ(mapped.byteSize(), bytes.size());
    EXPECT_EQ(std::memcmp(mapped.data(), bytes.data(), bytes.size()), 0);
    for (const auto& p : eodm::test::queryPoints(leaves, 2000, rng)) {
      ASSERT_EQ(mapped.distance(p.data()), memory.distance(p.data()));
      for (double r : {0.0, 0.5, 1.0, 2.5})
        ASSERT_EQ(mapped.check(p.data(), r), memory.check(p.data(), r));
      const eodm::Hit a = mapped.closest(p.data()), b = memory.closest(p.data());
      ASSERT_EQ(a.morton, b.morton);
      ASSERT_EQ(a.depth, b.depth);
    }
    ::unlink(path.c_str());
  }
}

TEST(MapFile, WorldInVoxelsAndMetadata) {
  eodmc::NodeList list;
  list.dimension = 3;
  list.levels = 5;
  list.nodes.push_back({0, 5});
  const eodmc::AlignedBytes bytes = eodmc::serialize(eodmc::buildEodm(list));
  const eodm::Map map = eodm::Map::view(bytes.data(), bytes.size());
  EXPECT_EQ(map.dimension(), 3);
  EXPECT_EQ(map.levels(), 5);
  EXPECT_EQ(map.voxelSize(), 1.0);
  const double p[3] = {3, 4, 5};
  EXPECT_DOUBLE_EQ(map.distance(p), 2 + 3 + 4);
  const eodm::Hit h = map.closest(p);
  EXPECT_EQ(map.locationalCode(h.morton, h.depth), "00000");
}

// Opening must reject what is not a map, whatever it is, with a message naming the problem.
class BadFile : public ::testing::Test {
 protected:
  void SetUp() override {
    std::mt19937 rng(9);
    const eodmc::NodeList list = eodm::test::randomBoxes(3, 5, 6, 7, rng);
    const eodmc::AlignedBytes bytes = eodmc::serialize(eodmc::buildEodm(list));
    good_.assign(bytes.data(), bytes.data() + bytes.size());
  }

  std::string openError(const std::vector<unsigned char>& bytes) {
    const std::string path = tempPath("bad.eodm");
    writeBytes(path, bytes.data(), bytes.size());
    std::string message;
    try {
      eodm::Map::open(path);
    } catch (const eodm::Error& e) {
      message = e.what();
    }
    ::unlink(path.c_str());
    return message;
  }

  std::vector<unsigned char> good_;
};

TEST_F(BadFile, GoodFileOpens) { EXPECT_EQ(openError(good_), ""); }

TEST_F(BadFile, EmptyAndTruncated) {
  EXPECT_NE(openError({}).find("shorter than"), std::string::npos);
  for (size_t cut : {size_t(10), size_t(eodm::format::kHeaderSize), good_.size() / 2, good_.size() - 1}) {
    std::vector<unsigned char> b(good_.begin(), good_.begin() + cut);
    EXPECT_NE(openError(b), "") << "cut at " << cut;
  }
}

TEST_F(BadFile, WrongMagicVersionDimension) {
  auto b = good_;
  b[0] = 'X';
  EXPECT_NE(openError(b).find("magic"), std::string::npos);
  b = good_;
  b[offsetof(eodm::format::Header, versionMajor)] = 99;
  EXPECT_NE(openError(b).find("version"), std::string::npos);
  b = good_;
  b[offsetof(eodm::format::Header, dimension)] = 4;
  EXPECT_NE(openError(b).find("dimension"), std::string::npos);
  b = good_;
  b[offsetof(eodm::format::Header, levels)] = 17;
  EXPECT_NE(openError(b).find("levels"), std::string::npos);
}

TEST_F(BadFile, SectionOutsideTheFile) {
  auto b = good_;
  eodm::format::Header h;
  std::memcpy(&h, b.data(), sizeof h);
  h.sections[3].size = uint64_t{1} << 62;
  std::memcpy(b.data(), &h, sizeof h);
  EXPECT_NE(openError(b).find("past the end"), std::string::npos);
}

TEST_F(BadFile, Directory) {
  std::string message;
  try {
    eodm::Map::open(::testing::TempDir());
  } catch (const eodm::Error& e) {
    message = e.what();
  }
  EXPECT_NE(message.find(": is a directory, not a file"), std::string::npos) << message;
}

// A FIFO is refused before it is opened: a blocking open would wait for a writer for ever.
TEST_F(BadFile, FifoIsRefusedWithoutBlocking) {
  const std::string fifo = ::testing::TempDir() + "eodm_fifo_" + std::to_string(::getpid()) + ".eodm";
  ::unlink(fifo.c_str());
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string message = eodm::test::refusalOf(fifo, [&fifo] { eodm::Map::open(fifo); });
  ::unlink(fifo.c_str());
  EXPECT_NE(message.find(fifo + ": not a regular file (a FIFO)"), std::string::npos) << message;
}

}  // namespace

namespace {

TEST(Crc32c, StandardVectorsAndChaining) {
  EXPECT_EQ(eodm::crc32c::compute("123456789", 9), 0xE3069283u);
  EXPECT_EQ(eodm::crc32c::compute("", 0), 0u);
  const unsigned char zeros[32] = {};
  EXPECT_EQ(eodm::crc32c::compute(zeros, 32), 0x8A9136AAu);  // RFC 3720 B.4
  const std::string text = "the quick brown fox jumps over the lazy dog, twice over";
  for (size_t cut = 0; cut <= text.size(); ++cut)
    ASSERT_EQ(eodm::crc32c::extend(eodm::crc32c::compute(text.data(), cut), text.data() + cut, text.size() - cut),
              eodm::crc32c::compute(text.data(), text.size()));
}

}  // namespace
