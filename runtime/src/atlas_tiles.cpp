// An atlas's tiles: mapped on first touch and checked against their record, unmapped least
// recently used first under a cap on mapped bytes, and carried over a refresh where the new
// generation names the same file (docs/atlas.md, "Threads" and "Updates").
#include <sys/mman.h>
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <map>
#include <string>
#include <utility>

#include "atlas_impl.hpp"
#include "eodm/content_hash.hpp"
#include "eodm/format.hpp"

namespace eodm {

namespace fmt = eodm::format;

Atlas::Impl::~Impl() {
  owners.clear();
  retired.clear();
  if (data != nullptr) ::munmap(const_cast<void*>(data), size);
}

void Atlas::Impl::checkTileFrame(size_t i, const Map& map) const {
  // The tile must be in the atlas's frame, over the extent the manifest implies: queries pass
  // world coordinates through untranslated and rely on the tile answering at every point of it.
  // The content hash cannot tell: a lying manifest names a lying tile by its own hash.
  const fmt::Header& th = map.header();
  auto refuse = [&](const std::string& field, const std::string& has, const std::string& implied) {
    throw Error(tilePath(i) + ": its header's " + field + " is " + has + " where " + tileName(i) + " implies " + implied +
                ": not this atlas's tile");
  };
  auto number = [](double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%.17g", v);
    return std::string(text);
  };
  if (th.dimension != d) refuse("dimension", std::to_string(th.dimension), std::to_string(d));
  if (th.levels != levels) refuse("levels", std::to_string(th.levels), std::to_string(levels));
  if (!(th.voxelSize == voxelSize)) refuse("voxel size", number(th.voxelSize), number(voxelSize));
  uint32_t lo[3], hi[3];
  tileExtent(i, lo, hi);
  for (int a = 0; a < d; ++a) {
    const std::string axis = "[" + std::to_string(a) + "]";
    if (!(th.origin[a] == origin[a])) refuse("origin" + axis, number(th.origin[a]), number(origin[a]));
    if (th.extentLo[a] != lo[a]) refuse("extentLo" + axis, std::to_string(th.extentLo[a]), std::to_string(lo[a]));
    if (th.extentHi[a] != hi[a]) refuse("extentHi" + axis, std::to_string(th.extentHi[a]), std::to_string(hi[a]));
  }
}

std::unique_ptr<Map> Atlas::Impl::openTile(size_t i) const {
  const fmt::TileRecord& r = records[i];
  const std::string path = tilePath(i);
  auto map = [&] {
    try {
      return std::make_unique<Map>(Map::open(path));
    } catch (const Error& e) {
      const std::string what = std::string(e.what()) + " (" + tileName(i) + ")";
      struct stat st;
      if (::lstat(path.c_str(), &st) != 0 && errno == ENOENT) throw TileMissing(i, what);
      throw Error(what);
    }
  }();
  if (map->byteSize() != r.byteSize)
    throw Error(path + ": " + std::to_string(map->byteSize()) + " bytes, but " + tileName(i) + " says " + std::to_string(r.byteSize));
  if (options.checkTileHashes) {
    const fmt::ContentHash got = fmt::contentHash(map->data(), map->byteSize());
    if (got != fmt::ContentHash{r.hashLo, r.hashHi})
      throw Error(path + ": content hash " + fmt::toHex(got) + " is not the name " + tileName(i) + " gives it: not that tile");
  }
  checkTileFrame(i, *map);
  return map;
}

TileUse Atlas::Impl::mapTile(size_t i) const {
  std::lock_guard<std::mutex> lock(mapping);
  TileSlot& s = slots[i];
  // Pins taken under the lock cannot race an unmapping, which holds it too.
  if (const Map* m = s.map.load(std::memory_order_relaxed)) {
    if (!capped) return TileUse(m, nullptr);
    s.pins.fetch_add(1, std::memory_order_seq_cst);
    s.lastUse.store(useClock.load(std::memory_order_relaxed), std::memory_order_relaxed);
    return TileUse(m, &s.pins);
  }
  owners[i] = openTile(i);
  const Map* published = owners[i].get();
  mapped.push_back(i);
  bytesMapped += published->byteSize();
  if (!capped) {
    s.map.store(published, std::memory_order_release);
    return TileUse(published, nullptr);
  }
  s.lastUse.store(useClock.fetch_add(1, std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  s.pins.fetch_add(1, std::memory_order_seq_cst);
  s.map.store(published, std::memory_order_seq_cst);
  unmapPastCap(i);
  return TileUse(published, &s.pins);
}

void Atlas::Impl::unmapPastCap(size_t keep) const {
  // Maps that a query held when they were taken from their slot go once no query pins the
  // slot: a query that pins it later loads the slot's new pointer, never the retired one.
  for (size_t k = 0; k < retired.size();) {
    if (slots[retired[k].tile].pins.load(std::memory_order_seq_cst) == 0) {
      bytesMapped -= retired[k].map->byteSize();
      retired[k] = std::move(retired.back());
      retired.pop_back();
    } else {
      ++k;
    }
  }
  const uint64_t cap = options.maxMappedBytes;
  while (bytesMapped > cap) {
    // The least recently used tile that no query holds now (a held one is in use: not it).
    size_t pick = mapped.size();
    for (size_t k = 0; k < mapped.size(); ++k) {
      const size_t t = mapped[k];
      if (t == keep || slots[t].pins.load(std::memory_order_relaxed) != 0) continue;
      if (pick == mapped.size() || slots[t].lastUse.load(std::memory_order_relaxed) < slots[mapped[pick]].lastUse.load(std::memory_order_relaxed))
        pick = k;
    }
    if (pick == mapped.size()) return;  // every other tile is in use: past the cap until they end
    const size_t t = mapped[pick];
    mapped[pick] = mapped.back();
    mapped.pop_back();
    TileSlot& s = slots[t];
    s.map.store(nullptr, std::memory_order_seq_cst);
    std::unique_ptr<Map> map = std::move(owners[t]);
    if (s.pins.load(std::memory_order_seq_cst) == 0) {
      bytesMapped -= map->byteSize();
    } else {
      retired.push_back({t, std::move(map)});  // a query pinned it meanwhile
    }
  }
}

void Atlas::Impl::carryTilesFrom(Impl& old) {
  std::map<std::pair<uint64_t, uint64_t>, size_t> byFile;
  for (size_t t : old.mapped) byFile.emplace(std::make_pair(old.records[t].hashLo, old.records[t].hashHi), t);
  for (size_t i = 0; i < tileCount; ++i) {
    const auto it = byFile.find({records[i].hashLo, records[i].hashHi});
    if (it == byFile.end() || !old.owners[it->second]) continue;
    const Map& map = *old.owners[it->second];
    try {
      checkTileFrame(i, map);
    } catch (const Error&) {
      continue;  // the same file where this manifest implies another frame: mapping it will say so
    }
    owners[i] = std::move(old.owners[it->second]);
    mapped.push_back(i);
    bytesMapped += owners[i]->byteSize();
    slots[i].map.store(owners[i].get(), std::memory_order_release);
  }
}

std::string Atlas::tilePath(size_t i) const { return impl_->tilePath(i); }
const Map& Atlas::tileMap(size_t i) const { return *impl_->use(i); }
const Map* Atlas::mappedTile(size_t i) const { return impl_->slots[i].map.load(std::memory_order_acquire); }

size_t Atlas::mappedTiles() const {
  std::lock_guard<std::mutex> lock(impl_->mapping);
  return impl_->mapped.size();
}

uint64_t Atlas::mappedBytes() const {
  std::lock_guard<std::mutex> lock(impl_->mapping);
  return impl_->bytesMapped;
}

}  // namespace eodm
