// docs/format.md and format/include/eodm/format.hpp describe the same bytes: every row of the
// doc's struct tables ("| offset | size | type | field | meaning |") is checked against
// offsetof/sizeof of the header's structs.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "eodm/atlas_format.hpp"
#include "eodm/format.hpp"

namespace {

namespace fmt = eodm::format;

struct Field {
  size_t offset, size;
};

// The real layout, by the names the doc uses (Struct.field, or the bare field for Header).
std::map<std::string, Field> layout() {
#define EODM_FIELD(name, S, f) {name, {offsetof(S, f), sizeof(S::f)}}
  return {
      EODM_FIELD("magic", fmt::Header, magic), EODM_FIELD("versionMajor", fmt::Header, versionMajor),
      EODM_FIELD("versionMinor", fmt::Header, versionMinor), EODM_FIELD("dimension", fmt::Header, dimension),
      EODM_FIELD("levels", fmt::Header, levels), EODM_FIELD("topLevels", fmt::Header, topLevels),
      EODM_FIELD("boundShift", fmt::Header, boundShift), EODM_FIELD("headerSize", fmt::Header, headerSize),
      EODM_FIELD("sectionCount", fmt::Header, sectionCount), EODM_FIELD("fileSize", fmt::Header, fileSize),
      EODM_FIELD("origin", fmt::Header, origin), EODM_FIELD("voxelSize", fmt::Header, voxelSize),
      EODM_FIELD("leafCount", fmt::Header, leafCount), EODM_FIELD("whiteCount", fmt::Header, whiteCount),
      EODM_FIELD("blackCount", fmt::Header, blackCount), EODM_FIELD("nodeCount", fmt::Header, nodeCount),
      EODM_FIELD("faceCount", fmt::Header, faceCount), EODM_FIELD("boxCount", fmt::Header, boxCount),
      EODM_FIELD("brickCount", fmt::Header, brickCount), EODM_FIELD("headerCrc", fmt::Header, headerCrc),
      EODM_FIELD("sourceFlags", fmt::Header, sourceFlags), EODM_FIELD("topLowerLevels", fmt::Header, topLowerLevels),
      EODM_FIELD("reserved1", fmt::Header, reserved1),
      EODM_FIELD("occupiedThreshold", fmt::Header, occupiedThreshold), EODM_FIELD("sections", fmt::Header, sections),
      EODM_FIELD("extentLo", fmt::Header, extentLo), EODM_FIELD("extentHi", fmt::Header, extentHi),
      EODM_FIELD("topLo", fmt::Header, topLo), EODM_FIELD("topDims", fmt::Header, topDims),
      EODM_FIELD("id", fmt::SectionEntry, id), EODM_FIELD("crc32c", fmt::SectionEntry, crc32c),
      EODM_FIELD("offset", fmt::SectionEntry, offset), EODM_FIELD("size", fmt::SectionEntry, size),
      EODM_FIELD("NodeRecord.word", fmt::NodeRecord, word), EODM_FIELD("NodeRecord.centre", fmt::NodeRecord, centre),
      EODM_FIELD("NodeRecord.lower", fmt::NodeRecord, lower),
      EODM_FIELD("TopCell.index", fmt::TopCell, index), EODM_FIELD("TopCell.lower", fmt::TopCell, lower),
      EODM_FIELD("TopCell.flags", fmt::TopCell, flags), EODM_FIELD("TopCell.nodeHeight", fmt::TopCell, nodeHeight),
      EODM_FIELD("Brick.black", fmt::Brick, black), EODM_FIELD("Brick.list", fmt::Brick, list),
      EODM_FIELD("Brick.reserved", fmt::Brick, reserved),
      EODM_FIELD("FaceEntry.ref", fmt::FaceEntry, ref), EODM_FIELD("FaceEntry.bits", fmt::FaceEntry, bits),
      EODM_FIELD("Cell1.eta", fmt::Cell1, eta), EODM_FIELD("Cell1.end", fmt::Cell1, end),
      EODM_FIELD("Cell2.eta", fmt::Cell2, eta), EODM_FIELD("Cell2.edge", fmt::Cell2, edge),
      EODM_FIELD("Inner1.child", fmt::Inner1, child), EODM_FIELD("Inner2.child", fmt::Inner2, child),
      EODM_FIELD("BuildRecord.maxListLength", fmt::BuildRecord, maxListLength),
      EODM_FIELD("BuildRecord.maxSplitLevels", fmt::BuildRecord, maxSplitLevels),
      EODM_FIELD("BuildRecord.maxLongListLength", fmt::BuildRecord, maxLongListLength),
      EODM_FIELD("BuildRecord.maxBrickListLength", fmt::BuildRecord, maxBrickListLength),
      EODM_FIELD("BuildRecord.maxMixedLevels", fmt::BuildRecord, maxMixedLevels),
      EODM_FIELD("BuildRecord.maxMixedBricks", fmt::BuildRecord, maxMixedBricks),
      EODM_FIELD("BuildRecord.maxEuclideanListLength", fmt::BuildRecord, maxEuclideanListLength),
      EODM_FIELD("BuildRecord.reserved", fmt::BuildRecord, reserved),
      // The atlas manifest (atlas_format.hpp).
      EODM_FIELD("AtlasHeader.magic", fmt::AtlasHeader, magic),
      EODM_FIELD("AtlasHeader.versionMajor", fmt::AtlasHeader, versionMajor),
      EODM_FIELD("AtlasHeader.versionMinor", fmt::AtlasHeader, versionMinor),
      EODM_FIELD("AtlasHeader.dimension", fmt::AtlasHeader, dimension),
      EODM_FIELD("AtlasHeader.levels", fmt::AtlasHeader, levels),
      EODM_FIELD("AtlasHeader.tileLevels", fmt::AtlasHeader, tileLevels),
      EODM_FIELD("AtlasHeader.reserved0", fmt::AtlasHeader, reserved0),
      EODM_FIELD("AtlasHeader.headerSize", fmt::AtlasHeader, headerSize),
      EODM_FIELD("AtlasHeader.recordSize", fmt::AtlasHeader, recordSize),
      EODM_FIELD("AtlasHeader.fileSize", fmt::AtlasHeader, fileSize),
      EODM_FIELD("AtlasHeader.origin", fmt::AtlasHeader, origin),
      EODM_FIELD("AtlasHeader.voxelSize", fmt::AtlasHeader, voxelSize),
      EODM_FIELD("AtlasHeader.extentLo", fmt::AtlasHeader, extentLo),
      EODM_FIELD("AtlasHeader.extentHi", fmt::AtlasHeader, extentHi),
      EODM_FIELD("AtlasHeader.tileLo", fmt::AtlasHeader, tileLo),
      EODM_FIELD("AtlasHeader.tileDims", fmt::AtlasHeader, tileDims),
      EODM_FIELD("AtlasHeader.halo", fmt::AtlasHeader, halo),
      EODM_FIELD("AtlasHeader.tileCount", fmt::AtlasHeader, tileCount),
      EODM_FIELD("AtlasHeader.generation", fmt::AtlasHeader, generation),
      EODM_FIELD("AtlasHeader.recordsCrc", fmt::AtlasHeader, recordsCrc),
      EODM_FIELD("AtlasHeader.headerCrc", fmt::AtlasHeader, headerCrc),
      EODM_FIELD("AtlasHeader.reserved", fmt::AtlasHeader, reserved),
      EODM_FIELD("TileRecord.index", fmt::TileRecord, index), EODM_FIELD("TileRecord.flags", fmt::TileRecord, flags),
      EODM_FIELD("TileRecord.hashLo", fmt::TileRecord, hashLo), EODM_FIELD("TileRecord.hashHi", fmt::TileRecord, hashHi),
      EODM_FIELD("TileRecord.byteSize", fmt::TileRecord, byteSize),
      EODM_FIELD("TileRecord.ownLo", fmt::TileRecord, ownLo), EODM_FIELD("TileRecord.ownHi", fmt::TileRecord, ownHi),
      EODM_FIELD("TileRecord.sourceLo", fmt::TileRecord, sourceLo),
      EODM_FIELD("TileRecord.sourceHi", fmt::TileRecord, sourceHi),
  };
#undef EODM_FIELD
}

std::vector<std::string> cells(const std::string& row) {
  std::vector<std::string> out;
  std::stringstream ss(row);
  std::string cell;
  std::getline(ss, cell, '|');  // before the first bar
  while (std::getline(ss, cell, '|')) {
    const size_t a = cell.find_first_not_of(' '), b = cell.find_last_not_of(' ');
    out.push_back(a == std::string::npos ? "" : cell.substr(a, b - a + 1));
  }
  return out;
}

TEST(FormatLayout, DocTablesMatchTheHeader) {
  std::ifstream doc(EODM_FORMAT_DOC);
  ASSERT_TRUE(doc) << "cannot read " << EODM_FORMAT_DOC;
  const auto real = layout();
  std::string line;
  int checked = 0;
  while (std::getline(doc, line)) {
    if (line.empty() || line[0] != '|') continue;
    const auto c = cells(line);
    if (c.size() < 5 || c[0].empty() || !std::isdigit(static_cast<unsigned char>(c[0][0])) ||
        !std::isdigit(static_cast<unsigned char>(c[1][0])))
      continue;  // header and rule rows, and the section table (its second column is a name)
    const std::string name = c[3];
    const auto it = real.find(name);
    ASSERT_NE(it, real.end()) << "docs/format.md names a field the header does not have: " << name;
    EXPECT_EQ(std::stoul(c[0]), it->second.offset) << name << " offset";
    EXPECT_EQ(std::stoul(c[1]), it->second.size) << name << " size";
    ++checked;
  }
  EXPECT_EQ(checked, static_cast<int>(real.size())) << "every field is documented once";
}

TEST(FormatLayout, SizesTheDocStates) {
  EXPECT_EQ(sizeof(fmt::Header), 512u);
  EXPECT_EQ(sizeof(fmt::NodeRecord), 8u);
  EXPECT_EQ(sizeof(fmt::TopCell), 8u);
  EXPECT_EQ(sizeof(fmt::Brick), 16u);
  EXPECT_EQ(sizeof(fmt::FaceEntry), 8u);
  EXPECT_EQ(sizeof(fmt::Cell1), 12u);
  EXPECT_EQ(sizeof(fmt::Cell2), 20u);
  EXPECT_EQ(sizeof(fmt::BuildRecord), 32u);
  EXPECT_EQ(fmt::kSectionCount, 14u);
  EXPECT_EQ(sizeof(fmt::AtlasHeader), 192u);
  EXPECT_EQ(sizeof(fmt::TileRecord), 80u);
}

// The section table of docs/format.md ("## Sections, in file order") lists kSections in order.
TEST(FormatLayout, DocSectionTableMatchesTheFormat) {
  std::ifstream doc(EODM_FORMAT_DOC);
  ASSERT_TRUE(doc) << "cannot read " << EODM_FORMAT_DOC;
  std::string line, heading;
  uint32_t next = 0;
  while (std::getline(doc, line)) {
    if (line.rfind("#", 0) == 0) heading = line;
    if (heading != "## Sections, in file order") continue;
    const auto c = cells(line);
    if (c.size() < 4 || c[0].empty() || !std::isdigit(static_cast<unsigned char>(c[0][0])) ||
        std::isdigit(static_cast<unsigned char>(c[1][0])))
      continue;  // only rows whose second column is a name
    ASSERT_LT(next, fmt::kSectionCount) << line;
    EXPECT_EQ(std::stoul(c[0]), static_cast<uint32_t>(fmt::kSections[next].id)) << line;
    EXPECT_EQ(c[1], fmt::kSections[next].name) << line;
    ++next;
  }
  EXPECT_EQ(next, fmt::kSectionCount) << "every section is in docs/format.md's table";
}

}  // namespace
