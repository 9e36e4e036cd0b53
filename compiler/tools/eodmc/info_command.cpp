// eodmc info: validate a .eodm map the way the runtime does and print its header and sections.
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "command.hpp"
#include "eodm/eodm.hpp"
#include "eodm/format.hpp"
#include "eodmc/map_image.hpp"
#include "eodmc/zstd_packing.hpp"

namespace eodmc::cli {

namespace {

// A section's name from the format's one table; sections of a later minor version by number.
std::string sectionName(uint32_t id) {
  const char* name = eodm::format::sectionName(id);
  return name ? name : "section " + std::to_string(id);
}

class InfoCommand : public Command {
 public:
  void addOptions(CLI::App& cmd) override { cmd.add_option("map", path_, ".eodm file")->required(); }

  int run() override {
    // A packed map is unpacked in memory; a plain one is mapped, as a planner would.
    const AlignedBytes head = readWholeFile(path_, 4);
    const bool packed = isZstdFrame(head.data(), head.size());
    AlignedBytes unpacked;
    size_t packedBytes = 0;
    if (packed) {
      const AlignedBytes file = readWholeFile(path_);
      packedBytes = file.size();
      unpacked = unpackZstd(file.data(), file.size(), path_);
    }
    const eodm::Map map = packed ? eodm::Map::view(unpacked.data(), unpacked.size(), {eodm::Verify::Header, path_.c_str()})
                                 : eodm::Map::open(path_);  // validates; throws eodm::Error
    const eodm::format::Header& h = map.header();  // validated by open() / view()

    const int d = map.dimension();
    const long edge = 1L << map.levels();
    std::printf("map          %s\n", path_.c_str());
    std::printf("format       %u.%u\n", unsigned{h.versionMajor}, unsigned{h.versionMinor});
    std::printf("dimension    %d\n", d);
    std::printf("levels       %d (%ld^%d voxels)\n", map.levels(), edge, d);
    std::printf("origin      ");
    for (int a = 0; a < d; ++a) std::printf(" %.17g", map.origin()[a]);
    std::printf("\n");
    std::printf("voxel size   %.17g\n", map.voxelSize());
    std::printf("extent      ");
    for (int a = 0; a < d; ++a) std::printf(" [%u, %u)", h.extentLo[a], h.extentHi[a]);
    double lo[3], hi[3];
    map.extent(lo, hi);
    std::printf(" voxels, world");
    for (int a = 0; a < d; ++a) std::printf(" [%.6g, %.6g]", lo[a], hi[a]);
    std::printf("\n");
    std::printf("leaves       %llu (white %llu, black %llu)\n", static_cast<unsigned long long>(map.leafCount()),
                static_cast<unsigned long long>(map.whiteCount()), static_cast<unsigned long long>(h.blackCount));
    std::printf("nodes        %llu (bricks %u, faces %u, obstacle boxes %u)\n", static_cast<unsigned long long>(h.nodeCount),
                h.brickCount, h.faceCount, h.boxCount);
    std::printf("top table    %u levels, grid", unsigned{h.topLevels});
    for (int a = 0; a < d; ++a) std::printf("%s%u", a ? " x " : " ", h.topDims[a]);
    std::printf(" cells of %ld voxels\n", 1L << (map.levels() - h.topLevels));
    if (h.sourceFlags & eodm::format::kSourceHasUnknown)
      std::printf("source       occupied p >= %.6g, unknown space %s\n", h.occupiedThreshold,
                  (h.sourceFlags & eodm::format::kSourceUnknownOccupied) ? "occupied" : "free");
    std::printf("file         %zu bytes\n", map.byteSize());
    if (packed)
      std::printf("packed       %zu bytes with zstd (%.1f%% of the map, ratio %.2f)\n", packedBytes,
                  100.0 * packedBytes / map.byteSize(), static_cast<double>(map.byteSize()) / packedBytes);
    std::printf("\n%-11s %12s %12s\n", "section", "offset", "bytes");
    for (uint32_t i = 0; i < h.sectionCount; ++i) {
      const eodm::format::SectionEntry& s = h.sections[i];
      std::printf("%-11s %12llu %12llu\n", sectionName(s.id).c_str(), static_cast<unsigned long long>(s.offset),
                  static_cast<unsigned long long>(s.size));
    }
    return 0;
  }

 private:
  std::string path_;
};

const Registration kInfo{"info", "Validate a .eodm map and print its header and section table",
                         [] { return std::make_unique<InfoCommand>(); }};

}  // namespace

}  // namespace eodmc::cli
