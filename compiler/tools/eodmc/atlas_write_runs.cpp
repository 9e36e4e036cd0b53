// eodmc atlas build and update: the sources read as eodmc build reads them, merged into one
// world, cut into tiles and compiled (all of them, or those whose source changed).
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "atlas_runs.hpp"
#include "atlas_sources.hpp"
#include "command.hpp"
#include "eodm/atlas_format.hpp"
#include "eodmc/atlas_builder.hpp"
#include "eodmc/eodmc.hpp"
#include "number_text.hpp"
#include "progress_line.hpp"

namespace eodmc::cli {

namespace {

namespace fmt = eodm::format;

std::string joined(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

NodeList readSources(const AtlasWriteArgs& o) {
  const CompileOptions input = readingOptions(o);
  std::vector<NodeList> lists;
  for (const std::string& s : o.sources) lists.push_back(readSource(s, input));
  return mergeSources(std::move(lists), o.sources);
}

AtlasBuildOptions writeOptions(const AtlasWriteArgs& o, ProgressLine& progress) {
  AtlasBuildOptions options;
  options.jobs = o.jobs;
  options.progress = [&progress](size_t done, size_t total) { progress.report("tiles", double(done) / double(total)); };
  return options;
}

}  // namespace

CompileOptions readingOptions(const AtlasWriteArgs& o) {
  CompileOptions input;  // the front door refuses --unknown for a source without unknown space
  if (o.unknown == "occupied") input.occupancy.unknown = UnknownSpace::Occupied;
  for (const TableFlag& f : o.reading) f.apply(input);
  return input;
}

int runAtlasBuild(const AtlasWriteArgs& o) {
  if (plannedBuild(o, readingOptions(o))) return runPlannedAtlasBuild(o);
  const Clock::time_point start = Clock::now();
  const NodeList source = readSources(o);
  ProgressLine progress("eodmc atlas build", !o.quiet);
  AtlasBuildOptions options = writeOptions(o, progress);
  options.tileLevels = tileLevelsFor(o.tileSize, source.voxelSize, source.levels);
  options.halo = haloVoxelsFor(o.halo, source.voxelSize, source.levels);
  const AtlasResult r = buildAtlas(source, o.dir, options);
  progress.clear();
  if (!o.quiet) printBuiltAtlas(o, r, secondsSince(start));
  return 0;
}

void printBuiltAtlas(const AtlasWriteArgs& o, const AtlasResult& r, double seconds) {
  const fmt::AtlasHeader& h = r.header;
  const double edge = std::ldexp(1.0, h.tileLevels);
  std::printf("built atlas %s from %s\n", o.dir.c_str(), joined(o.sources).c_str());
  std::printf("  tiles           %u (grid %s), %s voxels = %s per side\n", h.tileCount, gridText(h.tileDims, h.dimension).c_str(),
              shortest(edge).c_str(), shortest(edge * h.voxelSize).c_str());
  std::printf("  halo            %u voxels = %s\n", h.halo, shortest(h.halo * h.voxelSize).c_str());
  size_t empty = 0;
  for (const fmt::TileRecord& t : r.records) empty += !(t.flags & fmt::kTileHasObstacles);
  std::printf("  empty tiles     %zu (no obstacle of their own)\n", empty);
  std::printf("  files           %zu, %llu bytes\n", r.distinctFiles, static_cast<unsigned long long>(r.tileBytes));
  std::printf("  generation      %llu\n", static_cast<unsigned long long>(h.generation));
  std::printf("  time (s)        %.3f (%d jobs)\n", seconds, o.jobs);
}

int runAtlasUpdate(const AtlasWriteArgs& o) {
  const Clock::time_point start = Clock::now();
  const NodeList source = readSources(o);
  const double read = secondsSince(start);
  ProgressLine progress("eodmc atlas update", !o.quiet);
  const AtlasResult r = updateAtlas(source, o.dir, writeOptions(o, progress));
  progress.clear();
  if (o.quiet) return 0;
  const fmt::AtlasHeader& h = r.header;
  if (!r.published) {
    std::printf("atlas %s already holds %s: generation %llu stays (no tile changed)\n", o.dir.c_str(), joined(o.sources).c_str(),
                static_cast<unsigned long long>(h.generation));
  } else {
    std::printf("updated atlas %s from %s: generation %llu -> %llu\n", o.dir.c_str(), joined(o.sources).c_str(),
                static_cast<unsigned long long>(r.previousGeneration), static_cast<unsigned long long>(h.generation));
    std::printf("  tiles           %u (grid %s): %zu compiled, %zu kept\n", h.tileCount, gridText(h.tileDims, h.dimension).c_str(),
                r.compiledTiles, h.tileCount - r.compiledTiles);
    std::printf("  new files       %zu, %llu bytes\n", r.newFiles, static_cast<unsigned long long>(r.newBytes));
  }
  std::printf("  time (s)        %.3f (read %.3f, digests %.3f, tiles %.3f, publish %.3f; %d jobs)\n", secondsSince(start), read,
              r.digestSeconds, r.compileSeconds, r.publishSeconds, o.jobs);
  return 0;
}

}  // namespace eodmc::cli
