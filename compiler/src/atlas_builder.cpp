// An atlas from a node list: the tile grid, every source node clipped into the tiles it reaches,
// the tiles compiled (in parallel, each deterministic, so the files are the same for any job
// count) and written by content hash, and the manifest written last.
#include "eodmc/atlas_builder.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <exception>
#include <fstream>
#include <mutex>
#include <set>
#include <thread>

#include "eodm/content_hash.hpp"
#include "eodm/crc32c.hpp"
#include "eodm/format.hpp"
#include "eodm/morton.hpp"
#include "box_nodes.hpp"
#include "compiled_map.hpp"

namespace eodmc {

namespace fmt = eodm::format;

namespace {

// A manifest holds a 64-byte record per tile; past this a larger --tile-size is the answer.
constexpr uint64_t kMaxTiles = uint64_t{1} << 22;

// The grid and the boxes every tile is cut with (docs/atlas.md, "Tiles").
struct TileGrid {
  int d = 0, k = 0;
  int64_t edge = 1, world = 1, halo = 0;
  uint32_t extentLo[3] = {0, 0, 0}, extentHi[3] = {0, 0, 0};
  uint32_t lo[3] = {0, 0, 0}, dims[3] = {1, 1, 1};
  uint64_t count = 1;

  bool first(int a, int64_t t) const { return t == lo[a]; }
  bool last(int a, int64_t t) const { return t + 1 == int64_t{lo[a]} + dims[a]; }
  // The tile's own part of the world: the first and last tiles along an axis own the world
  // beyond the grid too, so that obstacles outside the extent (the padding of `--unknown
  // occupied`) belong to a tile.
  int64_t ownLo(int a, int64_t t) const { return first(a, t) ? 0 : t * edge; }
  int64_t ownHi(int a, int64_t t) const { return last(a, t) ? world : (t + 1) * edge; }
  // Where the tile's obstacles are complete: its own part grown by the halo, in the world.
  int64_t reachLo(int a, int64_t t) const { return std::max<int64_t>(0, ownLo(a, t) - halo); }
  int64_t reachHi(int a, int64_t t) const { return std::min<int64_t>(world, ownHi(a, t) + halo); }

  void position(uint64_t i, int64_t* t) const {
    for (int a = 0; a < 3; ++a) {
      t[a] = a < d ? lo[a] + static_cast<int64_t>(i % dims[a]) : 0;
      if (a < d) i /= dims[a];
    }
  }
  uint64_t index(const int64_t* t) const {
    uint64_t i = 0;
    for (int a = d - 1; a >= 0; --a) i = i * dims[a] + static_cast<uint64_t>(t[a] - lo[a]);
    return i;
  }
};

TileGrid gridOf(const NodeList& source, const AtlasBuildOptions& options) {
  TileGrid g;
  g.d = source.dimension;
  g.k = std::min(std::max(options.tileLevels, 0), source.levels);
  g.edge = int64_t{1} << g.k;
  g.world = int64_t{1} << source.levels;
  g.halo = std::min<int64_t>(options.halo, g.world);
  for (int a = 0; a < g.d; ++a) {
    g.extentLo[a] = source.extent ? source.extent->lo[a] : 0;
    g.extentHi[a] = source.extent ? source.extent->hi[a] : static_cast<uint32_t>(g.world);
    g.lo[a] = g.extentLo[a] >> g.k;
    g.dims[a] = ((g.extentHi[a] - 1) >> g.k) - g.lo[a] + 1;
    g.count *= g.dims[a];
  }
  if (g.count > kMaxTiles)
    throw InputError("atlas: " + std::to_string(g.count) + " tiles of " + std::to_string(g.edge) +
                     " voxels; at most " + std::to_string(kMaxTiles) + ": choose a larger --tile-size");
  return g;
}

struct Tile {
  NodeList list;
  bool hasOwn = false;
  uint32_t ownLo[3] = {0, 0, 0}, ownHi[3] = {0, 0, 0};
  fmt::TileRecord record{};
};

// Every source node into every tile whose reach it meets (with volume), clipped to that reach.
void cut(const NodeList& source, const TileGrid& g, std::vector<Tile>& tiles) {
  for (uint64_t i = 0; i < g.count; ++i) {
    NodeList& l = tiles[i].list;
    l.dimension = source.dimension;
    l.levels = source.levels;
    std::copy(source.origin, source.origin + 3, l.origin);
    l.voxelSize = source.voxelSize;
    l.sourceFlags = source.sourceFlags;
    l.occupiedThreshold = source.occupiedThreshold;
    int64_t t[3];
    g.position(i, t);
    Extent e;
    for (int a = 0; a < g.d; ++a) {
      e.lo[a] = static_cast<uint32_t>(std::max<int64_t>(g.extentLo[a], t[a] * g.edge - g.halo));
      e.hi[a] = static_cast<uint32_t>(std::min<int64_t>(g.extentHi[a], (t[a] + 1) * g.edge + g.halo));
    }
    l.extent = e;
  }
  for (const BlackNode& n : source.nodes) {
    uint32_t base[3] = {0, 0, 0};
    if (g.d == 2) eodm::morton::decode<2>(n.morton, base);
    else eodm::morton::decode<3>(n.morton, base);
    const int64_t size = int64_t{1} << (source.levels - n.depth);
    int64_t from[3] = {0, 0, 0}, to[3] = {0, 0, 0};
    for (int a = 0; a < g.d; ++a) {
      // Tiles whose reach may meet the node, one more each side (the ends' reach is longer).
      from[a] = std::max<int64_t>(g.lo[a], ((base[a] - g.halo) >> g.k) - 1);
      to[a] = std::min<int64_t>(int64_t{g.lo[a]} + g.dims[a] - 1, ((base[a] + size + g.halo) >> g.k) + 1);
      if (from[a] > to[a]) from[a] = to[a] = base[a] < g.lo[a] * g.edge ? g.lo[a] : int64_t{g.lo[a]} + g.dims[a] - 1;
    }
    int64_t t[3] = {from[0], from[1], from[2]};
    while (true) {
      uint32_t lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
      bool meets = true, whole = true;
      for (int a = 0; a < g.d; ++a) {
        const int64_t l = std::max<int64_t>(base[a], g.reachLo(a, t[a]));
        const int64_t h = std::min<int64_t>(base[a] + size, g.reachHi(a, t[a]));
        meets &= l < h;
        whole &= l == base[a] && h == base[a] + size;
        lo[a] = static_cast<uint32_t>(l), hi[a] = static_cast<uint32_t>(std::max(l, h));
      }
      if (meets) {
        Tile& tile = tiles[g.index(t)];
        if (whole) tile.list.nodes.push_back(n);
        else appendBoxNodes(tile.list, lo, hi);
        bool own = true;
        int64_t ol[3], oh[3];
        for (int a = 0; a < g.d; ++a) {
          ol[a] = std::max<int64_t>(base[a], g.ownLo(a, t[a]));
          oh[a] = std::min<int64_t>(base[a] + size, g.ownHi(a, t[a]));
          own &= ol[a] < oh[a];
        }
        if (own) {
          for (int a = 0; a < g.d; ++a) {
            tile.ownLo[a] = tile.hasOwn ? std::min<uint32_t>(tile.ownLo[a], ol[a]) : static_cast<uint32_t>(ol[a]);
            tile.ownHi[a] = tile.hasOwn ? std::max<uint32_t>(tile.ownHi[a], oh[a]) : static_cast<uint32_t>(oh[a]);
          }
          tile.hasOwn = true;
        }
      }
      int a = 0;
      while (a < g.d && ++t[a] > to[a]) t[a] = from[a], ++a;
      if (a == g.d) break;
    }
  }
}

void makeDirectory(const std::string& path) {
  if (::mkdir(path.c_str(), 0755) != 0 && errno != EEXIST)
    throw std::runtime_error(path + ": cannot create the directory: " + std::strerror(errno));
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) throw std::runtime_error(path + ": not a directory");
}

// The generation of a manifest already in place whose header is sound, else 0.
uint64_t previousGeneration(const std::string& manifest) {
  std::ifstream in(manifest, std::ios::binary);
  fmt::AtlasHeader h{};
  if (!in.read(reinterpret_cast<char*>(&h), sizeof h)) return 0;
  const uint32_t crc = h.headerCrc;
  h.headerCrc = 0;
  if (std::memcmp(h.magic, fmt::kAtlasMagic, 8) != 0 || eodm::crc32c::compute(&h, sizeof h) != crc) return 0;
  return h.generation;
}

// Compiles and writes tile i, filling its record; frees its node list.
void compileTile(Tile& tile, const int64_t* t, int d, const std::string& tilesDir, const BuildOptions& build) {
  CompileOptions options;
  options.build = build;
  const AlignedBytes bytes = compile(tile.list, options);
  tile.list = NodeList{};
  const fmt::ContentHash hash = fmt::contentHash(bytes.data(), bytes.size());
  writeFileAtomically(tilesDir + "/" + fmt::toHex(hash) + ".eodm", bytes.data(), bytes.size());
  fmt::TileRecord& r = tile.record;
  for (int a = 0; a < d; ++a) r.index[a] = static_cast<uint32_t>(t[a]);
  r.flags = tile.hasOwn ? fmt::kTileHasObstacles : 0;
  r.hashLo = hash.lo, r.hashHi = hash.hi;
  r.byteSize = bytes.size();
  for (int a = 0; a < d && tile.hasOwn; ++a) r.ownLo[a] = tile.ownLo[a], r.ownHi[a] = tile.ownHi[a];
}

}  // namespace

int tileLevelsFor(double tileSize, double voxelSize, int levels) {
  if (!(tileSize > 0) || !std::isfinite(tileSize)) throw InputError("--tile-size must be a positive number of metres");
  const double voxels = tileSize / voxelSize;
  const int k = static_cast<int>(std::floor(std::log2(voxels) + 0.5));
  return std::min(std::max(k, 0), levels);
}

uint32_t haloVoxelsFor(double halo, double voxelSize, int levels) {
  if (!(halo >= 0) || !std::isfinite(halo)) throw InputError("--halo must be 0 or more metres");
  const double voxels = std::ceil(halo / voxelSize * (1 - 1e-12));  // 0.3 m of 0.1 m voxels is 3, not 4
  return static_cast<uint32_t>(std::min(voxels, std::ldexp(1.0, levels)));
}

AtlasResult buildAtlas(const NodeList& source, const std::string& dir, const AtlasBuildOptions& options) {
  checkNodeList(source);
  const TileGrid g = gridOf(source, options);
  std::vector<Tile> tiles(g.count);
  cut(source, g, tiles);

  makeDirectory(dir);
  const std::string tilesDir = dir + "/" + fmt::kTilesDirectory;
  makeDirectory(tilesDir);
  const std::string manifest = dir + "/" + fmt::kManifestName;
  const uint64_t generation = previousGeneration(manifest) + 1;

  const int jobs = std::max(1, std::min<int>(options.jobs, static_cast<int>(std::min<uint64_t>(g.count, 1024))));
  BuildOptions build = options.build;
  build.progress = nullptr;
  if (jobs > 1) build.threads = 1;  // the tiles are the parallelism
  std::atomic<uint64_t> next{0}, done{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex errorLock;
  auto work = [&](bool reports) {
    for (uint64_t i; !failed && (i = next++) < g.count;) {
      try {
        int64_t t[3];
        g.position(i, t);
        compileTile(tiles[i], t, g.d, tilesDir, build);
      } catch (...) {
        std::lock_guard<std::mutex> lock(errorLock);
        if (!error) error = std::current_exception();
        failed = true;
      }
      const uint64_t finished = ++done;
      if (reports && options.progress) options.progress(finished, g.count);
    }
  };
  std::vector<std::thread> workers;
  for (int j = 1; j < jobs; ++j) workers.emplace_back(work, false);
  work(true);
  for (std::thread& w : workers) w.join();
  if (error) std::rethrow_exception(error);

  AtlasResult result;
  fmt::AtlasHeader& h = result.header;
  h = fmt::AtlasHeader{};
  std::memcpy(h.magic, fmt::kAtlasMagic, 8);
  h.versionMajor = fmt::kAtlasVersionMajor;
  h.versionMinor = fmt::kAtlasVersionMinor;
  h.dimension = static_cast<uint8_t>(g.d);
  h.levels = static_cast<uint8_t>(source.levels);
  h.tileLevels = static_cast<uint8_t>(g.k);
  h.headerSize = fmt::kAtlasHeaderSize;
  h.recordSize = fmt::kTileRecordSize;
  h.fileSize = uint64_t{fmt::kAtlasHeaderSize} + g.count * fmt::kTileRecordSize;
  for (int a = 0; a < g.d; ++a) {
    h.origin[a] = source.origin[a];
    h.extentLo[a] = g.extentLo[a], h.extentHi[a] = g.extentHi[a];
    h.tileLo[a] = g.lo[a];
  }
  for (int a = 0; a < 3; ++a) h.tileDims[a] = g.dims[a];
  h.voxelSize = source.voxelSize;
  h.halo = static_cast<uint32_t>(g.halo);
  h.tileCount = static_cast<uint32_t>(g.count);
  h.generation = generation;
  std::set<std::pair<uint64_t, uint64_t>> files;
  for (const Tile& t : tiles) {
    result.records.push_back(t.record);
    if (files.insert({t.record.hashLo, t.record.hashHi}).second) result.tileBytes += t.record.byteSize;
  }
  result.distinctFiles = files.size();
  h.recordsCrc = eodm::crc32c::compute(result.records.data(), result.records.size() * sizeof(fmt::TileRecord));
  h.headerCrc = eodm::crc32c::compute(&h, sizeof h);

  std::vector<unsigned char> bytes(h.fileSize);
  std::memcpy(bytes.data(), &h, sizeof h);
  std::memcpy(bytes.data() + sizeof h, result.records.data(), result.records.size() * sizeof(fmt::TileRecord));
  writeFileAtomically(manifest, bytes.data(), bytes.size());
  return result;
}

}  // namespace eodmc
