// eodmc atlas: build an atlas (tiles plus a manifest, docs/atlas.md) from a source map, print its
// manifest, or answer sphere queries against it.
//
//   eodmc atlas build SOURCE -o DIR --tile-size METRES --halo METRES [--jobs N]
//   eodmc atlas info DIR [--json]
//   eodmc atlas query DIR --in FILE [--closest] [--metric l1|euclidean]
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "command.hpp"
#include "eodm/atlas.hpp"
#include "eodm/atlas_format.hpp"
#include "eodm/content_hash.hpp"
#include "eodmc/atlas_builder.hpp"
#include "eodmc/eodmc.hpp"
#include "number_text.hpp"
#include "output_file.hpp"
#include "progress_line.hpp"
#include "query_input.hpp"
#include "table_flag.hpp"

namespace eodmc::cli {

namespace {

namespace fmt = eodm::format;

std::string grid(const uint32_t* v, int d) {
  std::string s;
  for (int a = 0; a < d; ++a) s += (a ? "," : "") + std::to_string(v[a]);
  return s;
}

struct BuildArgs {
  std::string source, dir, unknown = "free";
  double tileSize = 0, halo = 0;
  int jobs = 1;
  bool quiet = false;
  std::vector<TableFlag> reading;  // how eodmc build reads the source (--resolution for a cloud, ...)
};

int runBuild(const BuildArgs& o) {
  const Clock::time_point start = Clock::now();
  CompileOptions input;  // the front door refuses --unknown for a source without unknown space
  if (o.unknown == "occupied") input.occupancy.unknown = UnknownSpace::Occupied;
  for (const TableFlag& f : o.reading) f.apply(input);
  const NodeList source = readSource(o.source, input);
  AtlasBuildOptions options;
  options.tileLevels = tileLevelsFor(o.tileSize, source.voxelSize, source.levels);
  options.halo = haloVoxelsFor(o.halo, source.voxelSize, source.levels);
  options.jobs = o.jobs;
  ProgressLine progress("eodmc atlas build", !o.quiet);
  options.progress = [&progress](size_t done, size_t total) { progress.report("tiles", double(done) / double(total)); };
  const AtlasResult r = buildAtlas(source, o.dir, options);
  progress.clear();
  if (o.quiet) return 0;
  const fmt::AtlasHeader& h = r.header;
  const double edge = std::ldexp(1.0, h.tileLevels);
  std::printf("built atlas %s from %s\n", o.dir.c_str(), o.source.c_str());
  std::printf("  tiles           %u (grid %s), %s voxels = %s per side\n", h.tileCount, grid(h.tileDims, h.dimension).c_str(),
              shortest(edge).c_str(), shortest(edge * h.voxelSize).c_str());
  std::printf("  halo            %u voxels = %s\n", h.halo, shortest(h.halo * h.voxelSize).c_str());
  size_t empty = 0;
  for (const fmt::TileRecord& t : r.records) empty += !(t.flags & fmt::kTileHasObstacles);
  std::printf("  empty tiles     %zu (no obstacle of their own)\n", empty);
  std::printf("  files           %zu, %llu bytes\n", r.distinctFiles, static_cast<unsigned long long>(r.tileBytes));
  std::printf("  generation      %llu\n", static_cast<unsigned long long>(h.generation));
  std::printf("  time (s)        %.3f (%d jobs)\n", secondsSince(start), o.jobs);
  return 0;
}

int runInfo(const std::string& dir, bool json) {
  const eodm::Atlas atlas = eodm::Atlas::open(dir);
  const fmt::AtlasHeader& h = atlas.header();
  const int d = h.dimension;
  auto vec = [d](const auto* v) {
    std::string s;
    for (int a = 0; a < d; ++a) s += (a ? ", " : "") + shortest(static_cast<double>(v[a]));
    return s;
  };
  if (json) {
    std::printf("{\"version\": \"%u.%u\", \"dimension\": %d, \"levels\": %u, \"origin\": [%s], \"voxelSize\": %s,\n",
                h.versionMajor, h.versionMinor, d, h.levels, vec(h.origin).c_str(), shortest(h.voxelSize).c_str());
    std::printf(" \"extentLo\": [%s], \"extentHi\": [%s], \"tileLevels\": %u, \"halo\": %u, \"tileLo\": [%s], "
                "\"tileDims\": [%s], \"generation\": %llu,\n \"tiles\": [",
                vec(h.extentLo).c_str(), vec(h.extentHi).c_str(), h.tileLevels, h.halo, vec(h.tileLo).c_str(),
                vec(h.tileDims).c_str(), static_cast<unsigned long long>(h.generation));
    for (size_t i = 0; i < atlas.tileCount(); ++i) {
      const fmt::TileRecord& t = atlas.tile(i);
      std::printf("%s\n  {\"index\": [%s], \"file\": \"tiles/%s.eodm\", \"bytes\": %llu", i ? "," : "", vec(t.index).c_str(),
                  fmt::toHex({t.hashLo, t.hashHi}).c_str(), static_cast<unsigned long long>(t.byteSize));
      if (t.flags & fmt::kTileHasObstacles) std::printf(", \"ownLo\": [%s], \"ownHi\": [%s]", vec(t.ownLo).c_str(), vec(t.ownHi).c_str());
      std::printf("}");
    }
    std::printf("]}\n");
    return 0;
  }
  std::printf("atlas %s (manifest version %u.%u, generation %llu)\n", dir.c_str(), h.versionMajor, h.versionMinor,
              static_cast<unsigned long long>(h.generation));
  std::printf("  dimension       %d\n  levels          %u\n", d, h.levels);
  std::printf("  origin          %s\n  voxel size      %s\n", vec(h.origin).c_str(), shortest(h.voxelSize).c_str());
  std::printf("  extent          [%s] .. [%s] voxels\n", vec(h.extentLo).c_str(), vec(h.extentHi).c_str());
  std::printf("  tiles           %u of %s voxels (grid %s from %s), halo %u voxels\n", h.tileCount,
              shortest(std::ldexp(1.0, h.tileLevels)).c_str(), grid(h.tileDims, d).c_str(), grid(h.tileLo, d).c_str(), h.halo);
  std::printf("  %-12s %-43s %12s  %s\n", "tile", "file", "bytes", "own obstacles (voxels)");
  for (size_t i = 0; i < atlas.tileCount(); ++i) {
    const fmt::TileRecord& t = atlas.tile(i);
    const std::string own = t.flags & fmt::kTileHasObstacles ? "[" + vec(t.ownLo) + "] .. [" + vec(t.ownHi) + "]" : "none";
    std::printf("  %-12s tiles/%s.eodm %12llu  %s\n", grid(t.index, d).c_str(), fmt::toHex({t.hashLo, t.hashHi}).c_str(),
                static_cast<unsigned long long>(t.byteSize), own.c_str());
  }
  return 0;
}

struct QueryArgs {
  std::string dir, in, out = "-", metric = "l1";
  bool closest = false;
};

// The CSV of `eodmc query --in`: x,y[,z],r,status and, with --closest, the distance.
int runQuery(const QueryArgs& o) {
  const eodm::Atlas atlas = eodm::Atlas::open(o.dir);
  const int d = atlas.dimension();
  const std::vector<Sphere> spheres = readSphereFile(o.in, d);  // all of it before any output
  const eodm::Metric metric = o.metric == "euclidean" ? eodm::Metric::Euclidean : eodm::Metric::L1;
  std::vector<std::string> rows;
  rows.reserve(spheres.size());
  unsigned long long collisions = 0, outside = 0;
  for (const Sphere& s : spheres) {  // every answer before the output: a damaged tile leaves none
    const eodm::Status status = atlas.check(s.p, s.r, metric);
    collisions += status == eodm::Status::Collision;
    outside += status == eodm::Status::Outside;
    std::string row;
    for (int a = 0; a < d; ++a) row += shortest(s.p[a]) + ",";
    row += shortest(s.r) + "," + eodm::toString(status);
    if (o.closest) row += "," + distanceText(atlas.distance(s.p, metric));
    rows.push_back(row + "\n");
  }
  Output out(o.out);
  std::fputs(d == 2 ? "x,y,r,status" : "x,y,z,r,status", out.get());
  std::fputs(o.closest ? ",distance\n" : "\n", out.get());
  for (const std::string& row : rows) std::fwrite(row.data(), 1, row.size(), out.get());
  out.commit();
  std::fprintf(stderr, "%zu queries, %llu collisions, %llu outside; %zu of %zu tiles mapped\n", spheres.size(), collisions,
               outside, atlas.mappedTiles(), atlas.tileCount());
  return 0;
}

class AtlasCommand : public Command {
 public:
  void addOptions(CLI::App& cmd) override {
    cmd.require_subcommand(1);
    build_ = cmd.add_subcommand("build", "Cut a source map into tiles and write the atlas DIR");
    addInputFile(*build_, "source", b_.source, "the source map, as eodmc build reads it (.lin, .bt/.ot, .map, .yaml, .pcd)",
                 FileKind::SourceMap)
        ->required();
    build_->add_option("-o,--output", b_.dir, "the atlas directory (created; its manifest replaced last, atomically)")->required();
    build_->add_option("--tile-size", b_.tileSize, "tile edge, world units (metres), rounded to a power of two voxels")
        ->required();
    build_->add_option("--halo", b_.halo, "how far each tile's map reaches beyond the tile, world units, rounded up to voxels")
        ->capture_default_str();
    build_->add_option("--jobs", b_.jobs, "tiles compiled at once (the files are the same for any count)")
        ->check(CLI::Range(1, 1024))
        ->capture_default_str();
    build_->add_option("--unknown", b_.unknown, "OctoMap, ROS maps and point clouds: unmapped space is free or occupied")
        ->check(CLI::IsMember({"free", "occupied"}))
        ->capture_default_str();
    build_->add_flag("-q,--quiet", b_.quiet, "print neither the progress nor the summary");
    // The table's options that say how a source is read, as eodmc build takes them (reserved:
    // CLI11 keeps the address of each flag's value).
    b_.reading.reserve(optionTable().size());
    for (const OptionSpec& s : optionTable())
      if (s.appliesTo != kEverySource && std::string(s.name) != "unknown") b_.reading.emplace_back().add(*build_, s);

    info_ = cmd.add_subcommand("info", "Print an atlas's manifest: its world, grid and tiles");
    info_->add_option("dir", infoDir_, "the atlas directory")->required();
    info_->add_flag("--json", json_, "as one JSON object");

    query_ = cmd.add_subcommand("query", "Sphere queries against an atlas, CSV out as eodmc query --in");
    query_->add_option("dir", q_.dir, "the atlas directory")->required();
    addInputFile(*query_, "--in", q_.in, "file of spheres, 'x y r' (2D) or 'x y z r' (3D) per line; '-' for stdin",
                 FileKind::File)
        ->required();
    query_->add_option("-o,--out", q_.out, "CSV output ('-': stdout)")->capture_default_str();
    query_->add_flag("--closest", q_.closest, "also the distance column");
    query_->add_option("--metric", q_.metric, "l1 or euclidean")->check(CLI::IsMember({"l1", "euclidean"}))->capture_default_str();
  }

  int run() override {
    if (build_->parsed()) return runBuild(b_);
    if (info_->parsed()) return runInfo(infoDir_, json_);
    return runQuery(q_);
  }

 private:
  CLI::App *build_ = nullptr, *info_ = nullptr, *query_ = nullptr;
  BuildArgs b_;
  std::string infoDir_;
  bool json_ = false;
  QueryArgs q_;
};

const Registration kAtlas{"atlas", "Build, inspect and query an atlas: a large map as tiles plus a manifest (docs/atlas.md)",
                          [] { return std::make_unique<AtlasCommand>(); }};

}  // namespace

}  // namespace eodmc::cli
