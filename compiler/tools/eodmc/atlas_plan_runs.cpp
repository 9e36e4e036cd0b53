// eodmc atlas plan, build-tile and commit (docs/atlas.md, "Planned builds"), and eodmc atlas
// build of point clouds, which runs the three in one process.
#include <cstdio>
#include <string>
#include <vector>

#include "atlas_plan.hpp"
#include "atlas_runs.hpp"
#include "command.hpp"
#include "eodmc/input_error.hpp"
#include "memory_watch.hpp"
#include "number_text.hpp"
#include "progress_line.hpp"

namespace eodmc::cli {

namespace {

bool endsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

AtlasPlanOptions planOptions(const AtlasWriteArgs& o) {
  AtlasPlanOptions options;
  options.input = readingOptions(o);
  options.tileSize = o.tileSize;
  options.halo = o.halo;
  options.maxMemory = o.maxMemory.bytes();
  options.input.maxMemory = options.maxMemory;
  return options;
}

}  // namespace

bool plannedBuild(const AtlasWriteArgs& o, const CompileOptions& reading) {
  if (reading.pointCloud.freeSpace == FreeSpace::Rays) return false;  // the whole world: read in memory
  for (const std::string& s : o.sources)
    if (!endsWith(s, ".pcd")) return false;
  return true;
}

int runPlannedAtlasBuild(const AtlasWriteArgs& o) {
  const Clock::time_point start = Clock::now();
  const AtlasPlanOptions options = planOptions(o);
  const MemoryWatch watch(options.maxMemory, o.sources[0]);
  ProgressLine progress("eodmc atlas build", !o.quiet);
  const AtlasResult r = buildAtlasFromClouds(o.sources, o.dir, options, o.jobs, [&progress](size_t done, size_t total) {
    progress.report("tiles", double(done) / double(total));
  });
  progress.clear();
  if (!o.quiet) printBuiltAtlas(o, r, secondsSince(start));
  return 0;
}

int runAtlasPlan(const AtlasWriteArgs& o) {
  const Clock::time_point start = Clock::now();
  const AtlasPlanOptions options = planOptions(o);
  const MemoryWatch watch(options.maxMemory, o.sources[0]);
  const AtlasPlan plan = makeAtlasPlan(o.sources, o.dir, options);
  if (o.quiet) return 0;
  const TileGrid& g = plan.grid;
  std::printf("planned atlas %s: %llu tiles (grid %s), %s voxels = %s per side, halo %u voxels\n", plan.dir.c_str(),
              static_cast<unsigned long long>(g.count), gridText(g.dims, g.d).c_str(), shortest(double(g.edge)).c_str(),
              shortest(double(g.edge) * plan.frame.voxelSize).c_str(), plan.halo);
  std::printf("  buckets         %zu non-empty, %llu point records\n", plan.buckets.size(),
              static_cast<unsigned long long>(plan.points));
  std::printf("  next            eodmc atlas build-tile %s I   (I = 0 .. %llu), then eodmc atlas commit %s DIR\n",
              plan.dir.c_str(), static_cast<unsigned long long>(g.count - 1), plan.dir.c_str());
  std::printf("  time (s)        %.3f\n", secondsSince(start));
  return 0;
}

int runAtlasBuildTile(const std::string& planDir, uint64_t tile, const MaxMemoryOption& maxMemory, int threads, bool quiet) {
  const AtlasPlan plan = readAtlasPlan(planDir);
  const uint64_t cap = maxMemory.bytes();
  const MemoryWatch watch(cap, plan.planFile());
  const PlannedTile t = buildPlannedTile(plan, tile, cap, threads);
  if (!quiet)
    std::printf("tile %llu: %s, %llu bytes%s\n", static_cast<unsigned long long>(tile), t.path.c_str(),
                static_cast<unsigned long long>(t.record.byteSize), t.written ? "" : " (already there)");
  return 0;
}

int runAtlasCommit(const std::string& planDir, const std::string& dir, bool quiet) {
  const Clock::time_point start = Clock::now();
  const AtlasPlan plan = readAtlasPlan(planDir);
  const AtlasResult r = commitAtlasPlan(plan, dir);
  if (quiet) return 0;
  std::printf("committed plan %s to atlas %s: generation %llu, %u tiles, %zu files (%zu new), %llu bytes\n", planDir.c_str(),
              dir.c_str(), static_cast<unsigned long long>(r.header.generation), r.header.tileCount, r.distinctFiles, r.newFiles,
              static_cast<unsigned long long>(r.tileBytes));
  std::printf("  time (s)        %.3f\n", secondsSince(start));
  return 0;
}

}  // namespace eodmc::cli
