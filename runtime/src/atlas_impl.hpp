// What an eodm::Atlas holds: the mapped manifest, the tile grid it describes, and a slot per
// tile that its Map is published through once mapped. Shared by atlas_open.cpp (the manifest),
// atlas_tiles.cpp (mapping, unmapping and carrying tiles over a refresh) and atlas_query.cpp
// (the queries). Private: included only by runtime/src.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "eodm/atlas.hpp"
#include "eodm/atlas_format.hpp"
#include "eodm/eodm.hpp"

namespace eodm {

// One tile's published Map. Without a cap, `map` is set once (release) and a query that finds
// it non-null reads the tile with no other step. Under a cap a query also counts itself in
// `pins` while it reads the tile, and the unmapping side clears `map` before it looks at `pins`
// (both sequentially consistent): either the query sees the cleared pointer and maps the tile
// again, or the unmapping side sees the pin and leaves the Map mapped until the pins are gone.
struct TileSlot {
  std::atomic<const Map*> map{nullptr};
  std::atomic<uint32_t> pins{0};
  std::atomic<uint64_t> lastUse{0};  // Impl::useClock when a query last touched the tile (cap only)
};

// A tile in use by one query: its Map, and under a cap the pin that keeps it mapped until the
// use ends.
class TileUse {
 public:
  TileUse(const Map* map, std::atomic<uint32_t>* pin) : map_(map), pin_(pin) {}
  TileUse(TileUse&& other) noexcept : map_(other.map_), pin_(other.pin_) { other.pin_ = nullptr; }
  TileUse(const TileUse&) = delete;
  TileUse& operator=(const TileUse&) = delete;
  TileUse& operator=(TileUse&&) = delete;
  ~TileUse() {
    if (pin_ != nullptr) pin_->fetch_sub(1, std::memory_order_release);
  }
  const Map* operator->() const { return map_; }
  const Map& operator*() const { return *map_; }

 private:
  const Map* map_;
  std::atomic<uint32_t>* pin_;
};

struct Atlas::Impl {
  std::string dir, manifestPath;
  AtlasOptions options;
  const void* data = nullptr;  // the manifest's mapping
  size_t size = 0;
  uint64_t device = 0, inode = 0;  // the manifest file's, to see that refresh() has nothing to do
  const format::AtlasHeader* header = nullptr;
  const format::TileRecord* records = nullptr;

  int d = 0, levels = 0, tileLevels = 0;
  uint32_t world = 0;  // 2^levels voxels per axis
  uint32_t halo = 0;
  double origin[3] = {0, 0, 0};
  double voxelSize = 1, invVoxelSize = 1;
  uint32_t extentLo[3] = {0, 0, 0}, extentHi[3] = {0, 0, 0};
  uint32_t tileLo[3] = {0, 0, 0}, tileDims[3] = {1, 1, 1};
  size_t tileCount = 0;

  std::unique_ptr<TileSlot[]> slots;
  bool capped = false;  // options.maxMappedBytes > 0
  // Raised at each tile mapped under a cap: the tiles touched since share its value, so the
  // least value among the mapped tiles is the least recently used (to one mapping's grain).
  mutable std::atomic<uint64_t> useClock{1};

  // Under `mapping`: each tile's owned Map (the one its slot points at), the tiles that have
  // one, Maps taken from their slot while a query still held them, and the bytes of all these.
  struct Retired {
    size_t tile;
    std::unique_ptr<Map> map;
  };
  mutable std::mutex mapping;
  mutable std::vector<std::unique_ptr<Map>> owners;
  mutable std::vector<size_t> mapped;
  mutable std::vector<Retired> retired;
  mutable uint64_t bytesMapped = 0;

  ~Impl();

  // The manifest at `path`, mapped and checked in full; no tile mapped.
  static std::unique_ptr<Impl> openManifest(const std::string& dir, const std::string& path, const AtlasOptions& options);

  // The record of the tile at grid position `cell` (relative to tileLo), row-major.
  size_t tileIndex(const uint32_t* cell) const {
    size_t i = 0;
    for (int a = d - 1; a >= 0; --a) i = i * tileDims[a] + cell[a];
    return i;
  }

  // The extent a tile's map must have: the tile grown by the halo, clipped to the extent.
  void tileExtent(size_t i, uint32_t* lo, uint32_t* hi) const;

  std::string tilePath(size_t i) const;
  std::string tileName(size_t i) const;  // "MANIFEST tile i (x,y,z)", for messages

  // Tile i for one query: the common path is a load of its slot (and under a cap a pin); the
  // first touch, or one after the tile was unmapped, maps it under `mapping` (mapTile).
  TileUse use(size_t i) const {
    TileSlot& s = slots[i];
    if (!capped) {
      if (const Map* m = s.map.load(std::memory_order_acquire)) return TileUse(m, nullptr);
      return mapTile(i);
    }
    s.pins.fetch_add(1, std::memory_order_seq_cst);
    if (const Map* m = s.map.load(std::memory_order_seq_cst)) {
      const uint64_t now = useClock.load(std::memory_order_relaxed);
      if (s.lastUse.load(std::memory_order_relaxed) != now) s.lastUse.store(now, std::memory_order_relaxed);
      return TileUse(m, &s.pins);
    }
    s.pins.fetch_sub(1, std::memory_order_release);
    return mapTile(i);
  }
  TileUse mapTile(size_t i) const;
  // Tile i's file opened and checked against its record and the manifest's frame (no lock).
  std::unique_ptr<Map> openTile(size_t i) const;
  // Throws unless `map` is in the atlas's frame over the extent tile i's record implies.
  void checkTileFrame(size_t i, const Map& map) const;
  // Under `mapping`: unmaps least recently used tiles other than `keep` while past the cap.
  void unmapPastCap(size_t keep) const;
  // From `old` (no query running on either): every mapped tile whose file this manifest names
  // too, so that a refresh maps again only the tiles that changed.
  void carryTilesFrom(Impl& old);
};

}  // namespace eodm
