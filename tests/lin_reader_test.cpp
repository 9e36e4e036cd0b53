// The .lin reader: the thesis' examples, every accepted spelling and every rejected file.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <sstream>
#include <string>

#include "eodm/eodm.hpp"
#include "eodm/morton.hpp"
#include "eodm_builder.hpp"
#include "lin_reader.hpp"
#include "compiled_map.hpp"
#include "lin_cases.hpp"
#include "eodmc/input_error.hpp"

namespace {

using eodmc::LevelConvention;
using eodmc::LinReader;
using eodmc::NodeList;

NodeList read(const std::string& text, LevelConvention convention = LevelConvention::Depth) {
  std::istringstream in(text);
  return LinReader(convention).read(in, "test.lin");
}

// The message of the InputError reading `text` throws ("" when it does not throw).
std::string errorOf(const std::string& text, LevelConvention convention = LevelConvention::Depth) {
  try {
    read(text, convention);
  } catch (const eodmc::InputError& e) {
    return e.what();
  }
  return "";
}

std::array<uint32_t, 3> baseOf(const NodeList& list, size_t i) {
  std::array<uint32_t, 3> base{0, 0, 0};
  if (list.dimension == 2) eodm::morton::decode<2>(list.nodes.at(i).morton, base.data());
  else eodm::morton::decode<3>(list.nodes.at(i).morton, base.data());
  return base;
}

using Base = std::array<uint32_t, 3>;

TEST(LinReader, ThesisExampleIsTheNodeAt5_12) {
  const NodeList list = read("4\n16 16 0\n2301 4\n");
  EXPECT_EQ(list.dimension, 2);
  EXPECT_EQ(list.levels, 4);
  ASSERT_EQ(list.nodes.size(), 1u);
  EXPECT_EQ(list.nodes[0].depth, 4);
  EXPECT_EQ(baseOf(list, 0), (Base{5, 12, 0}));
}

TEST(LinReader, ZeroZeroIsTheRoot) {
  const NodeList list = read("4\n16 16 0\n0 0\n");
  ASSERT_EQ(list.nodes.size(), 1u);
  EXPECT_EQ(list.nodes[0].depth, 0);
  EXPECT_EQ(list.nodes[0].morton, 0u);
}

TEST(LinReader, LeadingZerosAreDroppedOrPadded) {
  // 0123 and 123 are the same depth-4 code; digits x = 0,1,0,1 -> 5 and y = 0,0,1,1 -> 3.
  const NodeList list = read("4\n16 16 0\n0123 4\n123 4\n00000 4\n1 4\n1 1\n");
  ASSERT_EQ(list.nodes.size(), 5u);
  EXPECT_EQ(list.nodes[0].morton, list.nodes[1].morton);
  EXPECT_EQ(baseOf(list, 0), (Base{5, 3, 0}));
  EXPECT_EQ(baseOf(list, 2), (Base{0, 0, 0}));  // all zeros: the first depth-4 node
  EXPECT_EQ(list.nodes[2].depth, 4);
  EXPECT_EQ(baseOf(list, 3), (Base{1, 0, 0}));  // 1 at depth 4 is 0001
  EXPECT_EQ(baseOf(list, 4), (Base{8, 0, 0}));  // 1 at depth 1: the x-upper half
}

TEST(LinReader, ThreeDimensionalDigitsAre4zPlus2yPlusX) {
  const NodeList list = read("3\n8 8 8\n7 1\n4 1\n12 2\n");
  EXPECT_EQ(list.dimension, 3);
  ASSERT_EQ(list.nodes.size(), 3u);
  EXPECT_EQ(baseOf(list, 0), (Base{4, 4, 4}));
  EXPECT_EQ(baseOf(list, 1), (Base{0, 0, 4}));
  EXPECT_EQ(baseOf(list, 2), (Base{4, 2, 0}));  // digit 1 (x) at depth 1, digit 2 (y) at depth 2
}

TEST(LinReader, DeepestCodesOfSixteenLevels) {
  const NodeList list = read("16\n65536 65536 65536\n7777777777777777 16\n");
  EXPECT_EQ(baseOf(list, 0), (Base{65535, 65535, 65535}));
}

TEST(LinReader, LevelsLineWithOrWithoutKeyword) {
  EXPECT_EQ(read("levels 5\n32 32 0\n").levels, 5);
  EXPECT_EQ(read("5\n32 32 0\n").levels, 5);
  EXPECT_TRUE(read("5\n32 32 32\n").nodes.empty());
}

TEST(LinReader, CommentsBlankLinesTabsAndCrlf) {
  const NodeList list = read("# a comment\n\n  levels\t4   # four\r\n\n16 16 0 # 2D\r\n# node:\n\t2301\t4\r\n\n");
  EXPECT_EQ(list.levels, 4);
  ASSERT_EQ(list.nodes.size(), 1u);
  EXPECT_EQ(baseOf(list, 0), (Base{5, 12, 0}));
}

TEST(LinReader, HeightConventionCountsFromTheLeaves) {
  const NodeList list = read("4\n16 16 0\n2301 0\n0 4\n3 3\n", LevelConvention::Height);
  ASSERT_EQ(list.nodes.size(), 3u);
  EXPECT_EQ(list.nodes[0].depth, 4);
  EXPECT_EQ(baseOf(list, 0), (Base{5, 12, 0}));
  EXPECT_EQ(list.nodes[1].depth, 0);
  EXPECT_EQ(list.nodes[2].depth, 1);
  EXPECT_EQ(baseOf(list, 2), (Base{8, 8, 0}));
}

TEST(LinReader, HeightConventionRejectsHeightsOutsideTheTree) {
  EXPECT_NE(errorOf("4\n16 16 0\n0 5\n", LevelConvention::Height).find("test.lin:3: height 5 is outside 0..4"),
            std::string::npos);
  // Height 0 is depth 4: four digits at most.
  EXPECT_NE(errorOf("4\n16 16 0\n12301 0\n", LevelConvention::Height).find("more than depth 4"), std::string::npos);
}

// The eodm-world comment places the voxels in a world; other readers see a comment.
TEST(LinReader, WorldLineSetsOriginAndVoxelSize) {
  const NodeList plain = read("4\n16 16 0\n2301 4\n");
  EXPECT_EQ(plain.voxelSize, 1.0);
  EXPECT_EQ(plain.origin[0], 0.0);
  const NodeList placed = read("# eodm-world: origin -3.76 2.5 voxel-size 0.05\n4\n16 16 0\n2301 4\n");
  EXPECT_EQ(placed.voxelSize, 0.05);
  EXPECT_EQ(placed.origin[0], -3.76);
  EXPECT_EQ(placed.origin[1], 2.5);
  EXPECT_EQ(placed.nodes.size(), 1u);
  const NodeList three = read("3\n8 8 8\n  # eodm-world: origin 1 2 3 voxel-size 2\n");  // no nodes: still placed
  EXPECT_EQ(three.origin[2], 3.0);
  EXPECT_EQ(three.voxelSize, 2.0);
  // Another comment that mentions the world is only a comment.
  EXPECT_EQ(read("# world: origin 5 5, voxel size 3\n4\n16 16 0\n").voxelSize, 1.0);
}

TEST(LinReader, MalformedWorldLinesNameTheLine) {
  const struct {
    const char* text;
    const char* error;
  } cases[] = {
      {"# eodm-world: origin 1 voxel-size 1\n4\n16 16 0\n", "test.lin:1: expected 'eodm-world: origin X Y [Z] voxel-size S'"},
      {"# eodm-world: origin 1 2 size 1\n4\n16 16 0\n", "test.lin:1: expected"},
      {"4\n# eodm-world: origin 1 0x2 voxel-size 1\n16 16 0\n", "test.lin:2: eodm-world: origin '0x2' is not a decimal"},
      {"# eodm-world: origin 1 2 voxel-size nan\n4\n16 16 0\n", "test.lin:1: eodm-world: voxel-size 'nan'"},
      {"# eodm-world: origin 1 2 3 voxel-size 1\n4\n16 16 0\n0 1\n", "test.lin:1: eodm-world: origin has 3 coordinates for a 2D map"},
      {"# eodm-world: origin 1 2 voxel-size 0\n4\n16 16 0\n", "test.lin:1: eodm-world: the resolution"},
      {"# eodm-world: origin 1e300 2 voxel-size 1\n4\n16 16 0\n", "test.lin:1: eodm-world: the origin must be finite"},
      {"4\n16 16 0\n0 1\n# eodm-world: origin 1 2 voxel-size 1\n", "test.lin:4: the eodm-world line must come before the first node"},
      {"# eodm-world: origin 1 2 voxel-size 1\n# eodm-world: origin 1 2 voxel-size 1\n4\n16 16 0\n",
       "test.lin:2: a second eodm-world line (the first is line 1)"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.text);
    EXPECT_NE(errorOf(c.text).find(c.error), std::string::npos) << errorOf(c.text);
  }
}

TEST(LinReader, MissingFileIsAnInputError) {
  try {
    LinReader().readFile("/nonexistent/dir/map.lin");
    FAIL() << "no error";
  } catch (const eodmc::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/map.lin: cannot open"), std::string::npos) << e.what();
  }
}

class BadLinFile : public ::testing::TestWithParam<eodm::test::BadLin> {};

TEST_P(BadLinFile, NamesFileLineAndReason) {
  const eodm::test::BadLin& c = GetParam();
  const std::string message = errorOf(c.text);
  ASSERT_FALSE(message.empty()) << c.name << " was accepted";
  const std::string where = "test.lin:" + std::to_string(c.line) + ": ";
  EXPECT_EQ(message.rfind(where, 0), 0u) << c.name << ": " << message;
  EXPECT_NE(message.find(c.reason), std::string::npos) << c.name << ": " << message;
}

INSTANTIATE_TEST_SUITE_P(AllCases, BadLinFile, ::testing::ValuesIn(eodm::test::badLinCases()),
                         [](const ::testing::TestParamInfo<eodm::test::BadLin>& info) { return info.param.name; });

}  // namespace

namespace {

TEST(LinReader, NumbersMayHaveLeadingZerosAndFormFeedsAreBlanks) {
  const NodeList list = read("levels 0004\n016 16\f0\n2301\v0000000004\n");
  EXPECT_EQ(list.levels, 4);
  ASSERT_EQ(list.nodes.size(), 1u);
  EXPECT_EQ(baseOf(list, 0), (Base{5, 12, 0}));
}

}  // namespace

namespace {

// Found by lin_fuzzer (its oracle, not the map, was wrong): a world of no obstacle whose extent
// is one voxel wide in a 16-voxel cube. Inside the extent the distance is +inf; outside it, even
// inside the cube, the map has no answer: NaN and Outside.
TEST(LinReader, AnEmptyWorldNarrowerThanItsCube) {
  const NodeList list = read(std::string("levels 4\n1 16 16\n# at\0\0\0\x1b\n", 26));
  ASSERT_TRUE(list.extent.has_value());
  EXPECT_EQ(list.extent->hi[0], 1u);
  EXPECT_TRUE(list.nodes.empty());
  const eodmc::AlignedBytes bytes = eodmc::serialize(eodmc::buildEodm(list));
  const eodm::Map map = eodm::Map::view(bytes.data(), bytes.size(), eodm::OpenOptions{eodm::Verify::Full});
  const double inside[3] = {0.5, 7, 7}, beyond[3] = {8.952622114780624, 7, 6.9849385161070225};
  EXPECT_TRUE(std::isinf(map.distance(inside)));
  EXPECT_TRUE(std::isnan(map.distance(beyond)));
  EXPECT_EQ(map.check(beyond, 1.0), eodm::Status::Outside);
}

}  // namespace
