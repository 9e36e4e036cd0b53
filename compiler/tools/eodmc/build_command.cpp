// eodmc build: compile a map into a .eodm file and print what was built.
#include <array>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "command.hpp"
#include "number_text.hpp"
#include "max_memory_option.hpp"
#include "progress_line.hpp"
#include "eodmc/map_file_io.hpp"
#include "eodmc/eodm_builder.hpp"
#include "eodmc/compiled_map.hpp"
#include "eodmc/map_input.hpp"
#include "eodmc/memory_budget.hpp"
#include "eodmc/memory_watch.hpp"

namespace eodmc::cli {

namespace {

struct BuildTimes {
  double read = 0, write = 0, total = 0;
};

class BuildCommand : public Command {
 public:
  void addOptions(CLI::App& cmd) override {
    addInputFile(cmd, "input", input_,
                 "the map: a .lin octree list or a MovingAI .map grid (voxel units), an OctoMap .bt/.ot file or a ROS "
                 "map_server .yaml (world units)",
                 FileKind::SourceMap)
        ->required();
    cmd.add_option("-o,--output", output_, "the .eodm file to write (replaced atomically)")->required();
    linOnly_.push_back(cmd.add_option("--level-convention", convention_,
                                      ".lin: how a node line's second number counts: depth from the root (thesis "
                                      "files) or height from the leaves")
                           ->check(CLI::IsMember({"depth", "height"}))
                           ->capture_default_str());
    voxelUnitsOnly_.push_back(cmd.add_option("--resolution", resolution_,
                                             ".lin and MovingAI maps: world units per voxel (default 1: voxels, or a .lin's eodm-world line)"));
    voxelUnitsOnly_.push_back(cmd.add_option("--origin", origin_,
                                             ".lin and MovingAI maps: the world coordinates of voxel corner 0, as "
                                             "X,Y or X,Y,Z (default 0, or a .lin's eodm-world line)")
                                  ->delimiter(',')
                                  ->expected(2, 3));
    cmd.add_option("--max-list-length", options_.maxListLength,
                   "white leaves whose candidate list has at most this many obstacle boxes store the list, the "
                   "others face functions; 0 stores face functions everywhere")
        ->capture_default_str();
    cmd.add_option("--max-long-list-length", options_.maxLongListLength,
                   "a white leaf that no split turns into short lists may keep a list of up to this many boxes "
                   "before it falls back to face functions")
        ->capture_default_str();
    octomapOnly_.push_back(cmd.add_option("--unknown", unknown_,
                                          "OctoMap and ROS maps: unmapped space (OctoMap's missing nodes, a ROS map's "
                                          "unknown pixels) is free, or occupied (the conservative choice: every "
                                          "unmapped node in the crop is an obstacle)")
                               ->check(CLI::IsMember({"free", "occupied"}))
                               ->capture_default_str());
    octomapOnly_.push_back(cmd.add_option("--occupied-threshold", threshold_,
                                          "OctoMap: a leaf is occupied when its probability is >= P (default: "
                                          "the tree's own threshold)")
                               ->check(CLI::Range(0.0, 1.0)));
    margin_ = cmd.add_option("--margin", occupancy().margin,
                             "OctoMap: free voxels around the occupied leaves' bounding box (not with --bbox)")
                  ->capture_default_str();
    octomapOnly_.push_back(margin_);
    octomapOnly_.push_back(cmd.add_option("--bbox", bbox_,
                                          "OctoMap: crop to this box instead of the margin, world units (metres): "
                                          "xmin ymin zmin xmax ymax zmax")
                               ->expected(6)
                               ->allow_extra_args(false));
    cmd.add_flag("--zstd", zstd_, "write the map packed with zstd (eodmc unpack restores the .eodm)");
    cmd.add_option("--threads", options_.threads,
                   "worker threads for the encoding, 0: one per core (the file is the same for any count)")
        ->check(CLI::Range(0, 1024))
        ->capture_default_str();
    cmd.add_flag("-q,--quiet", quiet_, "print neither the progress (shown on a terminal) nor the summary");
    maxMemory_.add(cmd,
                   "a hard cap on the build's memory: refused up front when estimated (~1 KiB per input node) "
                   "to need more, stopped when its measured use passes it");
  }

  int run() override {
    const Clock::time_point start = Clock::now();
    BuildTimes t;
    const InputFormat format = inputFormatOf(input_);
    checkOptionsApply(format);
    inputOptions_.convention = convention_ == "height" ? LevelConvention::Height : LevelConvention::Depth;
    occupancy().unknown = unknown_ == "occupied" ? UnknownSpace::Occupied : UnknownSpace::Free;
    if (!bbox_.empty()) occupancy().bbox = std::array<double, 6>{bbox_[0], bbox_[1], bbox_[2], bbox_[3], bbox_[4], bbox_[5]};
    if (threshold_ >= 0) occupancy().occupiedThreshold = threshold_;
    inputOptions_.maxMemory = maxMemory_.bytes();
    const MemoryWatch watch(inputOptions_.maxMemory, input_);  // the hard cap, on measured use
    if (voxelUnitsOnly_[0]->count() > 0) inputOptions_.resolution = resolution_;
    if (voxelUnitsOnly_[1]->count() > 0)
      inputOptions_.origin = std::array<double, 3>{origin_[0], origin_[1], origin_.size() > 2 ? origin_[2] : 0.0};
    const MapInput input = readMapInput(input_, format, inputOptions_);
    checkOriginFits(input.list);
    t.read = secondsSince(start);

    BuildStats stats;
    ProgressLine progress("eodmc build", !quiet_);
    options_.progress = [&progress](const char* stage, double fraction) { progress.report(stage, fraction); };
    const CompiledMap image = buildEodm(input.list, &stats, options_);
    progress.report("writing", 0.0);

    const Clock::time_point writeStart = Clock::now();
    const size_t bytes = writeMapFile(output_, image, zstd_);
    t.write = secondsSince(writeStart);
    t.total = secondsSince(start);
    progress.clear();
    if (quiet_) return 0;
    printSummary(input, image, stats, bytes, t);
    if (zstd_) std::printf("  packed (zstd)   %s\n", output_.c_str());
    return 0;
  }

 private:
  OccupancyOptions& occupancy() { return inputOptions_.occupancy; }

  // An option of another input format would be silently ignored: refuse it instead.
  void checkOptionsApply(InputFormat format) const {
    std::vector<const CLI::Option*> foreign;
    if (format != InputFormat::Lin) foreign.insert(foreign.end(), linOnly_.begin(), linOnly_.end());
    if (format != InputFormat::Lin && format != InputFormat::MovingAi)
      foreign.insert(foreign.end(), voxelUnitsOnly_.begin(), voxelUnitsOnly_.end());
    for (const CLI::Option* o : octomapOnly_)  // --unknown also decides ROS maps' unknown pixels
      if (format != InputFormat::Octomap && !(format == InputFormat::RosMap && o->get_name() == "--unknown"))
        foreign.push_back(o);
    for (const CLI::Option* o : foreign)
      if (o->count() > 0)
        throw std::runtime_error(o->get_name() + " does not apply to " + inputFormatName(format) + " input " + input_);
    if (!bbox_.empty() && margin_->count() > 0)
      throw std::runtime_error(input_ + ": --margin pads the default crop, which --bbox replaces: give one of them");
  }

  // A z for a 2D map would be dropped without a word: refuse it (known only once a .lin is read).
  void checkOriginFits(const NodeList& list) const {
    if (list.dimension == 2 && origin_.size() == 3)
      throw std::runtime_error("--origin X,Y,Z: " + input_ + " is a 2D map, give X,Y");
  }

  void printSummary(const MapInput& input, const CompiledMap& image, const BuildStats& stats, size_t fileBytes,
                    const BuildTimes& t) const {
    const long edge = 1L << image.levels;
    std::printf("built %s from %s\n", output_.c_str(), input_.c_str());
    for (const SummaryLine& line : input.notes) std::printf("  %-15s %s\n", line.label.c_str(), line.value.c_str());
    std::printf("  dimension       %d\n", image.dimension);
    std::printf("  levels          %d (%ld^%d voxels)\n", image.levels, edge, image.dimension);
    std::printf("  origin         ");
    for (int a = 0; a < image.dimension; ++a) std::printf(" %s", shortest(image.origin[a]).c_str());
    std::printf("\n  voxel size      %s\n", shortest(image.voxelSize).c_str());
    std::printf("  leaves          %llu (white %llu, black %llu)\n",
                static_cast<unsigned long long>(image.whiteCount() + image.blackCount),
                static_cast<unsigned long long>(image.whiteCount()),
                static_cast<unsigned long long>(image.blackCount));
    std::printf("  obstacle boxes  %llu\n", static_cast<unsigned long long>(stats.obstacleBoxes));
    std::printf("  nodes           %llu (%llu bricks of 64 voxels)\n", static_cast<unsigned long long>(image.nodes.size()),
                static_cast<unsigned long long>(stats.bricks));
    std::printf("  list leaves     %llu (white leaves answered from a candidate list)\n",
                static_cast<unsigned long long>(stats.listLeaves));
    std::printf("  mixed cells     %llu (black and white leaves answered from one list)\n",
                static_cast<unsigned long long>(stats.mixedCells));
    std::printf("  faces           %llu stored, %llu pruned\n", static_cast<unsigned long long>(stats.facesStored),
                static_cast<unsigned long long>(stats.facesPruned));
    std::printf("  sections (bytes)\n");
    for (const SectionBytes& s : sectionBytes(image))
      std::printf("    %-11s %12llu\n", s.info->name, static_cast<unsigned long long>(s.bytes));
    std::printf("  file            %zu bytes\n", fileBytes);
    std::printf("  time (s)        read %.3f, octree %.3f, merge %.3f, encode %.3f (%d threads), write %.3f, total %.3f\n",
                t.read, stats.octreeSeconds, stats.mergeSeconds, stats.facesSeconds, stats.threads, t.write, t.total);
  }

  std::string input_;
  std::string output_;
  bool zstd_ = false;
  bool quiet_ = false;
  std::string convention_ = "depth";  // or "height"
  std::string unknown_ = "free";      // or "occupied"
  double threshold_ = -1;             // < 0: the tree's own
  std::vector<double> bbox_;
  MaxMemoryOption maxMemory_;
  InputOptions inputOptions_;
  BuildOptions options_;
  double resolution_ = 1;
  std::vector<double> origin_;
  std::vector<CLI::Option*> linOnly_, octomapOnly_, voxelUnitsOnly_;
  CLI::Option* margin_ = nullptr;
};

const Registration kBuild{"build",
                          "Compile a map (.lin octree list, OctoMap .bt/.ot, MovingAI .map, ROS .yaml) into a .eodm map",
                          [] { return std::make_unique<BuildCommand>(); }};

}  // namespace

}  // namespace eodmc::cli
