// A compiled map in memory, section by section, and its serialisation to the .eodm layout of
// format/include/eodm/format.hpp.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "eodm/format.hpp"
#include "eodmc/aligned_bytes.hpp"

namespace eodmc {

// Where a node lies (compile-time only: in the file a node's place is implied by the leaf index).
struct NodePlace {
  uint64_t code;   // Morton code of its base voxel
  uint8_t height;  // edge 2^height voxels
};

struct CompiledMap {
  int dimension = 0;
  int levels = 0;
  int topLevels = 0;
  int boundShift = 0;
  double origin[3] = {0, 0, 0};
  double voxelSize = 1.0;
  uint32_t sourceFlags = 0;
  double occupiedThreshold = 0;
  uint64_t leafCount = 0;   // leaves of the canonical octree
  uint64_t blackCount = 0;  // of them black
  uint32_t extentLo[3] = {0, 0, 0}, extentHi[3] = {0, 0, 0};  // Header::extentLo/Hi
  uint32_t topLo[3] = {0, 0, 0}, topDims[3] = {1, 1, 1};      // Header::topLo/topDims
  std::vector<eodm::format::NodeRecord> nodes;
  std::vector<NodePlace> places;  // one per node
  std::vector<eodm::format::TopCell> topCells;
  int topLowerLevels = 0;          // Header::topLowerLevels
  std::vector<uint8_t> topLower;  // the lower grid's bytes (format.hpp, TopLower)
  std::vector<uint32_t> indexBlocks;
  std::vector<eodm::format::Brick> bricks;
  std::vector<eodm::format::FaceEntry> faces;
  std::vector<uint32_t> lists;  // count, then box indices, per list
  std::vector<int32_t> boxes;   // lo[d], hi[d] per box
  std::vector<int32_t> boxTree; // lo[d], hi[d] per node of the box hierarchy
  std::vector<eodm::format::Cell1> cell1;
  std::vector<eodm::format::Inner1> inner1;
  std::vector<eodm::format::Cell2> cell2;
  std::vector<eodm::format::Inner2> inner2;
  eodm::format::BuildRecord build{};  // the options it was built with (buildRecordOf)

  uint64_t whiteCount() const { return leafCount - blackCount; }
};

// One section's bytes in memory, in the order of eodm::format::kSections.
struct SectionBytes {
  const eodm::format::SectionInfo* info;
  const void* data;
  uint64_t bytes;
};
std::vector<SectionBytes> sectionBytes(const CompiledMap& image);

AlignedBytes serialize(const CompiledMap& image);

// Writes through a temporary file in the same directory and renames it into place, so readers
// see the old file or the new one, never a partial file. An existing device or FIFO (say
// /dev/null) is written in place instead. Throws std::runtime_error.
void writeFileAtomically(const std::string& path, const unsigned char* data, size_t size);

// The same for a file of a directory eodmc keeps (an atlas's or a plan's, docs/atlas.md), whose
// files are regular files it names itself: never written in place. Whatever else stands at
// `path` (after its symbolic links), a FIFO or a device, is refused naming it, so that no writer
// of the directory blocks on it, and no rename replaces a device.
void writeRegularFileAtomically(const std::string& path, const unsigned char* data, size_t size);

}  // namespace eodmc
