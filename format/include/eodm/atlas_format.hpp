// The atlas manifest layout (DIR/manifest.eodm-atlas), version 2: the one definition shared by
// the writers (eodmc atlas build, update, pull) and the reader (eodm::Atlas). docs/format.md, "Atlas
// manifest", describes the same bytes; tests/format_layout_test.cpp checks that the two agree.
// docs/atlas.md says what an atlas is and why its answers are the single map's.
//
// A manifest is an AtlasHeader followed by one TileRecord per tile of the tile grid, row-major
// with axis 0 fastest (as format::topCellIndex numbers top cells). Little-endian, pointer-free,
// mapped read-only and read in place; the header and the record table each carry a CRC-32C.
// Tiles are ordinary .eodm maps in the atlas's world frame, named DIR/tiles/<hash>.eodm by the
// content hash of their bytes (content_hash.hpp). Every generation's manifest is kept too, as
// DIR/generations/<generation>.eodm-atlas (the same bytes), so that gc knows which tiles the
// generations it keeps name.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

namespace eodm::format {

// "EODA" then CR LF SUB LF, as a map's magic: a text-mode copy or a map given as a manifest is
// told apart at byte 0.
inline constexpr unsigned char kAtlasMagic[8] = {'E', 'O', 'D', 'A', '\r', '\n', 0x1a, '\n'};
// 2.0 added TileRecord.sourceLo/sourceHi (the records grew from 64 to 80 bytes).
inline constexpr uint16_t kAtlasVersionMajor = 2;
inline constexpr uint16_t kAtlasVersionMinor = 0;
inline constexpr uint32_t kAtlasHeaderSize = 192;
inline constexpr uint32_t kTileRecordSize = 80;
inline constexpr const char* kManifestName = "manifest.eodm-atlas";
inline constexpr const char* kTilesDirectory = "tiles";
inline constexpr const char* kGenerationsDirectory = "generations";
inline constexpr const char* kManifestSuffix = ".eodm-atlas";  // generations/<decimal generation> + this

struct AtlasHeader {
  unsigned char magic[8];  // kAtlasMagic
  uint16_t versionMajor;   // readers refuse a major they do not know
  uint16_t versionMinor;
  uint8_t dimension;       // 2 or 3
  uint8_t levels;          // n: the world is [0, 2^n]^d voxels, as every tile's
  uint8_t tileLevels;      // k <= n: a tile is a cube of 2^k voxels
  uint8_t reserved0;       // zero
  uint32_t headerSize;     // kAtlasHeaderSize
  uint32_t recordSize;     // kTileRecordSize
  uint64_t fileSize;       // headerSize + tileCount * recordSize
  double origin[3];        // world coordinates of voxel corner (0,0,0); unused axes 0
  double voxelSize;        // world units per voxel edge
  // The source's extent, voxels [extentLo, extentHi): a point outside it is outside the atlas.
  uint32_t extentLo[3];
  uint32_t extentHi[3];
  // The tile grid: tiles [tileLo, tileLo + tileDims) per axis, the tiles meeting the extent.
  // Unused axes 0 and 1.
  uint32_t tileLo[3];
  uint32_t tileDims[3];
  uint32_t halo;           // voxels each tile's map reaches beyond the tile
  uint32_t tileCount;      // tileDims[0] * tileDims[1] * tileDims[2]
  uint64_t generation;     // 1 for a new atlas, one more at each build or update into the directory
  uint32_t recordsCrc;     // CRC-32C of the record table
  uint32_t headerCrc;      // CRC-32C of the header with this field zeroed
  unsigned char reserved[56];  // zero
};
static_assert(sizeof(AtlasHeader) == kAtlasHeaderSize);
static_assert(offsetof(AtlasHeader, dimension) == 12);
static_assert(offsetof(AtlasHeader, headerSize) == 16);
static_assert(offsetof(AtlasHeader, fileSize) == 24);
static_assert(offsetof(AtlasHeader, origin) == 32);
static_assert(offsetof(AtlasHeader, voxelSize) == 56);
static_assert(offsetof(AtlasHeader, extentLo) == 64);
static_assert(offsetof(AtlasHeader, tileLo) == 88);
static_assert(offsetof(AtlasHeader, halo) == 112);
static_assert(offsetof(AtlasHeader, generation) == 120);
static_assert(offsetof(AtlasHeader, recordsCrc) == 128);
static_assert(offsetof(AtlasHeader, headerCrc) == 132);
static_assert(offsetof(AtlasHeader, reserved) == 136);

// TileRecord::flags.
inline constexpr uint32_t kTileHasObstacles = 1;  // ownLo/ownHi bound the tile's own obstacles

// One tile. Its map's extent is the tile grown by the halo, clipped to the extent; its obstacles
// are the source's inside the tile's reach (docs/atlas.md). The "own" obstacles are those inside
// the tile proper, where the first and last tiles along an axis reach on to the world's edge,
// so that the tiles' own parts partition the world.
struct TileRecord {
  uint32_t index[3];  // the tile's grid position (voxel lo = index * 2^tileLevels); unused axes 0
  uint32_t flags;     // kTileHasObstacles
  uint64_t hashLo;    // content hash of the tile file (content_hash.hpp), which names it
  uint64_t hashHi;
  uint64_t byteSize;  // the tile file's size
  // The bounding box of the tile's own obstacles, voxels [ownLo, ownHi); zero when it has none.
  uint32_t ownLo[3];
  uint32_t ownHi[3];
  // The digest of everything the tile's file is compiled from (its clipped obstacles, extent,
  // frame and encoding options; docs/atlas.md, "Updates"): an update recompiles a tile only
  // where it changed. Readers do not interpret it.
  uint64_t sourceLo;
  uint64_t sourceHi;
};
static_assert(sizeof(TileRecord) == kTileRecordSize);
static_assert(offsetof(TileRecord, flags) == 12);
static_assert(offsetof(TileRecord, hashLo) == 16);
static_assert(offsetof(TileRecord, byteSize) == 32);
static_assert(offsetof(TileRecord, ownLo) == 40);
static_assert(offsetof(TileRecord, ownHi) == 52);
static_assert(offsetof(TileRecord, sourceLo) == 64);
static_assert(offsetof(TileRecord, sourceHi) == 72);

// Tile r's own part along axis a in world units, [lo, hi): its cube, the first and last tiles
// along the axis reaching on to the world's edge (-inf and +inf).
inline void ownPartAlong(const AtlasHeader& h, const TileRecord& r, int a, double& lo, double& hi) {
  const double edge = static_cast<double>(uint64_t{1} << h.tileLevels) * h.voxelSize;
  lo = r.index[a] == h.tileLo[a] ? -HUGE_VAL : h.origin[a] + r.index[a] * edge;
  hi = r.index[a] + 1 == h.tileLo[a] + h.tileDims[a] ? HUGE_VAL : h.origin[a] + (r.index[a] + 1) * edge;
}

}  // namespace eodm::format
