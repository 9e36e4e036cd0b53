// eodmc info: validate a .eodm map the way the runtime does and print its header and sections;
// of a packed map, the frame is unpacked to its end as unpack reads it, and its header checked.
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "atlas_runs.hpp"
#include "command.hpp"
#include "number_text.hpp"
#include "eodm/eodm.hpp"
#include "eodm/format.hpp"
#include "input_checks.hpp"
#include "compiled_map.hpp"
#include "map_file_io.hpp"

namespace eodmc::cli {

namespace {

// A section's name from the format's one table; sections of a later minor version by number.
std::string sectionName(uint32_t id) {
  const char* name = eodm::format::sectionName(id);
  return name ? name : "section " + std::to_string(id);
}

class InfoCommand : public Command {
 public:
  void addOptions(CLI::App& cmd) override { addInputFile(cmd, "map", path_, ".eodm file or atlas directory", FileKind::MapOrAtlas)->required(); }

  int run() override {
    if (isAtlasDirectory(path_)) return runAtlasInfo(path_, /*json=*/false);  // what eodmc atlas info prints
    const AlignedBytes head = readWholeFile(path_, 4);
    if (isZstdFrame(head.data(), head.size())) return packedInfo();
    const eodm::Map map = eodm::Map::open(path_);  // mapped, as a planner would; validates, throws eodm::Error
    print(map.header(), nullptr);
    return 0;
  }

 private:
  // A packed map: read to the end of its frame as unpack reads it (streamZstd), so that both
  // refuse the same files, through a fixed buffer; only its header is kept, and checked
  // as the runtime checks it on open; the sections are not (eodmc unpack verifies them).
  int packedInfo() const {
    const uint64_t packedBytes = regularFileSize(path_);
    const eodm::format::Header h = unpackZstdHeader(path_);
    print(h, &packedBytes);
    return 0;
  }

  // Everything from the header: the same lines for a mapped map and a packed one.
  void print(const eodm::format::Header& h, const uint64_t* packedBytes) const {
    const int d = h.dimension;
    const long edge = 1L << h.levels;
    std::printf("map          %s\n", path_.c_str());
    std::printf("format       %u.%u\n", unsigned{h.versionMajor}, unsigned{h.versionMinor});
    std::printf("dimension    %d\n", d);
    std::printf("levels       %d (%ld^%d voxels)\n", int{h.levels}, edge, d);
    std::printf("origin      ");
    for (int a = 0; a < d; ++a) std::printf(" %s", shortest(h.origin[a]).c_str());
    std::printf("\n");
    std::printf("voxel size   %s\n", shortest(h.voxelSize).c_str());
    std::printf("extent      ");
    for (int a = 0; a < d; ++a) std::printf(" [%u, %u)", h.extentLo[a], h.extentHi[a]);
    std::printf(" voxels, world");
    for (int a = 0; a < d; ++a)
      std::printf(" [%.6g, %.6g]", h.origin[a] + h.extentLo[a] * h.voxelSize, h.origin[a] + h.extentHi[a] * h.voxelSize);
    std::printf("\n");
    std::printf("leaves       %llu (white %llu, black %llu)\n", static_cast<unsigned long long>(h.leafCount),
                static_cast<unsigned long long>(h.whiteCount), static_cast<unsigned long long>(h.blackCount));
    std::printf("nodes        %llu (bricks %u, faces %u, obstacle boxes %u)\n", static_cast<unsigned long long>(h.nodeCount),
                h.brickCount, h.faceCount, h.boxCount);
    std::printf("top table    %u levels, grid", unsigned{h.topLevels});
    for (int a = 0; a < d; ++a) std::printf("%s%u", a ? " x " : " ", h.topDims[a]);
    std::printf(" cells of %ld voxels\n", 1L << (h.levels - h.topLevels));
    if (h.sourceFlags & eodm::format::kSourceHasUnknown) {
      // A threshold of 0 is none (a point cloud's voxels are occupied by their points).
      if (h.occupiedThreshold > 0) std::printf("source       occupied p >= %.6g, ", h.occupiedThreshold);
      else std::printf("source       ");
      std::printf("unknown space %s\n", (h.sourceFlags & eodm::format::kSourceUnknownOccupied) ? "occupied" : "free");
    }
    std::printf("file         %llu bytes\n", static_cast<unsigned long long>(h.fileSize));
    if (packedBytes)
      std::printf("packed       %llu bytes with zstd (%.1f%% of the map, ratio %.2f); header only: `eodmc unpack` "
                  "verifies the sections\n",
                  static_cast<unsigned long long>(*packedBytes), 100.0 * *packedBytes / h.fileSize,
                  static_cast<double>(h.fileSize) / *packedBytes);
    std::printf("\n%-11s %12s %12s\n", "section", "offset", "bytes");
    for (uint32_t i = 0; i < h.sectionCount && i < eodm::format::kMaxSections; ++i) {
      const eodm::format::SectionEntry& s = h.sections[i];
      std::printf("%-11s %12llu %12llu\n", sectionName(s.id).c_str(), static_cast<unsigned long long>(s.offset),
                  static_cast<unsigned long long>(s.size));
    }
  }

  std::string path_;
};

const Registration kInfo{"info", "Validate a .eodm map and print its header and section table",
                         [] { return std::make_unique<InfoCommand>(); }};

}  // namespace

}  // namespace eodmc::cli
