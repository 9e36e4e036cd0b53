// The .eodm file layout, version 2: the one definition shared by the compiler (writer) and the
// runtime (reader). docs/format.md describes the same bytes in prose; tests/format_layout_test.cpp
// checks that the two agree. The mathematics behind every section is in docs/math.md.
//
// A file is a fixed 512-byte header followed by 64-byte-aligned sections. Everything is
// little-endian and pointer-free: sections refer to each other only by indices. The header and
// every section carry a CRC-32C. kSections below is the one list of the sections: the writer,
// the reader, `eodmc info` and `eodmc verify` all walk it.
//
// What the sections hold:
//   Nodes      one NodeRecord per stored node, in Morton order, tiling the top table's grid: the
//              octree's leaves of height >= brickLevels(d) that meet the grid, and bricks. A node's position and size are
//              implied by where the leaf index finds it; the record holds its kind, where its
//              data is, and the bounds of docs/math.md §4.
//   TopCells   one TopCell per cell of the top grid (the cells around the extent): the root of a radix
//              index over the nodes, and a lower bound of the distance over the cell, so that
//              most queries far from obstacles end after this one read.
//   IndexBlocks blocks of 2^d uint32 entries refining dense cells one level at a time. An index
//              entry is either kIndexBlock | block number, or (j << 28) | the index of the
//              cell's first node, the cell being tiled by 2^(d*j) equal nodes in Morton order.
//   Bricks     one Brick per brick: a cell of 64 voxels (4^3, or 8^2 in 2D) near obstacle
//              surfaces where the octree's leaves are smaller than the cell. It holds a black
//              bit per voxel and one candidate list for all its white voxels (§6): the per-voxel
//              leaf records that dominate a scan's octree are gone.
//   Faces      the kept faces of the white leaves encoded by faces, a leaf's faces contiguous,
//              the last one flagged: which face, a lower bound of its function and a reference
//              to that function. Faces that can never give the distance are not stored.
//   Lists      uint32 words: candidate lists, each a count followed by that many indices into
//              Boxes (§6), then (from 2.3) its Euclidean part: a count and the further boxes
//              that may be nearest in L2 somewhere on the node (§8), or kNoEuclideanList when
//              the compiler left that to the box tree. Identical lists are stored once.
//   Boxes      the obstacle boxes (disjoint, their union is the black set), int32 lo[d], hi[d].
//   BoxTree    the bounds of a bounding-volume hierarchy over Boxes, whose shape follows from the
//              box count alone (boxTreeNodes below): closest() finds the obstacle at a known
//              distance in it, where a leaf's items do not name one.
//   Build      the choices the compiler made among encodings (BuildRecord): with the boxes and the
//              header, what a rebuild needs to reproduce the file byte for byte, which is how
//              `eodmc verify` proves a map sound. Queries never read it. New in 2.1.
//   TopLower   one byte per cell of the lower grid (the top grid refined topLowerLevels times,
//              row-major as TopCells): floor(the least distance over the cell), capped at 255.
//              A collision check reads this first: at most kTopLowerBudget
//              bytes, it stays in the cache where TopCells does not, and it decides most checks
//              far from obstacles alone. New in 2.2.
//   Cell1/Inner1, Cell2/Inner2
//              distance functions over 1D and 2D regions (faces of white leaves and the edges of
//              face cells): a region tree whose leaves are cells of constant obstacle height
//              eta, each with references to the functions on its own faces one dimension down
//              (§1-3). Cell1 stores its two 0-dimensional end values inline.
//
// Distances in the function tables are int32 in half-voxel units; kInfinity means "no obstacle
// within reach". The per-node bounds are uint16 in units of 2^boundShift half voxels.
#pragma once

#include <cstddef>
#include <cstdint>

namespace eodm::format {

// "EODM" then CR LF SUB LF, as PNG does: catches text-mode transfers and truncated copies.
inline constexpr unsigned char kMagic[8] = {'E', 'O', 'D', 'M', '\r', '\n', 0x1a, '\n'};
inline constexpr uint16_t kVersionMajor = 2;  // readers refuse a major they do not know
inline constexpr uint16_t kVersionMinor = 3;  // compatible additions: 2.1 adds Build, 2.2 TopLower,
                                               // 2.3 the lists' Euclidean parts
inline constexpr uint32_t kHeaderSize = 512;
inline constexpr uint32_t kSectionAlignment = 64;
inline constexpr uint32_t kMaxLevels = 16;
inline constexpr uint32_t kMaxSections = 14;  // room in the header's section table (full as of 2.2)

inline constexpr int32_t kInfinity = INT32_MAX;
inline constexpr uint32_t kNoRef = 0xFFFFFFFFu;      // function identically +infinity
inline constexpr uint32_t kInnerBit = 0x80000000u;   // ref names an Inner node, else a Cell
inline constexpr uint32_t kIndexBlock = 0x80000000u; // index entry names a block
inline constexpr int kIndexSplitShift = 28;           // bits 28-30: j
inline constexpr uint32_t kIndexNodeMask = (1u << 28) - 1;
inline constexpr uint64_t kMaxNodes = uint64_t{1} << 28;

// A brick is 64 voxels in either dimension, so its black voxels are one uint64 and a voxel's bit
// is the low 6 bits of its Morton code.
constexpr int brickLevels(int d) { return 6 / d; }

enum class SectionId : uint32_t {
  Nodes = 1,
  TopCells = 2,
  IndexBlocks = 3,
  Bricks = 4,
  Faces = 5,
  Lists = 6,
  Boxes = 7,
  Cell1 = 8,
  Inner1 = 9,
  Cell2 = 10,
  Inner2 = 11,
  BoxTree = 12,
  Build = 13,
  TopLower = 14,
};

struct SectionInfo {
  SectionId id;
  const char* name;
  uint32_t recordSize2;  // bytes of one record in a 2D map
  uint32_t recordSize3;  // ... and in a 3D map
  constexpr uint32_t recordSize(int d) const { return d == 2 ? recordSize2 : recordSize3; }
};

// Sections of this version; kSections, below the record types, lists them in id and file order.
inline constexpr uint32_t kSectionCount = 14;
// Sections every 2.x file has (2.0 files end after BoxTree, 2.1 files after Build): a reader
// needs these.
inline constexpr uint32_t kRequiredSections = 12;

struct SectionEntry {
  uint32_t id;        // SectionId
  uint32_t crc32c;    // CRC-32C of the section's bytes (crc32c.hpp)
  uint64_t offset;    // from the start of the file, multiple of kSectionAlignment
  uint64_t size;      // bytes
};
static_assert(sizeof(SectionEntry) == 24);

// The readers' bound on the grids' resolution: d * (topLevels + topLowerLevels) <= 27, so a
// map of a small extent in a large world (an atlas's tile, a crop) still has a top table of at
// most 2^27 nominal cells; the compiler's choice of the grids stops there (docs/format.md).
constexpr int kMaxGridBits = 27;

struct Header {
  unsigned char magic[8];
  uint16_t versionMajor;
  uint16_t versionMinor;
  uint8_t dimension;   // 2 or 3
  uint8_t levels;      // n: the world is [0, 2^n]^d voxels
  uint8_t topLevels;   // TopCells resolution: 2^(d*topLevels) cells
  uint8_t boundShift;  // node bounds are in units of 2^boundShift half voxels
  uint32_t headerSize;    // kHeaderSize
  uint32_t sectionCount;  // sections present, >= kRequiredSections; any after kSectionCount are unknown to this reader
  uint64_t fileSize;      // bytes of the whole file
  double origin[3];       // world coordinates of voxel corner (0,0,0); unused axes 0
  double voxelSize;       // world units per voxel edge
  uint64_t leafCount;     // leaves of the canonical octree (bricks hold several)
  uint64_t whiteCount;
  uint64_t blackCount;
  uint64_t nodeCount;     // NodeRecords
  uint32_t faceCount;     // FaceEntry records
  uint32_t boxCount;      // Boxes records
  uint32_t brickCount;    // Brick records
  uint32_t headerCrc;     // CRC-32C of the header bytes with this field set to zero
  uint32_t sourceFlags;   // how the source map was read: kSourceUnknownOccupied, ...
  uint8_t topLowerLevels;  // TopLower's grid is the top grid refined this many levels (2.2; 0 before)
  uint8_t reserved1[3];    // zero
  double occupiedThreshold;  // the occupancy probability above which a cell was black; 0: n/a
  // The source's own extent, voxels [extentLo, extentHi) per axis: a point outside it is outside
  // the map. Unused axes 0.
  uint32_t extentLo[3];
  uint32_t extentHi[3];
  // The top table's grid, in top cells (edge 2^(levels - topLevels) voxels): cells
  // [topLo, topLo + topDims) per axis, every one meeting the extent or a black leaf. Unused axes
  // 0 and 1.
  uint32_t topLo[3];
  uint32_t topDims[3];
  SectionEntry sections[kMaxSections];
};
static_assert(sizeof(Header) == kHeaderSize);
static_assert(offsetof(Header, versionMajor) == 8);
static_assert(offsetof(Header, dimension) == 12);
static_assert(offsetof(Header, headerSize) == 16);
static_assert(offsetof(Header, fileSize) == 24);
static_assert(offsetof(Header, origin) == 32);
static_assert(offsetof(Header, voxelSize) == 56);
static_assert(offsetof(Header, leafCount) == 64);
static_assert(offsetof(Header, nodeCount) == 88);
static_assert(offsetof(Header, faceCount) == 96);
static_assert(offsetof(Header, headerCrc) == 108);
static_assert(offsetof(Header, occupiedThreshold) == 120);
static_assert(offsetof(Header, extentLo) == 128);
static_assert(offsetof(Header, topLo) == 152);
static_assert(offsetof(Header, sections) == 176);

// Header::sourceFlags.
inline constexpr uint32_t kSourceUnknownOccupied = 1;  // unknown (unmapped) space was made black
inline constexpr uint32_t kSourceHasUnknown = 2;       // the source distinguishes unknown space
inline constexpr uint32_t kSourceRowsDown = 4;         // a grid whose first row is y = 0 and is drawn on top (MovingAI)

// A top-level cell: where its nodes are, and how far obstacles are at least.
struct TopCell {
  uint32_t index;  // index entry (see IndexBlocks)
  uint16_t lower;  // floor(minimum distance over the cell), units of 2^boundShift half voxels
  uint8_t flags;   // kCellBlack: the cell lies inside one black leaf
  // When `index` is not a block: the height of the nodes it names. Only a top cell can lie inside
  // a node larger than itself; everywhere else a node's height follows from the index.
  uint8_t nodeHeight;
};
static_assert(sizeof(TopCell) == 8);
inline constexpr uint8_t kCellBlack = 1;

// A cell of the lower grid (TopLower) has edge 2^(levels - topLevels - topLowerLevels) voxels.
// Its byte is floor(the least L1 distance from the cell to an obstacle, in units of
// 2^boundShift half voxels), 255 when that is more: `r < byte << boundShift` half voxels proves a
// check free, and anything else reads the TopCell.
inline constexpr uint64_t kTopLowerBudget = uint64_t{1} << 20;  // the compiler's largest TopLower, bytes

// The TopCell of voxel `cell` (inside the grid): row-major over the grid, axis 0 fastest. `shift`
// is levels - topLevels.
template <int D>
constexpr uint64_t topCellIndex(const uint32_t* cell, const uint32_t* topLo, const uint32_t* topDims, int shift) {
  uint64_t index = 0;
  for (int a = D - 1; a >= 0; --a) index = index * topDims[a] + ((cell[a] >> shift) - topLo[a]);
  return index;
}

// The inverse: the low corner voxel `base` of grid cell `index` (cells of edge 2^shift voxels,
// [lo, lo + dims) per axis, row-major, axis 0 fastest), over `d` axes.
constexpr void gridCellBase(uint64_t index, int d, const uint32_t* lo, const uint32_t* dims, int shift, uint32_t* base) {
  for (int a = 0; a < d; ++a) {
    base[a] = static_cast<uint32_t>((uint64_t{lo[a]} + index % dims[a]) << shift);
    index /= dims[a];
  }
}

// What a node is, and so what NodeRecord::item names.
enum class NodeKind : uint8_t {
  Black = 0,    // an obstacle leaf; item 0
  Bounded = 1,  // a white leaf whose distance is its upper bound U(p) (no face beats it), or no
                // obstacle at all (centre == kUnbounded); item 0
  Box = 2,      // a white leaf (or a mixed cell, docs/math.md §6) whose one candidate is box `item`
  List = 3,     // a white leaf or a mixed cell with the candidate list at word `item` of Lists
  Faces = 4,    // a white leaf whose face functions start at FaceEntry `item`
  Brick = 5,    // a brick: Brick record `item`
  Outside = 6,  // a white leaf wholly outside the extent, never queried; item 0, bounds kUnbounded
};
inline constexpr uint32_t kNodeKindCount = 7;

// One stored node. Decode through kind() and item(); build with make().
struct NodeRecord {
  uint32_t word;    // bits 0-28: item; bits 29-31: NodeKind
  // docs/math.md §4 bounds, in units of 2^boundShift half voxels: centre = ceil(distance at the
  // node's centre), lower = floor(minimum distance over the node's white points). kUnbounded:
  // no obstacle at all. Black leaves keep both 0; bricks keep centre 0, and lower bounds the
  // distance over their white voxels only.
  uint16_t centre;
  uint16_t lower;

  static constexpr uint32_t kItemBits = 29;
  static constexpr uint32_t kItemMask = (1u << kItemBits) - 1;
  static constexpr uint32_t kMaxItem = kItemMask;

  constexpr NodeKind kind() const { return static_cast<NodeKind>(word >> kItemBits); }
  constexpr uint32_t item() const { return word & kItemMask; }
  constexpr bool black() const { return kind() == NodeKind::Black; }
  static constexpr NodeRecord make(NodeKind kind, uint32_t item, uint16_t centre, uint16_t lower) {
    return {(static_cast<uint32_t>(kind) << kItemBits) | (item & kItemMask), centre, lower};
  }
};
static_assert(sizeof(NodeRecord) == 8);
inline constexpr uint16_t kUnbounded = 0xFFFF;

// From 2.3, every list of Lists is followed by its Euclidean part (docs/math.md §8): a count and
// that many further box indices, none of them in the list itself, such that at every point of
// the node some box nearest in L2 is in the list or in that part. A count of kNoEuclideanList
// (no boxes follow) says the part would have been longer than the build allowed: the Euclidean
// distance there comes from the box tree. A Box node's one box is its own Euclidean list.
inline constexpr uint16_t kEuclideanListsMinor = 3;
inline constexpr uint32_t kNoEuclideanList = 0xFFFFFFFFu;

// The words of the list starting at word `at` of a Lists section of `count` words: 1 + its
// boxes, plus its Euclidean part when the file has them. Clamped to the section.
constexpr uint64_t listWords(const uint32_t* lists, uint64_t count, uint64_t at, bool euclideanParts) {
  if (at >= count) return 0;
  uint64_t end = at + 1 + uint64_t{lists[at]};
  if (euclideanParts && end < count) end += 1 + (lists[end] == kNoEuclideanList ? 0 : uint64_t{lists[end]});
  return (end < count ? end : count) - at;
}

// A brick: 64 voxels, the brick's low 6 Morton bits naming a voxel.
struct Brick {
  uint64_t black;    // bit i set: voxel i of the brick is an obstacle
  uint32_t list;     // word of Lists where the candidate list of the white voxels starts
  uint32_t reserved; // zero
  constexpr bool isBlack(uint32_t voxel) const { return (black >> (voxel & 63)) & 1; }
};
static_assert(sizeof(Brick) == 16);

// What a node contributes to the lower bound of a cell it meets (TopCell::lower): 0
// when it holds an obstacle voxel (a black node, a brick with black voxels; a mixed cell's
// `lower` is 0 already), otherwise its own `lower`. `brick`: the node's Brick when it is one.
constexpr uint16_t nodeLowerBound(const NodeRecord& r, const Brick* brick) {
  if (r.black() || (r.kind() == NodeKind::Brick && brick != nullptr && brick->black != 0)) return 0;
  return r.lower;
}

// A kept face of a white leaf. Face 2a is the low face along axis a, 2a+1 the high one.
struct FaceEntry {
  uint32_t ref;   // Cell/Inner ref of dimension D-1
  uint32_t bits;  // bits 0-2: face; bit 3: last face of its leaf; bits 4-31: lower bound of the
                  // function over the face, half voxels

  static constexpr uint32_t kMaxMin = (1u << 28) - 1;
  constexpr int face() const { return static_cast<int>(bits & 7); }
  constexpr bool last() const { return (bits >> 3) & 1; }
  constexpr uint32_t minimum() const { return bits >> 4; }
  static constexpr FaceEntry make(uint32_t ref, int face, bool last, uint32_t minimum) {
    return {ref, (minimum << 4) | (last ? 8u : 0u) | static_cast<uint32_t>(face & 7)};
  }
};
static_assert(sizeof(FaceEntry) == 8);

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

// The box tree over n boxes (n >= 1), in preorder: a node over c boxes is a leaf when
// c <= kBoxTreeLeafBoxes; otherwise its first child, the next node, holds the first c/2 boxes and
// its second child, boxTreeNodes(c/2) nodes later, the rest. Its record is the bounding box of its
// boxes (lo[d], hi[d]). Boxes lie in the tree's order, so a node's boxes are contiguous.
inline constexpr uint32_t kBoxTreeLeafBoxes = 4;

struct NodeCountPair {
  uint64_t of, ofNext;  // boxTreeNodes(c) and boxTreeNodes(c + 1)
};
// In O(log c): the halves of c and c + 1 take only the values m and m + 1, m = c / 2.
constexpr NodeCountPair boxTreeNodePair(uint64_t c) {
  static_assert(kBoxTreeLeafBoxes == 4, "the base cases below");
  if (c == 0) return {0, 1};
  if (c < kBoxTreeLeafBoxes) return {1, 1};
  if (c == kBoxTreeLeafBoxes) return {1, 3};
  const NodeCountPair h = boxTreeNodePair(c / 2);
  if (c % 2 == 0) return {1 + 2 * h.of, 1 + h.of + h.ofNext};
  return {1 + h.of + h.ofNext, 1 + 2 * h.ofNext};
}
constexpr uint64_t boxTreeNodes(uint64_t boxes) { return boxTreeNodePair(boxes).of; }
static_assert(boxTreeNodes(4) == 1 && boxTreeNodes(5) == 3 && boxTreeNodes(8) == 3 && boxTreeNodes(9) == 5);

// How the compiler chose among the encodings (eodmc::BuildOptions, the `eodmc build` options of
// the same names). One record.
struct BuildRecord {
  uint32_t maxListLength;
  uint32_t maxSplitLevels;
  uint32_t maxLongListLength;
  uint32_t maxBrickListLength;
  uint32_t maxMixedLevels;
  uint32_t maxMixedBricks;
  uint32_t maxEuclideanListLength;  // 2.3: the longest Euclidean part of a list (0 before: none)
  uint32_t reserved;                // zero
};
static_assert(sizeof(BuildRecord) == 32);

inline constexpr SectionInfo kSections[] = {
    {SectionId::Nodes, "Nodes", sizeof(NodeRecord), sizeof(NodeRecord)},
    {SectionId::TopCells, "TopCells", sizeof(TopCell), sizeof(TopCell)},
    {SectionId::IndexBlocks, "IndexBlocks", 4u << 2, 4u << 3},
    {SectionId::Bricks, "Bricks", sizeof(Brick), sizeof(Brick)},
    {SectionId::Faces, "Faces", sizeof(FaceEntry), sizeof(FaceEntry)},
    {SectionId::Lists, "Lists", 4, 4},
    {SectionId::Boxes, "Boxes", 4 * 4, 4 * 6},
    {SectionId::Cell1, "Cell1", sizeof(Cell1), sizeof(Cell1)},
    {SectionId::Inner1, "Inner1", sizeof(Inner1), sizeof(Inner1)},
    {SectionId::Cell2, "Cell2", sizeof(Cell2), sizeof(Cell2)},
    {SectionId::Inner2, "Inner2", sizeof(Inner2), sizeof(Inner2)},
    {SectionId::BoxTree, "BoxTree", 4 * 4, 4 * 6},
    {SectionId::Build, "Build", sizeof(BuildRecord), sizeof(BuildRecord)},
    {SectionId::TopLower, "TopLower", 1, 1},
};
static_assert(sizeof(kSections) / sizeof(kSections[0]) == kSectionCount);
static_assert(kSectionCount <= kMaxSections);

constexpr bool sectionTableInIdOrder() {
  for (uint32_t i = 0; i < kSectionCount; ++i)
    if (static_cast<uint32_t>(kSections[i].id) != i + 1) return false;
  return true;
}
static_assert(sectionTableInIdOrder(), "kSections[i] is the section of id i + 1");

constexpr const SectionInfo& section(SectionId id) { return kSections[static_cast<uint32_t>(id) - 1]; }

// The name of section `id` of this version, or nullptr for an id this reader does not know.
constexpr const char* sectionName(uint32_t id) {
  return id >= 1 && id <= kSectionCount ? kSections[id - 1].name : nullptr;
}

constexpr uint64_t alignUp(uint64_t v) {
  return (v + kSectionAlignment - 1) / kSectionAlignment * kSectionAlignment;
}

}  // namespace eodm::format
