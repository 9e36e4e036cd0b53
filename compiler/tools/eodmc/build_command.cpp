// eodmc build: compile a map into a .eodm file and print what was built.
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>

#include "command.hpp"
#include "eodmc/eodm_builder.hpp"
#include "eodmc/lin_reader.hpp"
#include "eodmc/map_image.hpp"

namespace eodmc::cli {

namespace {

struct BuildTimes {
  double read = 0, write = 0, total = 0;
};

class BuildCommand : public Command {
 public:
  void addOptions(CLI::App& cmd) override {
    cmd.add_option("input", input_, ".lin file: levels line, 'sx sy sz' line, then one 'LC depth' per black node")
        ->required();
    cmd.add_option("-o,--output", output_, "the .eodm file to write (replaced atomically)")->required();
    cmd.add_option("--level-convention", convention_,
                   "how a node line's second number counts: depth from the root (thesis files) or height "
                   "from the leaves")
        ->check(CLI::IsMember({"depth", "height"}))
        ->capture_default_str();
    cmd.add_option("--max-list-length", options_.maxListLength,
                   "white leaves whose candidate list has at most this many obstacle boxes store the list, the "
                   "others face functions; 0 stores face functions everywhere")
        ->capture_default_str();
  }

  int run() override {
    const Clock::time_point start = Clock::now();
    BuildTimes t;
    const LevelConvention convention =
        convention_ == "height" ? LevelConvention::Height : LevelConvention::Depth;
    const NodeList list = LinReader(convention).readFile(input_);
    t.read = secondsSince(start);

    BuildStats stats;
    const MapImage image = buildEodm(list, &stats, options_);

    const Clock::time_point writeStart = Clock::now();
    const AlignedBytes bytes = serialize(image);
    writeFileAtomically(output_, bytes.data(), bytes.size());
    t.write = secondsSince(writeStart);
    t.total = secondsSince(start);

    printSummary(image, stats, bytes.size(), t);
    return 0;
  }

 private:
  void printSummary(const MapImage& image, const BuildStats& stats, size_t fileBytes, const BuildTimes& t) const {
    const long edge = 1L << image.levels;
    std::printf("built %s from %s\n", output_.c_str(), input_.c_str());
    std::printf("  dimension       %d\n", image.dimension);
    std::printf("  levels          %d (%ld^%d voxels)\n", image.levels, edge, image.dimension);
    std::printf("  leaves          %llu (white %llu, black %llu)\n",
                static_cast<unsigned long long>(image.whiteCount() + image.blackCount),
                static_cast<unsigned long long>(image.whiteCount()),
                static_cast<unsigned long long>(image.blackCount));
    std::printf("  obstacle boxes  %llu\n", static_cast<unsigned long long>(stats.obstacleBoxes));
    std::printf("  list leaves     %llu (white leaves answered from a candidate list)\n",
                static_cast<unsigned long long>(stats.listLeaves));
    std::printf("  faces           %llu stored, %llu pruned\n", static_cast<unsigned long long>(stats.facesStored),
                static_cast<unsigned long long>(stats.facesPruned));
    std::printf("  sections (bytes)\n");
    for (const SectionSize& s : sectionSizes(image))
      std::printf("    %-10s %12llu\n", s.name, static_cast<unsigned long long>(s.bytes));
    std::printf("  file            %zu bytes\n", fileBytes);
    std::printf("  time (s)        read %.3f, octree %.3f, merge %.3f, faces %.3f, write %.3f, total %.3f\n", t.read,
                stats.octreeSeconds, stats.mergeSeconds, stats.facesSeconds, t.write, t.total);
  }

  std::string input_;
  std::string output_;
  std::string convention_ = "depth";  // or "height"
  BuildOptions options_;
};

const Registration kBuild{"build", "Compile a .lin octree list into a .eodm map",
                          [] { return std::make_unique<BuildCommand>(); }};

}  // namespace

}  // namespace eodmc::cli
