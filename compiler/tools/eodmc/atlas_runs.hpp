// The subcommands of `eodmc atlas` (atlas_command.cpp parses them, docs/atlas.md describes
// them): what each is given and the function that runs it.
//   atlas_write_runs.cpp  build, update (they read sources and compile tiles)
//   atlas_plan_runs.cpp   plan, build-tile, commit (a point cloud's atlas a tile at a time)
//   atlas_read_runs.cpp   info, query
//   atlas_sync_runs.cpp   diff, pull, gc
#pragma once

#include <string>
#include <vector>

#include "eodmc/atlas_builder.hpp"
#include "eodmc/compile_options.hpp"
#include "max_memory_option.hpp"
#include "table_flag.hpp"

namespace eodmc::cli {

struct AtlasWriteArgs {
  std::vector<std::string> sources;
  std::string dir, unknown = "free";
  double tileSize = 0, halo = 0;  // build only
  int jobs = 1;
  bool quiet = false;
  std::vector<TableFlag> reading;  // how eodmc build reads the sources (--resolution for a cloud, ...)
  MaxMemoryOption maxMemory;       // build and plan
};
int runAtlasBuild(const AtlasWriteArgs& args);
int runAtlasUpdate(const AtlasWriteArgs& args);

// How the sources are read: --unknown and the table's reading flags, as eodmc build takes them.
CompileOptions readingOptions(const AtlasWriteArgs& args);
// Whether eodmc atlas build takes the sources through a plan (atlas_plan.hpp): point clouds
// only, without --free-space rays.
bool plannedBuild(const AtlasWriteArgs& args, const CompileOptions& reading);
int runPlannedAtlasBuild(const AtlasWriteArgs& args);
// eodmc atlas build's summary.
void printBuiltAtlas(const AtlasWriteArgs& args, const AtlasResult& result, double seconds);

int runAtlasPlan(const AtlasWriteArgs& args);
int runAtlasBuildTile(const std::string& plan, uint64_t tile, const MaxMemoryOption& maxMemory, int threads, bool quiet);
int runAtlasCommit(const std::string& plan, const std::string& dir, bool quiet);

int runAtlasInfo(const std::string& dir, bool json);

struct AtlasQueryArgs {
  std::string dir, in, out = "-", metric = "l1";
  bool closest = false;  // a distance column
};
int runAtlasQuery(const AtlasQueryArgs& args);

int runAtlasDiff(const std::string& a, const std::string& b, bool json);
int runAtlasPull(const std::string& src, const std::string& dst, bool quiet);
int runAtlasGc(const std::string& dir, size_t keep, bool quiet);

// "x,y[,z]" of the first d values.
template <class T>
std::string gridText(const T* v, int d) {
  std::string s;
  for (int a = 0; a < d; ++a) s += (a ? "," : "") + std::to_string(v[a]);
  return s;
}

}  // namespace eodmc::cli
