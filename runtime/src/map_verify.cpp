// Verify::Full: every section's checksum, then every stored index against its target table, in
// one pass over the file. Not needed for safety (the query path clamps every index it reads);
// it tells a damaged file from a good one, and where the damage is, before a planner relies on
// the answers.
#include <string>

#include "eodm/crc32c.hpp"
#include "eodm/eodm.hpp"
#include "eodm/format.hpp"
#include "open_failure.hpp"

namespace eodm {

namespace fmt = eodm::format;
using detail::fail;

namespace {

// Where a record of a section lies in the file, for messages.
struct Section {
  const fmt::SectionEntry& entry;
  uint64_t recordSize;
  uint64_t at(uint64_t i) const { return entry.offset + i * recordSize; }
};

bool validRef(uint32_t ref, uint64_t cells, uint64_t inners) {
  if (ref == fmt::kNoRef) return true;
  return (ref & fmt::kInnerBit) ? (ref & ~fmt::kInnerBit) < inners : ref < cells;
}

}  // namespace

void Map::verifyContents(const std::string& name) const {
  const fmt::Header& h = *static_cast<const fmt::Header*>(data_);
  const unsigned char* base = static_cast<const unsigned char*>(data_);
  for (uint32_t i = 0; i < fmt::kSectionCount; ++i) {
    const fmt::SectionEntry& s = h.sections[i];
    const uint32_t crc = crc32c::compute(base + s.offset, s.size);
    if (crc != s.crc32c)
      fail(name, s.offset,
           std::string("section ") + detail::sectionName(s.id) + " (" + std::to_string(s.size) +
               " bytes) checksum mismatch (stored " + detail::hex(s.crc32c) + ", computed " + detail::hex(crc) + ")");
  }
  auto section = [&](fmt::SectionId id, uint64_t recordSize) {
    return Section{h.sections[static_cast<uint32_t>(id) - 1], recordSize};
  };

  // Leaves tile the world in code order, each aligned to its size, with items inside their tables.
  const Section leaves = section(fmt::SectionId::Leaves, sizeof(fmt::LeafEntry));
  const fmt::LeafEntry* e = static_cast<const fmt::LeafEntry*>(leaves_);
  const uint64_t world = uint64_t{1} << (dimension_ * levels_);
  uint64_t expected = 0;
  for (uint64_t i = 0; i < leafCount_; ++i) {
    const uint64_t code = e[i].key & fmt::kCodeMask;
    const uint32_t height = (e[i].key >> fmt::kHeightShift) & 31;
    const uint64_t count = (e[i].key >> fmt::kCountShift) & fmt::kCountMask;
    const std::string where = "leaf " + std::to_string(i);
    if (code != expected) fail(name, leaves.at(i), where + " does not start where the previous leaf ends");
    if (height > static_cast<uint32_t>(levels_) || code % (uint64_t{1} << (dimension_ * height)) != 0)
      fail(name, leaves.at(i), where + " has a height that does not fit its position");
    expected = code + (uint64_t{1} << (dimension_ * height));
    if (e[i].key & fmt::kBlackBit) continue;
    if (e[i].key & fmt::kListBit) {
      if (count == 0) fail(name, leaves.at(i), where + " has an empty candidate list");
      if (count == 1) {
        if (e[i].first >= boxCount_) fail(name, leaves.at(i), where + " names a box past the Boxes section");
      } else {
        if (e[i].first > listCount_ || count > listCount_ - e[i].first)
          fail(name, leaves.at(i), where + " has a list past the Lists section");
        for (uint64_t k = 0; k < count; ++k)
          if (lists_[e[i].first + k] >= boxCount_)
            fail(name, section(fmt::SectionId::Lists, 4).at(e[i].first + k), "list entry names a box past Boxes");
      }
    } else if (count > uint64_t(2 * dimension_) || e[i].first > faceCount_ || count > faceCount_ - e[i].first) {
      fail(name, leaves.at(i), where + " has faces past the Faces section");
    }
  }
  if (expected != world) fail(name, leaves.at(leafCount_ - 1), "the leaves do not cover the world");

  // The leaf index names existing leaves and blocks.
  const uint64_t topCount = uint64_t{1} << (dimension_ * topLevels_);
  auto checkIndexEntry = [&](uint32_t entry, uint64_t at) {
    if (entry & fmt::kIndexBlock) {
      if ((entry & ~fmt::kIndexBlock) >= indexBlockCount_) fail(name, at, "index entry names a block past IndexBlocks");
    } else if ((entry & fmt::kIndexLeafMask) >= leafCount_) {
      fail(name, at, "index entry names a leaf past Leaves");
    }
  };
  const fmt::TopCell* top = static_cast<const fmt::TopCell*>(topCells_);
  for (uint64_t i = 0; i < topCount; ++i) checkIndexEntry(top[i].index, section(fmt::SectionId::TopCells, 8).at(i));
  for (uint64_t i = 0; i < (indexBlockCount_ << dimension_); ++i)
    checkIndexEntry(indexBlocks_[i], section(fmt::SectionId::IndexBlocks, 4).at(i));

  // Faces and function nodes refer to nodes of the right dimension.
  const uint64_t faceCells = dimension_ == 2 ? cell1Count_ : cell2Count_;
  const uint64_t faceInners = dimension_ == 2 ? inner1Count_ : inner2Count_;
  const fmt::FaceEntry* faces = static_cast<const fmt::FaceEntry*>(faces_);
  for (uint64_t i = 0; i < faceCount_; ++i)
    if ((faces[i].minFace & 7) >= uint32_t(2 * dimension_) || !validRef(faces[i].ref, faceCells, faceInners))
      fail(name, section(fmt::SectionId::Faces, 8).at(i), "face entry names a face or function that does not exist");
  // Every reference held by the records of one node table points into the tables it may name.
  auto checkRefs = [&](const auto* records, uint64_t count, fmt::SectionId id, uint64_t cells, uint64_t inners,
                       auto refsOf, const char* what) {
    for (uint64_t i = 0; i < count; ++i)
      for (uint32_t ref : refsOf(records[i]))
        if (!validRef(ref, cells, inners)) fail(name, section(id, sizeof records[i]).at(i), what);
  };
  checkRefs(static_cast<const fmt::Inner1*>(inner1_), inner1Count_, fmt::SectionId::Inner1, cell1Count_, inner1Count_,
            [](const fmt::Inner1& r) -> const auto& { return r.child; }, "Inner1 child does not exist");
  checkRefs(static_cast<const fmt::Inner2*>(inner2_), inner2Count_, fmt::SectionId::Inner2, cell2Count_, inner2Count_,
            [](const fmt::Inner2& r) -> const auto& { return r.child; }, "Inner2 child does not exist");
  checkRefs(static_cast<const fmt::Cell2*>(cell2_), cell2Count_, fmt::SectionId::Cell2, cell1Count_, inner1Count_,
            [](const fmt::Cell2& r) -> const auto& { return r.edge; }, "Cell2 edge function does not exist");
}

}  // namespace eodm
