// eodmc build: compile a map into a .eodm file (eodmc::compileFile) and print what was built.
// The build options are the option table's (option_table.hpp), registered here as flags.
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "command.hpp"
#include "number_text.hpp"
#include "progress_line.hpp"
#include "eodmc/eodmc.hpp"
#include "memory_budget.hpp"
#include "memory_watch.hpp"
#include "option_table.hpp"
#include "table_flag.hpp"

namespace eodmc::cli {

namespace {

class BuildCommand : public Command {
 public:
  void addOptions(CLI::App& cmd) override {
    addInputFile(cmd, "input", input_,
                 "the map: a .lin octree list or a MovingAI .map grid (voxel units), an OctoMap .bt/.ot file, a ROS "
                 "map_server .yaml or a PCD point cloud .pcd (world units; a cloud needs --resolution)",
                 FileKind::SourceMap)
        ->required();
    addOutputFile(cmd, "-o,--output", output_, "the .eodm file to write (replaced atomically)")->required();
    for (size_t i = 0; i < flags_.size(); ++i) flags_[i].add(cmd, optionTable()[i]);
    cmd.add_flag("-q,--quiet", quiet_, "print neither the progress (shown on a terminal) nor the summary");
  }

  int run() override {
    CompileOptions options;
    for (const TableFlag& f : flags_) f.apply(options);
    // The hard cap, on measured use; compileFile refuses up front what its estimate exceeds.
    const MemoryWatch watch(options.maxMemory.value_or(defaultMemoryBudget()), input_);
    ProgressLine progress("eodmc build", !quiet_);
    options.build.progress = [&progress](const char* stage, double fraction) { progress.report(stage, fraction); };
    const BuildSummary summary = compileFile(input_, output_, options);
    progress.clear();
    if (quiet_) return 0;
    printSummary(summary);
    if (options.zstd) std::printf("  packed (zstd)   %s\n", output_.c_str());
    return 0;
  }

 private:
  void printSummary(const BuildSummary& s) const {
    const long edge = 1L << s.levels;
    std::printf("built %s from %s\n", output_.c_str(), input_.c_str());
    for (const SummaryLine& line : s.notes) std::printf("  %-15s %s\n", line.label.c_str(), line.value.c_str());
    std::printf("  dimension       %d\n", s.dimension);
    std::printf("  levels          %d (%ld^%d voxels)\n", s.levels, edge, s.dimension);
    std::printf("  origin         ");
    for (int a = 0; a < s.dimension; ++a) std::printf(" %s", shortest(s.origin[a]).c_str());
    std::printf("\n  voxel size      %s\n", shortest(s.voxelSize).c_str());
    std::printf("  leaves          %llu (white %llu, black %llu)\n", static_cast<unsigned long long>(s.leaves),
                static_cast<unsigned long long>(s.leaves - s.blackLeaves),
                static_cast<unsigned long long>(s.blackLeaves));
    std::printf("  obstacle boxes  %llu\n", static_cast<unsigned long long>(s.stats.obstacleBoxes));
    std::printf("  nodes           %llu (%llu bricks of 64 voxels)\n", static_cast<unsigned long long>(s.nodes),
                static_cast<unsigned long long>(s.stats.bricks));
    std::printf("  list leaves     %llu (white leaves answered from a candidate list)\n",
                static_cast<unsigned long long>(s.stats.listLeaves));
    std::printf("  mixed cells     %llu (black and white leaves answered from one list)\n",
                static_cast<unsigned long long>(s.stats.mixedCells));
    std::printf("  faces           %llu stored, %llu pruned\n", static_cast<unsigned long long>(s.stats.facesStored),
                static_cast<unsigned long long>(s.stats.facesPruned));
    std::printf("  sections (bytes)\n");
    for (const SectionSize& section : s.sections)
      std::printf("    %-11s %12llu\n", section.name.c_str(), static_cast<unsigned long long>(section.bytes));
    std::printf("  file            %llu bytes\n", static_cast<unsigned long long>(s.fileBytes));
    std::printf("  time (s)        read %.3f, octree %.3f, merge %.3f, encode %.3f (%d threads), write %.3f, total %.3f\n",
                s.readSeconds, s.stats.octreeSeconds, s.stats.mergeSeconds, s.stats.facesSeconds, s.stats.threads,
                s.writeSeconds, s.totalSeconds);
  }

  std::string input_;
  std::string output_;
  bool quiet_ = false;
  std::vector<TableFlag> flags_ = std::vector<TableFlag>(optionTable().size());
};

const Registration kBuild{"build",
                          "Compile a map (.lin octree list, OctoMap .bt/.ot, MovingAI .map, ROS .yaml, PCD .pcd) into a .eodm map",
                          [] { return std::make_unique<BuildCommand>(); }};

}  // namespace

}  // namespace eodmc::cli
