// An atlas from a node list: the tile grid, each tile's digest and own bounds in one walk over
// the source, the tiles to compile (all of them for a build; for an update those whose digest
// the manifest does not already hold) cut, compiled in parallel (each deterministic, so the
// files are the same for any job count) and written by content hash, and the new generation's
// manifest published last.
#include "eodmc/atlas_builder.hpp"

#include <sys/stat.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <exception>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "atlas_build_steps.hpp"
#include "atlas_directory.hpp"
#include "atlas_tile_digest.hpp"
#include "atlas_tiling.hpp"
#include "compiled_map.hpp"
#include "map_file_io.hpp"
#include "eodm/atlas.hpp"
#include "eodm/content_hash.hpp"
#include "eodm/format.hpp"

namespace eodmc {

namespace fmt = eodm::format;

namespace {

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

}  // namespace

// A tile's record before its file is known: place, flags, own bounds and source digest.
fmt::TileRecord recordOf(const TileGrid& g, uint64_t i, const TileSummary& s) {
  fmt::TileRecord r{};
  int64_t t[3];
  g.position(i, t);
  for (int a = 0; a < g.d; ++a) r.index[a] = static_cast<uint32_t>(t[a]);
  r.flags = s.own.any ? fmt::kTileHasObstacles : 0;
  for (int a = 0; a < g.d && s.own.any; ++a) r.ownLo[a] = s.own.lo[a], r.ownHi[a] = s.own.hi[a];
  r.sourceLo = s.source.lo, r.sourceHi = s.source.hi;
  return r;
}

fmt::AtlasHeader headerOf(const NodeList& source, const TileGrid& g, uint64_t generation) {
  fmt::AtlasHeader h{};
  std::memcpy(h.magic, fmt::kAtlasMagic, 8);
  h.versionMajor = fmt::kAtlasVersionMajor;
  h.versionMinor = fmt::kAtlasVersionMinor;
  h.dimension = static_cast<uint8_t>(g.d);
  h.levels = static_cast<uint8_t>(source.levels);
  h.tileLevels = static_cast<uint8_t>(g.k);
  h.headerSize = fmt::kAtlasHeaderSize;
  h.recordSize = fmt::kTileRecordSize;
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
  return h;
}

bool fileHasSize(const std::string& path, uint64_t size) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && static_cast<uint64_t>(st.st_size) == size;
}

// A tile file already there under its name holds these bytes unless it was damaged: compared
// (the tile was just compiled, so this costs a read of one tile), and replaced if it differs.
bool holdsBytes(const std::string& path, const AlignedBytes& bytes) {
  if (!fileHasSize(path, bytes.size())) return false;
  try {
    const AlignedBytes there = readWholeFile(path);  // a regular file only, as every reader opens one
    return there.size() == bytes.size() && std::memcmp(there.data(), bytes.data(), bytes.size()) == 0;
  } catch (const std::exception&) {
    return false;  // unreadable, or no longer a regular file: replaced
  }
}

namespace {

// Compiles the tiles `wanted` marks, `jobs` at a time, writes each file (unless one of that
// name holds those bytes already) and fills its record's hash and size.
void compileTiles(const NodeList& source, const TileGrid& g, const std::vector<bool>& wanted, const std::string& dir,
                  const AtlasBuildOptions& options, std::vector<fmt::TileRecord>& records, AtlasResult& result) {
  std::vector<NodeList> lists = tileLists(source, g, wanted);
  std::vector<uint64_t> order;
  for (uint64_t i = 0; i < g.count; ++i)
    if (wanted[i]) order.push_back(i);
  const int jobs = std::max(1, std::min<int>(options.jobs, static_cast<int>(std::min<size_t>(order.size(), 1024))));
  BuildOptions build = options.build;
  build.progress = nullptr;
  if (jobs > 1) build.threads = 1;  // the tiles are the parallelism
  std::atomic<size_t> next{0}, done{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex lock;  // the error, the step callback and the counts of new files
  auto work = [&](bool reports) {
    for (size_t k; !failed && (k = next++) < order.size();) {
      try {
        const uint64_t i = order[k];
        CompileOptions tileOptions;
        tileOptions.build = build;
        const AlignedBytes bytes = compile(lists[i], tileOptions);
        lists[i] = NodeList{};
        const fmt::ContentHash hash = fmt::contentHash(bytes.data(), bytes.size());
        const std::string path = tilePath(dir, hash);
        const bool present = holdsBytes(path, bytes);
        if (!present) writeRegularFileAtomically(path, bytes.data(), bytes.size());
        records[i].hashLo = hash.lo, records[i].hashHi = hash.hi;
        records[i].byteSize = bytes.size();
        std::lock_guard<std::mutex> guard(lock);
        if (!present) ++result.newFiles, result.newBytes += bytes.size();
        if (options.step) options.step("tile");
      } catch (...) {
        std::lock_guard<std::mutex> guard(lock);
        if (!error) error = std::current_exception();
        failed = true;
      }
      const size_t finished = ++done;
      if (reports && options.progress) options.progress(finished, order.size());
    }
  };
  std::vector<std::thread> workers;
  for (int j = 1; j < jobs; ++j) workers.emplace_back(work, false);
  work(true);
  for (std::thread& w : workers) w.join();
  if (error) std::rethrow_exception(error);
  result.compiledTiles = order.size();
}

}  // namespace

uint64_t currentGeneration(const std::string& dir) {
  try {
    eodm::AtlasOptions quick;
    quick.checkTileHashes = false;
    return eodm::Atlas::open(dir, quick).generation();
  } catch (const eodm::Error&) {
    return 0;
  }
}

void countFiles(AtlasResult& result) {
  std::set<std::pair<uint64_t, uint64_t>> files;
  result.tileBytes = 0;
  for (const fmt::TileRecord& r : result.records)
    if (files.insert({r.hashLo, r.hashHi}).second) result.tileBytes += r.byteSize;
  result.distinctFiles = files.size();
}

namespace {

// Writes the tiles `wanted` marks and publishes generation `generation` of the atlas.
AtlasResult writeGeneration(const NodeList& source, const TileGrid& g, const std::vector<bool>& wanted,
                            std::vector<fmt::TileRecord> records, uint64_t generation, const std::string& dir,
                            const AtlasBuildOptions& options, AtlasResult result) {
  Clock::time_point start = Clock::now();
  compileTiles(source, g, wanted, dir, options, records, result);
  syncDirectory(dir + "/" + fmt::kTilesDirectory);
  if (options.step) options.step("tiles");
  result.compileSeconds = secondsSince(start);
  start = Clock::now();
  result.header = headerOf(source, g, generation);
  const std::vector<unsigned char> bytes = manifestBytes(result.header, records);
  std::memcpy(&result.header, bytes.data(), sizeof result.header);  // with its checksums
  publishManifest(dir, bytes, generation, options.step);
  result.publishSeconds = secondsSince(start);
  result.records = std::move(records);
  countFiles(result);
  return result;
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
  const TileGrid g = tileGridOf(source, options.tileLevels, options.halo);
  AtlasWriterLock lock(dir, true);
  const uint64_t current = currentGeneration(dir);
  removeDebris(dir, current);
  AtlasResult result;
  result.previousGeneration = current;
  const Clock::time_point start = Clock::now();
  const std::vector<TileSummary> summaries = summarizeTiles(source, g, options.build);
  std::vector<fmt::TileRecord> records(g.count);
  for (uint64_t i = 0; i < g.count; ++i) records[i] = recordOf(g, i, summaries[i]);
  result.digestSeconds = secondsSince(start);
  return writeGeneration(source, g, std::vector<bool>(g.count, true), std::move(records), nextGeneration(dir, current), dir,
                         options, std::move(result));
}

AtlasResult updateAtlas(const NodeList& source, const std::string& dir, const AtlasBuildOptions& options) {
  checkNodeList(source);
  struct stat st {};
  if (::stat(manifestPath(dir).c_str(), &st) != 0)
    throw std::runtime_error(dir + ": no atlas here (" + manifestPath(dir) + ": " + std::strerror(errno) +
                             "); make one with eodmc atlas build");
  AtlasWriterLock lock(dir, false);
  eodm::AtlasOptions quick;
  quick.checkTileHashes = false;
  const eodm::Atlas previous = eodm::Atlas::open(dir, quick);
  const fmt::AtlasHeader& old = previous.header();
  if (source.dimension != old.dimension || source.voxelSize != old.voxelSize) {
    std::ostringstream what;
    what << "the source is " << source.dimension << "D with voxels of " << source.voxelSize << ", the atlas " << dir << " "
         << int{old.dimension} << "D with voxels of " << old.voxelSize
         << ": an update keeps the atlas's dimension and voxels; build a new atlas instead";
    throw InputError(what.str());
  }
  removeDebris(dir, old.generation);

  AtlasResult result;
  result.previousGeneration = old.generation;
  const Clock::time_point start = Clock::now();
  const TileGrid g = tileGridOf(source, old.tileLevels, old.halo);
  const std::vector<TileSummary> summaries = summarizeTiles(source, g, options.build);
  // The digest covers the tile's place too: an equal digest is the same tile, wherever the
  // grid moved. Its file must still be there to be kept.
  std::map<std::pair<uint64_t, uint64_t>, size_t> byDigest;
  for (size_t i = 0; i < previous.tileCount(); ++i) byDigest.emplace(std::make_pair(previous.tile(i).sourceLo, previous.tile(i).sourceHi), i);
  std::vector<fmt::TileRecord> records(g.count);
  std::vector<bool> wanted(g.count, true);
  for (uint64_t i = 0; i < g.count; ++i) {
    records[i] = recordOf(g, i, summaries[i]);
    const auto it = byDigest.find({summaries[i].source.lo, summaries[i].source.hi});
    if (it == byDigest.end()) continue;
    const fmt::TileRecord& kept = previous.tile(it->second);
    if (!fileHasSize(previous.tilePath(it->second), kept.byteSize)) continue;
    records[i].hashLo = kept.hashLo, records[i].hashHi = kept.hashHi;
    records[i].byteSize = kept.byteSize;
    wanted[i] = false;
  }
  result.digestSeconds = secondsSince(start);
  // Nothing changed: the manifest would be the same but for its generation.
  // (A manifest is one flat mapping: its header, then its records.)
  const std::vector<unsigned char> same = manifestBytes(headerOf(source, g, old.generation), records);
  if (same.size() == old.fileSize && std::memcmp(same.data(), reinterpret_cast<const unsigned char*>(&old), same.size()) == 0) {
    result.published = false;
    result.header = old;
    result.records = std::move(records);
    countFiles(result);
    return result;
  }
  return writeGeneration(source, g, wanted, std::move(records), nextGeneration(dir, old.generation), dir, options,
                         std::move(result));
}

}  // namespace eodmc
