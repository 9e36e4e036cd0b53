// The .eodm file layout: the one definition shared by the compiler (writer) and the runtime
// (reader). docs/format.md describes the same bytes in prose; tests/format_layout_test.cpp checks
// that the two agree.
//
// A file is a fixed 384-byte header followed by 64-byte-aligned sections. Everything is
// little-endian and pointer-free: sections refer to each other only by indices. The header and
// every section carry a CRC-32C.
//
// What the sections hold (see docs/format.md and ../shared/eodm-math.md):
//   Leaves     one LeafEntry per octree leaf, sorted by Morton code, tiling the world: its base
//              code, height, colour, the bounds of Fact 4 and where its faces or list are.
//   TopCells   one TopCell per top-level cell (2^(d*topLevels) of them): the root of a radix
//              index over the leaves, and a lower bound of the distance over the cell, so that
//              most queries far from obstacles end after this one read.
//   IndexBlocks blocks of 2^d uint32 entries refining dense cells one level at a time. An index
//              entry is either kIndexBlock | block number, or (j << 28) | the index of the
//              cell's first leaf, the cell being tiled by 2^(d*j) equal leaves in Morton order
//              (j = 0: it lies inside one leaf). A lookup is table reads and arithmetic only.
//   Faces      the kept faces of the white leaves encoded by faces, a leaf's faces contiguous:
//              which face, a lower bound of its function and a reference to that function.
//              Faces that can never give the distance are not stored.
//   Lists      uint32 indices into Boxes: for the white leaves encoded by a candidate list (math
//              note, Fact 6), the obstacle boxes among which every point's nearest one lies.
//   Boxes      the obstacle boxes (disjoint, their union is the black set), int32 lo[d], hi[d].
//   Cell1/Inner1, Cell2/Inner2
//              distance functions over 1D and 2D regions (faces of white leaves and the edges of
//              face cells): a region tree whose leaves are cells of constant obstacle height
//              eta, each with references to the functions on its own faces one dimension down
//              (math note, Facts 1-3). Cell1 stores its two 0-dimensional end values inline.
//
// Distances in the function tables are int32 in half-voxel units; kInfinity means "no obstacle
// within reach". The per-leaf bounds are uint16 in units of 2^boundShift half voxels.
#pragma once

#include <cstddef>
#include <cstdint>

namespace eodm::format {

// "EODM" then CR LF SUB LF, as PNG does: catches text-mode transfers and truncated copies.
inline constexpr unsigned char kMagic[8] = {'E', 'O', 'D', 'M', '\r', '\n', 0x1a, '\n'};
inline constexpr uint16_t kVersionMajor = 1;  // readers refuse a major they do not know
inline constexpr uint16_t kVersionMinor = 0;  // compatible additions
inline constexpr uint32_t kHeaderSize = 384;
inline constexpr uint32_t kSectionAlignment = 64;
inline constexpr uint32_t kMaxLevels = 16;

inline constexpr int32_t kInfinity = INT32_MAX;
inline constexpr uint32_t kNoRef = 0xFFFFFFFFu;      // function identically +infinity
inline constexpr uint32_t kInnerBit = 0x80000000u;   // ref names an Inner node, else a Cell
inline constexpr uint32_t kIndexBlock = 0x80000000u; // index entry names a block
inline constexpr int kIndexSplitShift = 28;           // bits 28-30: j
inline constexpr uint32_t kIndexLeafMask = (1u << 28) - 1;
inline constexpr uint64_t kMaxLeaves = uint64_t{1} << 28;

enum class SectionId : uint32_t {
  Leaves = 1,
  TopCells = 2,
  IndexBlocks = 3,
  Faces = 4,
  Lists = 5,
  Boxes = 6,
  Cell1 = 7,
  Inner1 = 8,
  Cell2 = 9,
  Inner2 = 10,
};
inline constexpr uint32_t kSectionCount = 10;

struct SectionEntry {
  uint32_t id;        // SectionId
  uint32_t crc32c;    // CRC-32C of the section's bytes (crc32c.hpp)
  uint64_t offset;    // from the start of the file, multiple of kSectionAlignment
  uint64_t size;      // bytes
};
static_assert(sizeof(SectionEntry) == 24);

struct Header {
  unsigned char magic[8];
  uint16_t versionMajor;
  uint16_t versionMinor;
  uint8_t dimension;   // 2 or 3
  uint8_t levels;      // n: the world is [0, 2^n]^d voxels
  uint8_t topLevels;   // TopCells resolution: 2^(d*topLevels) cells
  uint8_t boundShift;  // LeafEntry bounds are in units of 2^boundShift half voxels
  uint32_t headerSize;    // kHeaderSize
  uint32_t sectionCount;  // kSectionCount
  uint64_t fileSize;      // bytes of the whole file
  double origin[3];       // world coordinates of voxel corner (0,0,0); unused axes 0
  double voxelSize;       // world units per voxel edge
  uint64_t leafCount;
  uint64_t whiteCount;
  uint64_t blackCount;
  uint32_t faceCount;  // FaceEntry records
  uint32_t boxCount;   // Boxes records
  SectionEntry sections[kSectionCount];
  uint32_t headerCrc;  // CRC-32C of the 384 header bytes with this field set to zero
  uint32_t sourceFlags;        // how the source map was read: kSourceUnknownOccupied, ...
  double occupiedThreshold;    // the occupancy probability above which a cell was black; 0: n/a
  unsigned char reserved2[kHeaderSize - 112 - kSectionCount * sizeof(SectionEntry)];
};
static_assert(sizeof(Header) == kHeaderSize);
static_assert(offsetof(Header, versionMajor) == 8);
static_assert(offsetof(Header, dimension) == 12);
static_assert(offsetof(Header, headerSize) == 16);
static_assert(offsetof(Header, fileSize) == 24);
static_assert(offsetof(Header, origin) == 32);
static_assert(offsetof(Header, voxelSize) == 56);
static_assert(offsetof(Header, leafCount) == 64);
static_assert(offsetof(Header, faceCount) == 88);
static_assert(offsetof(Header, sections) == 96);
static_assert(offsetof(Header, headerCrc) == 336);
static_assert(offsetof(Header, occupiedThreshold) == 344);

// A top-level cell: where its leaves are, and how far obstacles are at least.
struct TopCell {
  uint32_t index;  // index entry (see IndexBlocks)
  uint16_t lower;  // floor(minimum distance over the cell), units of 2^boundShift half voxels
  uint16_t flags;  // kCellBlack: the cell lies inside one black leaf
};
static_assert(sizeof(TopCell) == 8);
inline constexpr uint16_t kCellBlack = 1;

// Header::sourceFlags.
inline constexpr uint32_t kSourceUnknownOccupied = 1;  // unknown (unmapped) space was made black
inline constexpr uint32_t kSourceHasUnknown = 2;       // the source distinguishes unknown space

// One octree leaf.
struct LeafEntry {
  uint64_t key;    // bits 0-47: Morton code of the base voxel; 48-52: height (edge 2^height
                   // voxels); 53-61: item count; 62: the items are a candidate list (else
                   // faces); 63: black
  uint32_t first;  // index of the leaf's first FaceEntry or first Lists entry; for a list of
                   // one box (the common case near obstacles), that box's index
  // Fact 4 bounds, in units of 2^boundShift half voxels: centre = ceil(distance at the leaf's
  // centre), lower = floor(minimum distance over the leaf). kUnbounded: no obstacle at all.
  uint16_t centre;
  uint16_t lower;
};
static_assert(sizeof(LeafEntry) == 16);

inline constexpr uint64_t kCodeMask = (uint64_t{1} << 48) - 1;
inline constexpr int kHeightShift = 48;
inline constexpr int kCountShift = 53;
inline constexpr uint64_t kCountMask = 511;
inline constexpr uint64_t kListBit = uint64_t{1} << 62;
inline constexpr uint64_t kBlackBit = uint64_t{1} << 63;
inline constexpr uint16_t kUnbounded = 0xFFFF;

// A kept face of a white leaf. Face 2a is the low face along axis a, 2a+1 the high one.
struct FaceEntry {
  uint32_t ref;      // Cell/Inner ref of dimension D-1
  uint32_t minFace;  // (lower bound of the function in half voxels) << 3 | face
};
static_assert(sizeof(FaceEntry) == 8);
inline constexpr uint32_t kMaxFaceMin = (1u << 29) - 1;

// The smallest shift at which any finite distance of a d-dimensional 2^levels world (at most
// d * 2^levels voxels) fits below kUnbounded.
constexpr int boundShiftFor(int d, int levels) {
  int shift = 0;
  while (((uint64_t{2} * d) << levels) >> shift >= kUnbounded) ++shift;
  return shift;
}

// A 1D cell [lo, lo+s]: f(t) = min(eta, (t-lo) + end[0], (lo+s-t) + end[1]).
struct Cell1 {
  int32_t eta;
  int32_t end[2];
};
static_assert(sizeof(Cell1) == 12);

// A 2D cell: f(q) = min(eta, min over its 4 edges e of gap(q, e) + edge function(q projected)).
// edge 2*b is the low edge along axis b, 2*b+1 the high one; an edge function is a 1D ref.
struct Cell2 {
  int32_t eta;
  uint32_t edge[4];
};
static_assert(sizeof(Cell2) == 20);

// Region split into 2^K equal children, child index = sum over axes b of (upper half along b) << b.
struct Inner1 {
  uint32_t child[2];
};
struct Inner2 {
  uint32_t child[4];
};
static_assert(sizeof(Inner1) == 8);
static_assert(sizeof(Inner2) == 16);

constexpr uint64_t alignUp(uint64_t v) {
  return (v + kSectionAlignment - 1) / kSectionAlignment * kSectionAlignment;
}

}  // namespace eodm::format
