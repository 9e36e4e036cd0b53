// The .eodm file layout: the one definition shared by the compiler (writer) and the runtime
// (reader). docs/format.md describes the same bytes in prose; tests/format_layout_test.cpp checks
// that the two agree.
//
// A file is a fixed 320-byte header followed by 64-byte-aligned sections. Everything is
// little-endian and pointer-free: sections refer to each other only by indices.
//
// What the sections hold (see docs/format.md and ../shared/eodm-math.md):
//   LeafCodes   uint64 Morton code of every octree leaf's base voxel, sorted; leaf i covers the
//               codes [code[i], code[i+1]) so its size follows from its neighbour.
//   LeafRefs    uint32 per leaf: the index of its WhiteRecord, or kBlackLeaf.
//   TopTable    uint32 per top-level cell (2^(d*topLevels) + 1 entries): the leaf containing the
//               cell's first voxel; narrows the leaf search to a few entries.
//   White       one WhiteRecord per white leaf: the distance at its centre, a lower bound over it,
//               and per face a lower bound and a reference to the face's distance function.
//   Cell1/Inner1, Cell2/Inner2
//               distance functions over 1D and 2D regions (faces of white leaves and the edges
//               of face cells): a region tree whose leaves are cells of constant obstacle height
//               eta, each with references to the functions on its own faces one dimension down
//               (math note, Facts 1-3). Cell1 stores its two 0-dimensional end values inline.
//
// All distances are int32 in half-voxel units; kInfinity means "no obstacle within reach".
#pragma once

#include <cstddef>
#include <cstdint>

namespace eodm::format {

// "EODM" then CR LF SUB LF, as PNG does: catches text-mode transfers and truncated copies.
inline constexpr unsigned char kMagic[8] = {'E', 'O', 'D', 'M', '\r', '\n', 0x1a, '\n'};
inline constexpr uint16_t kVersionMajor = 1;  // readers refuse a major they do not know
inline constexpr uint16_t kVersionMinor = 0;  // compatible additions
inline constexpr uint32_t kHeaderSize = 320;
inline constexpr uint32_t kSectionAlignment = 64;
inline constexpr uint32_t kMaxLevels = 16;

inline constexpr int32_t kInfinity = INT32_MAX;
inline constexpr uint32_t kNoRef = 0xFFFFFFFFu;      // function identically +infinity
inline constexpr uint32_t kInnerBit = 0x80000000u;   // ref names an Inner node, else a Cell
inline constexpr uint32_t kBlackLeaf = 0xFFFFFFFFu;  // LeafRefs entry of a black leaf

enum class SectionId : uint32_t {
  LeafCodes = 1,
  LeafRefs = 2,
  TopTable = 3,
  White = 4,
  Cell1 = 5,
  Inner1 = 6,
  Cell2 = 7,
  Inner2 = 8,
};
inline constexpr uint32_t kSectionCount = 8;

struct SectionEntry {
  uint32_t id;        // SectionId
  uint32_t reserved;  // zero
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
  uint8_t topLevels;   // TopTable resolution: 2^(d*topLevels) cells
  uint8_t reserved0;
  uint32_t headerSize;    // kHeaderSize
  uint32_t sectionCount;  // kSectionCount
  uint64_t fileSize;      // bytes of the whole file
  double origin[3];       // world coordinates of voxel corner (0,0,0); unused axes 0
  double voxelSize;       // world units per voxel edge
  uint64_t leafCount;
  uint64_t whiteCount;
  uint64_t blackCount;
  uint32_t flags;       // reserved, zero
  uint32_t reserved1;
  SectionEntry sections[kSectionCount];
  unsigned char reserved2[kHeaderSize - 96 - kSectionCount * sizeof(SectionEntry)];
};
static_assert(sizeof(Header) == kHeaderSize);
static_assert(offsetof(Header, versionMajor) == 8);
static_assert(offsetof(Header, dimension) == 12);
static_assert(offsetof(Header, headerSize) == 16);
static_assert(offsetof(Header, fileSize) == 24);
static_assert(offsetof(Header, origin) == 32);
static_assert(offsetof(Header, voxelSize) == 56);
static_assert(offsetof(Header, leafCount) == 64);
static_assert(offsetof(Header, flags) == 88);
static_assert(offsetof(Header, sections) == 96);

// Per white leaf. D faces: face 2*a is the low face along axis a, 2*a+1 the high face.
template <int D>
struct WhiteRecord {
  int32_t centreDistance;  // exact distance at the leaf's centre (half voxels)
  int32_t lowerBound;      // no point of the leaf is closer to an obstacle (half voxels)
  int32_t faceMin[2 * D];  // lower bound of the face's function over the face (half voxels)
  uint32_t faceRef[2 * D]; // Cell/Inner ref of dimension D-1, or kNoRef
};
static_assert(sizeof(WhiteRecord<2>) == 40);
static_assert(sizeof(WhiteRecord<3>) == 56);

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
