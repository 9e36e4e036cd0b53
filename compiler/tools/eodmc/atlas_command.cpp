// eodmc atlas: build an atlas (tiles plus a manifest, docs/atlas.md) from source maps, update it
// where its sources changed, print its manifest, answer sphere queries against it, and keep
// copies in step: what one lacks of another, copying a generation over, removing old ones.
//
//   eodmc atlas build SOURCE... -o DIR --tile-size METRES [--halo METRES] [--jobs N]
//   eodmc atlas plan CLOUD.pcd... -o PLAN --tile-size METRES [--halo METRES]
//   eodmc atlas build-tile PLAN I
//   eodmc atlas commit PLAN DIR
//   eodmc atlas update DIR SOURCE... [--jobs N]
//   eodmc atlas info DIR [--json]
//   eodmc atlas query DIR --in FILE [--closest] [--metric l1|euclidean]
//   eodmc atlas diff A B [--json]
//   eodmc atlas pull SRC DST
//   eodmc atlas gc DIR --keep N
#include <memory>
#include <string>
#include <vector>

#include "atlas_runs.hpp"
#include "command.hpp"

namespace eodmc::cli {

namespace {

class AtlasCommand : public Command {
 public:
  void addOptions(CLI::App& cmd) override {
    cmd.require_subcommand(1);
    build_ = cmd.add_subcommand("build", "Cut source maps into tiles and write the atlas DIR");
    addSources(*build_, b_, "the source maps, as eodmc build reads them (.lin, .bt/.ot, .map, .yaml), in one frame");
    addOutputFile(*build_, "-o,--output", b_.dir, "the atlas directory (created; its manifest replaced last, atomically)")->required();
    build_->add_option("--tile-size", b_.tileSize, "tile edge, world units (metres), rounded to a power of two voxels")
        ->required();
    build_->add_option("--halo", b_.halo, "how far each tile's map reaches beyond the tile, world units, rounded up to voxels")
        ->capture_default_str();
    addWriteOptions(*build_, b_);
    b_.maxMemory.add(*build_, "a hard cap on the memory the build uses (point clouds are built a tile at a time under it)");

    plan_ = cmd.add_subcommand("plan", "Cut point clouds into tile buckets on disk: the plan PLAN, whose tiles any engine builds");
    addSources(*plan_, p_, "the point clouds (.pcd), read as eodmc build reads them, as one cloud");
    addOutputFile(*plan_, "-o,--output", p_.dir, "the plan directory (must not exist; written whole or not at all)")->required();
    plan_->add_option("--tile-size", p_.tileSize, "tile edge, world units (metres), rounded to a power of two voxels")
        ->required();
    plan_->add_option("--halo", p_.halo, "how far each tile's map reaches beyond the tile, world units, rounded up to voxels")
        ->capture_default_str();
    addWriteOptions(*plan_, p_);
    p_.maxMemory.add(*plan_, "a hard cap on the memory the plan uses");

    buildTile_ = cmd.add_subcommand("build-tile", "Compile tile I of PLAN alone into PLAN/tiles (idempotent, atomic)");
    buildTile_->add_option("plan", tilePlan_, "the plan directory (eodmc atlas plan)")->required();
    buildTile_->add_option("tile", tile_, "the tile's index, 0 to the plan's tile count - 1")->required();
    tileMemory_.add(*buildTile_, "a hard cap on the memory the tile's build uses");
    buildTile_
        ->add_option("--threads", tileThreads_,
                     "encoding threads, 0: one per core (the file is the same for any count); an engine running one "
                     "task per core wants 1")
        ->check(CLI::Range(0, 1024))
        ->capture_default_str();
    buildTile_->add_flag("-q,--quiet", tileQuiet_, "print nothing");

    commit_ = cmd.add_subcommand("commit", "Publish PLAN's tiles as the next generation of the atlas DIR once all are built");
    addInputFile(*commit_, "plan", commitPlan_, "the plan directory, every tile built", FileKind::Directory)->required();
    addOutputFile(*commit_, "dir", commitDir_, "the atlas directory (created if missing; its manifest replaced last)")->required();
    commit_->add_flag("-q,--quiet", commitQuiet_, "print nothing");

    update_ = cmd.add_subcommand("update", "Recompile the tiles of DIR whose sources changed and publish a new generation");
    addOutputFile(*update_, "dir", u_.dir, "the atlas directory")->required();
    addSources(*update_, u_, "the atlas's source maps as they are now, read as eodmc atlas build reads them");
    addWriteOptions(*update_, u_);

    info_ = cmd.add_subcommand("info", "Print an atlas's manifest: its world, grid and tiles");
    info_->add_option("dir", infoDir_, "the atlas directory")->required();
    info_->add_flag("--json", json_, "as one JSON object");

    query_ = cmd.add_subcommand("query", "Sphere queries against an atlas, CSV out as eodmc query --in");
    addInputFile(*query_, "dir", q_.dir, "the atlas directory", FileKind::Directory)->required();
    addInputFile(*query_, "--in", q_.in, "file of spheres, 'x y r' (2D) or 'x y z r' (3D) per line; '-' for stdin",
                 FileKind::File)
        ->required();
    addOutputFile(*query_, "-o,--out", q_.out, "CSV output ('-': stdout)")->capture_default_str();
    query_->add_flag("--closest", q_.closest, "also the distance column");
    query_->add_option("--metric", q_.metric, "l1 or euclidean")->check(CLI::IsMember({"l1", "euclidean"}))->capture_default_str();

    diff_ = cmd.add_subcommand("diff", "List the tiles of B's generation that A lacks, and the bytes a pull from B to A ships");
    diff_->add_option("a", diffA_, "the atlas to bring up to date (may be missing: everything ships)")->required();
    diff_->add_option("b", diffB_, "the atlas whose current generation it should get")->required();
    diff_->add_flag("--json", diffJson_, "as one JSON object");

    pull_ = cmd.add_subcommand("pull", "Copy SRC's current generation into DST: the new tiles first, the manifest last");
    addInputFile(*pull_, "src", pullSrc_, "the atlas to copy from", FileKind::Directory)->required();
    addOutputFile(*pull_, "dst", pullDst_, "the atlas directory to bring to SRC's generation (created if missing)")->required();
    pull_->add_flag("-q,--quiet", pullQuiet_, "print no summary");

    gc_ = cmd.add_subcommand("gc", "Remove the generations past the newest N and the tiles no kept generation names");
    gc_->add_option("dir", gcDir_, "the atlas directory")->required();
    gc_->add_option("--keep", keep_, "generations to keep, the current one included")->check(CLI::Range(1, 1 << 30))->required();
    gc_->add_flag("-q,--quiet", gcQuiet_, "print no summary");
  }

  int run() override {
    if (build_->parsed()) return runAtlasBuild(b_);
    if (plan_->parsed()) return runAtlasPlan(p_);
    if (buildTile_->parsed()) return runAtlasBuildTile(tilePlan_, tile_, tileMemory_, tileThreads_, tileQuiet_);
    if (commit_->parsed()) return runAtlasCommit(commitPlan_, commitDir_, commitQuiet_);
    if (update_->parsed()) return runAtlasUpdate(u_);
    if (info_->parsed()) return runAtlasInfo(infoDir_, json_);
    if (query_->parsed()) return runAtlasQuery(q_);
    if (diff_->parsed()) return runAtlasDiff(diffA_, diffB_, diffJson_);
    if (pull_->parsed()) return runAtlasPull(pullSrc_, pullDst_, pullQuiet_);
    return runAtlasGc(gcDir_, keep_, gcQuiet_);
  }

 private:
  void addSources(CLI::App& cmd, AtlasWriteArgs& args, const std::string& help) {
    addInputFiles(cmd, "sources", args.sources, help, FileKind::SourceMap)->required();
  }

  void addWriteOptions(CLI::App& cmd, AtlasWriteArgs& args) {
    cmd.add_option("--jobs", args.jobs, "tiles compiled at once (the files are the same for any count)")
        ->check(CLI::Range(1, 1024))
        ->capture_default_str();
    cmd.add_option("--unknown", args.unknown, "OctoMap, ROS maps and point clouds: unmapped space is free or occupied")
        ->check(CLI::IsMember({"free", "occupied"}))
        ->capture_default_str();
    cmd.add_flag("-q,--quiet", args.quiet, "print neither the progress nor the summary");
    // The table's options that say how a source is read, as eodmc build takes them (reserved:
    // CLI11 keeps the address of each flag's value).
    args.reading.reserve(optionTable().size());
    for (const OptionSpec& s : optionTable())
      if (s.appliesTo != kEverySource && std::string(s.name) != "unknown") args.reading.emplace_back().add(cmd, s);
  }

  CLI::App *build_ = nullptr, *update_ = nullptr, *info_ = nullptr, *query_ = nullptr, *diff_ = nullptr, *pull_ = nullptr,
           *gc_ = nullptr;
  CLI::App *plan_ = nullptr, *buildTile_ = nullptr, *commit_ = nullptr;
  AtlasWriteArgs b_, u_, p_;
  std::string tilePlan_, commitPlan_, commitDir_;
  uint64_t tile_ = 0;
  MaxMemoryOption tileMemory_;
  int tileThreads_ = 0;
  bool tileQuiet_ = false, commitQuiet_ = false;
  std::string infoDir_;
  bool json_ = false;
  AtlasQueryArgs q_;
  std::string diffA_, diffB_, pullSrc_, pullDst_, gcDir_;
  bool diffJson_ = false, pullQuiet_ = false, gcQuiet_ = false;
  size_t keep_ = 0;
};

const Registration kAtlas{"atlas", "Build (also a tile at a time: plan, build-tile, commit), update, inspect, query and sync atlases: a large map as tiles plus a manifest (docs/atlas.md)",
                          [] { return std::make_unique<AtlasCommand>(); }};

}  // namespace

}  // namespace eodmc::cli
