// A planned atlas build (docs/atlas.md, "Planned builds"): point clouds cut into tiles on disk,
// so that each tile is compiled alone, by any engine, and the manifest written once all are.
//
//   PLAN/plan.txt          the sources (path, size, modification time), the world's frame, the
//                          grid, --min-points and each bucket's bytes; checksummed
//   PLAN/buckets/<i>.pts   tile i's bucket: every point whose voxel lies in tile i's reach (its
//                          own part grown by the halo), as three little-endian uint16 voxel
//                          coordinates in the frame; absent when no point lies there
//   PLAN/tiles/<h>.eodm    the tiles eodmc atlas build-tile compiled, by content hash
//   PLAN/records/<i>.rec   tile i's manifest record, written after its tile: tile i is built
//
// A bucket holds every point of each voxel in the tile's reach, so --min-points counts there
// are the whole cloud's. The plan is written to PLAN.tmp.* and renamed: complete or absent.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "atlas_directory.hpp"
#include "atlas_tiling.hpp"
#include "eodm/atlas_format.hpp"
#include "eodmc/atlas_builder.hpp"
#include "eodmc/compile_options.hpp"
#include "eodmc/node_list.hpp"

namespace eodmc {

// Bytes of one bucket record: three uint16 voxel coordinates.
inline constexpr size_t kBucketRecordBytes = 6;

struct PlanSource {
  std::string path;  // absolute
  uint64_t size = 0;
  int64_t modifiedNs = 0;
};

struct AtlasPlan {
  std::string dir;
  std::vector<PlanSource> sources;
  uint32_t minPoints = 1;
  NodeList frame;  // the world, as eodmc build reads the cloud, without its nodes
  int tileLevels = 0;
  uint32_t halo = 0;
  uint64_t points = 0;                    // point records in all buckets (a point in several reaches counts in each)
  std::map<uint64_t, uint64_t> buckets;   // tile -> its bucket's bytes, the non-empty ones
  TileGrid grid;                          // tileGridOf(frame, tileLevels, halo)

  std::string planFile() const { return dir + "/plan.txt"; }
  std::string bucketDir() const { return dir + "/buckets"; }
  std::string recordPath(uint64_t tile) const { return dir + "/records/" + std::to_string(tile) + ".rec"; }
};

// What makes the plan: how the clouds are read (CompileOptions: --resolution, --min-points,
// --margin, --bbox), the tile size and halo in metres, and the cap on memory (0: none).
struct AtlasPlanOptions {
  CompileOptions input;
  double tileSize = 0, halo = 0;
  uint64_t maxMemory = 0;
};

// Reads the clouds (twice, or three times with --min-points above 1: docs/atlas.md) and writes
// the plan to `dir`, which must not exist. Throws InputError for a cloud that makes no map,
// OptionError for options a plan cannot take (--free-space rays), std::runtime_error when a
// file cannot be written; leaves nothing under `dir` then.
AtlasPlan makeAtlasPlan(const std::vector<std::string>& sources, const std::string& dir, const AtlasPlanOptions& options);

// Reads PLAN/plan.txt. Throws InputError naming the file and line for a missing or damaged
// plan, and naming the source for one that changed since the plan was made.
AtlasPlan readAtlasPlan(const std::string& dir);

// Writes plan.txt (atomically, into a plan directory being made).
void writePlanFile(const AtlasPlan& plan);

// Each source's size and modification time now.
PlanSource planSourceOf(const std::string& path);

// Throws InputError naming the first source whose size or modification time is not the plan's.
void checkPlanSources(const AtlasPlan& plan);

// eodmc atlas build-tile: compiles tile `tile` from its bucket alone (memory: its voxels at
// ~64 bytes each, checked against maxMemory, and its map) and writes PLAN/tiles/<hash>.eodm
// unless a file of that name holds those bytes, then PLAN/records/<tile>.rec; both atomically,
// so that running it again, or after it was killed, gives the same files. `threads` as
// BuildOptions::threads. Throws InputError for a tile past the grid or a damaged bucket.
struct PlannedTile {
  eodm::format::TileRecord record{};
  std::string path;   // the tile's file
  bool written = false;  // false: a file of that name held those bytes already
};
PlannedTile buildPlannedTile(const AtlasPlan& plan, uint64_t tile, uint64_t maxMemory, int threads = 0);

// eodmc atlas commit: once every tile's record and file is in the plan, links (or copies) the
// tiles into DIR/tiles and publishes the next generation's manifest, as eodmc atlas build
// does. Throws InputError naming the first tile not built (and how many are not) otherwise,
// before anything is written to DIR.
AtlasResult commitAtlasPlan(const AtlasPlan& plan, const std::string& dir, const AtlasStep& step = {});

}  // namespace eodmc

namespace eodmc {

// eodmc atlas build of point clouds: a plan in DIR/plan.tmp.*, its tiles `jobs` at a time, the
// commit into DIR, the plan removed (also when a step fails). Memory: the plan's buffers, then
// `jobs` tiles at once; never the world.
AtlasResult buildAtlasFromClouds(const std::vector<std::string>& sources, const std::string& dir, const AtlasPlanOptions& options,
                                 int jobs, const std::function<void(size_t done, size_t total)>& progress = {});

}  // namespace eodmc
