// The steps after the plan (atlas_plan.hpp): a tile compiled from its bucket alone, and the
// commit that publishes the manifest once every tile is there.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstring>
#include <set>
#include <unordered_map>

#include "atlas_build_steps.hpp"
#include "atlas_plan.hpp"
#include "compiled_map.hpp"
#include "map_file_io.hpp"
#include "eodm/content_hash.hpp"
#include "eodm/morton.hpp"
#include "eodmc/eodmc.hpp"
#include "eodmc/input_error.hpp"
#include "memory_budget.hpp"
#include "point_cloud_input.hpp"
#include "tile_buckets.hpp"

namespace eodmc {

namespace fmt = eodm::format;

namespace {

// Tile i's node list as tileLists cuts it from the whole cloud's: the frame, the tile's
// extent, and the occupied voxels of its reach in Morton order.
NodeList tileList(const AtlasPlan& plan, uint64_t i, uint64_t maxMemory) {
  const TileGrid& g = plan.grid;
  int64_t t[3];
  g.position(i, t);
  NodeList list = plan.frame;
  Extent e;
  for (int a = 0; a < 3; ++a) e.lo[a] = g.extentLoOf(a, t[a]), e.hi[a] = g.extentHiOf(a, t[a]);
  list.extent = e;
  const auto bucket = plan.buckets.find(i);
  if (bucket == plan.buckets.end()) return list;
  const std::string path = bucketPath(plan.bucketDir(), i);
  const uint64_t voxelLimit = maxMemory ? maxMemory / kBytesPerCloudVoxel : UINT64_MAX;
  std::unordered_map<uint64_t, uint32_t> counts;
  readBucket(path, kBucketRecordBytes, bucket->second, [&](const unsigned char* record, uint64_t byte) {
    uint32_t v[3];
    for (int a = 0; a < 3; ++a) {
      v[a] = uint32_t{record[2 * a]} | uint32_t{record[2 * a + 1]} << 8;
      if (v[a] < g.reachLo(a, t[a]) || v[a] >= g.reachHi(a, t[a]))
        throw InputError(path + ": byte " + std::to_string(byte) + ": a point outside tile " + std::to_string(i) +
                         "'s reach: the bucket is damaged; make the plan again");
    }
    uint32_t& c = counts[eodm::morton::encode<3>(v)];
    if (c < UINT32_MAX) ++c;
    if (counts.size() > voxelLimit)
      throw InputError(path + ": tile " + std::to_string(i) + "'s part of the cloud fills more than " +
                       std::to_string(voxelLimit) + " voxels, which at ~" + std::to_string(kBytesPerCloudVoxel) +
                       " bytes each need more than --max-memory " + formatBytes(maxMemory) +
                       "; plan with a smaller --tile-size or give a larger --max-memory");
  });
  std::vector<uint64_t> codes;
  for (const auto& [code, c] : counts)
    if (c >= plan.minPoints) codes.push_back(code);
  counts = {};
  std::sort(codes.begin(), codes.end());
  checkMemoryBudget(path, codes.size(), "black nodes", maxMemory);
  list.nodes.reserve(codes.size());
  for (const uint64_t code : codes) list.nodes.push_back({code, list.levels});
  return list;
}

// Through the one rule for files read (map_file_io.hpp, readWholeFile): a FIFO or device put
// in the plan is refused, naming it, never waited on.
std::vector<unsigned char> readWhole(const std::string& path) {
  const AlignedBytes bytes = readWholeFile(path);
  return std::vector<unsigned char>(bytes.data(), bytes.data() + bytes.size());
}

// Tile i's record as build-tile wrote it, checked against the grid and its tile file.
std::optional<fmt::TileRecord> builtRecord(const AtlasPlan& plan, uint64_t i) {
  const std::string path = plan.recordPath(i);
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return std::nullopt;
  const std::vector<unsigned char> bytes = readWhole(path);
  fmt::TileRecord r{};
  if (bytes.size() != sizeof r)
    throw InputError(path + ": " + std::to_string(bytes.size()) + " bytes, not a tile record's " + std::to_string(sizeof r) +
                     ": damaged; run eodmc atlas build-tile " + plan.dir + " " + std::to_string(i) + " again");
  std::memcpy(&r, bytes.data(), sizeof r);
  int64_t t[3];
  plan.grid.position(i, t);
  bool same = true;
  for (int a = 0; a < plan.grid.d; ++a) same &= r.index[a] == t[a];
  const std::string tile = tilePath(plan.dir, {r.hashLo, r.hashHi});
  bool sound = same && fileHasSize(tile, r.byteSize);
  if (sound) {  // its bytes are those its name and record say: the runtime would refuse it otherwise
    const std::vector<unsigned char> bytes = readWhole(tile);
    sound = bytes.size() == r.byteSize && fmt::contentHash(bytes.data(), bytes.size()) == fmt::ContentHash{r.hashLo, r.hashHi};
  }
  if (!sound)
    throw InputError(path + ": its tile " + tile + " is missing or damaged; run eodmc atlas build-tile " + plan.dir + " " +
                     std::to_string(i) + " again");
  return r;
}

// The tile file into DIR/tiles under its name: a hard link (the file is complete, so the name
// appears whole), else an atomic copy; a file of that name holding other bytes is replaced.
bool placeTile(const std::string& from, const std::string& to) {
  struct stat st {};
  if (::stat(to.c_str(), &st) == 0) {
    if (readWhole(to) == readWhole(from)) return false;
  } else if (::link(from.c_str(), to.c_str()) == 0) {
    return true;
  }
  const std::vector<unsigned char> bytes = readWhole(from);
  writeRegularFileAtomically(to, bytes.data(), bytes.size());
  return true;
}

}  // namespace

void checkPlanSources(const AtlasPlan& plan) {
  for (const PlanSource& s : plan.sources) {
    struct stat st {};
    if (::stat(s.path.c_str(), &st) != 0)
      throw InputError(s.path + ": the plan " + plan.dir + "'s source cannot be read: " + std::strerror(errno));
    const PlanSource now = planSourceOf(s.path);
    if (now.size != s.size || now.modifiedNs != s.modifiedNs)
      throw InputError(s.path + ": changed since the plan " + plan.dir + " was made (its size or modification time): make "
                       "the plan again");
  }
}

PlannedTile buildPlannedTile(const AtlasPlan& plan, uint64_t i, uint64_t maxMemory, int threads) {
  if (i >= plan.grid.count)
    throw InputError(plan.dir + ": no tile " + std::to_string(i) + ": the plan has " + std::to_string(plan.grid.count) +
                     " tiles, 0 to " + std::to_string(plan.grid.count - 1));
  checkPlanSources(plan);
  const NodeList list = tileList(plan, i, maxMemory);
  CompileOptions options;
  options.build.threads = threads;
  options.build.progress = nullptr;
  PlannedTile out;
  out.record = recordOf(plan.grid, i, summarizeTile(list, plan.grid, i, options.build));
  const AlignedBytes bytes = compile(list, options);
  const fmt::ContentHash hash = fmt::contentHash(bytes.data(), bytes.size());
  out.path = tilePath(plan.dir, hash);
  out.written = !holdsBytes(out.path, bytes);
  if (out.written) writeRegularFileAtomically(out.path, bytes.data(), bytes.size());
  out.record.hashLo = hash.lo, out.record.hashHi = hash.hi;
  out.record.byteSize = bytes.size();
  writeRegularFileAtomically(plan.recordPath(i), reinterpret_cast<const unsigned char*>(&out.record), sizeof out.record);
  return out;
}

AtlasResult commitAtlasPlan(const AtlasPlan& plan, const std::string& dir, const AtlasStep& step) {
  checkPlanSources(plan);
  std::vector<fmt::TileRecord> records(plan.grid.count);
  uint64_t missing = 0, first = 0;
  for (uint64_t i = 0; i < plan.grid.count; ++i) {
    const std::optional<fmt::TileRecord> r = builtRecord(plan, i);
    if (!r && missing++ == 0) first = i;
    if (r) records[i] = *r;
  }
  if (missing)
    throw InputError(plan.recordPath(first) + ": tile " + std::to_string(first) + " is not built (" + std::to_string(missing) +
                     " of " + std::to_string(plan.grid.count) + " tiles are not): run eodmc atlas build-tile " + plan.dir + " " +
                     std::to_string(first) + " first; nothing was written to " + dir);
  AtlasWriterLock lock(dir, true);
  const uint64_t current = currentGeneration(dir);
  removeDebris(dir, current);
  AtlasResult result;
  result.previousGeneration = current;
  std::set<std::pair<uint64_t, uint64_t>> placed;
  for (const fmt::TileRecord& r : records) {
    if (!placed.insert({r.hashLo, r.hashHi}).second) continue;
    if (placeTile(tilePath(plan.dir, {r.hashLo, r.hashHi}), tilePath(dir, {r.hashLo, r.hashHi})))
      ++result.newFiles, result.newBytes += r.byteSize;
    if (step) step("tile");
  }
  result.compiledTiles = records.size();
  syncDirectory(dir + "/" + fmt::kTilesDirectory);
  if (step) step("tiles");
  const uint64_t generation = nextGeneration(dir, current);
  result.header = headerOf(plan.frame, plan.grid, generation);
  const std::vector<unsigned char> bytes = manifestBytes(result.header, records);
  std::memcpy(&result.header, bytes.data(), sizeof result.header);
  publishManifest(dir, bytes, generation, step);
  result.records = std::move(records);
  countFiles(result);
  return result;
}

}  // namespace eodmc
