// eodmc verify: everything Map::open can check — header, every section's checksum, every
// stored index, the black set and the bounds against the boxes — then the rebuild from the map's
// own boxes, compared byte for byte (map_rebuild.hpp): a report, for a map that is about to be
// shipped or was just received. For an atlas directory: the manifest as Atlas::open checks it,
// then every tile as the atlas checks it when mapping it (its size and content hash against its
// record, its frame against the manifest's) and as a map (docs/atlas.md, "Errors").
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>

#include "command.hpp"
#include "map_proof.hpp"
#include "eodm/atlas.hpp"
#include "eodm/atlas_format.hpp"
#include "eodm/crc32c.hpp"
#include "eodm/eodm.hpp"
#include "eodm/format.hpp"
#include "compiled_map.hpp"
#include "memory_watch.hpp"
#include "map_file_io.hpp"

namespace eodmc::cli {

namespace {

class VerifyCommand : public Command {
 public:
  void addOptions(CLI::App& cmd) override {
    addInputFile(cmd, "map", path_, ".eodm file, a zstd-packed one, or an atlas directory (every tile)", FileKind::MapOrAtlas)
        ->required();
    proof_.addToVerify(cmd);  // --quick, --threads, --max-memory: the proof install, pack, unpack and view share
    cmd.footer(
        "Not proven: the header's world fields (origin, voxel size, extent, the unknown-space rule, the occupancy "
        "threshold) are taken as the rebuild's input; to prove them, build the source again and compare "
        "(docs/format.md, \"What verify proves\").");
  }

  // Every refusal, whatever finds it, ends in the FAILED line (docs/cli.md).
  int run() override {
    try {
      return verify();
    } catch (const std::exception& e) {
      return failed(e.what());
    }
  }

 private:
  int verify() {
    if (isAtlasDirectory(path_)) return verifyAtlas();
    const Clock::time_point start = Clock::now();
    const AlignedBytes bytes = proof_.read(path_);  // unpacks a packed file, within its cap
    std::printf("map         %s%s\n", path_.c_str(), isPacked() ? " (zstd-packed)" : "");
    const eodm::Map map = eodm::Map::view(bytes.data(), bytes.size(), eodm::OpenOptions{eodm::Verify::Full, path_.c_str()});
    const eodm::format::Header& h = map.header();
    std::printf("header      ok (format %u.%u, checksum 0x%08x)\n", unsigned{h.versionMajor}, unsigned{h.versionMinor},
                h.headerCrc);
    for (uint32_t i = 0; i < h.sectionCount; ++i) {
      const char* name = eodm::format::sectionName(h.sections[i].id);
      std::printf("%-11s ok (%llu bytes, crc32c 0x%08x)\n", name ? name : "(unknown)",
                  static_cast<unsigned long long>(h.sections[i].size), h.sections[i].crc32c);
    }
    std::printf("indices     ok (the index reaches %llu nodes once each, tiling the top grid; every reference is inside its table)\n",
                static_cast<unsigned long long>(map.nodeCount()));
    std::printf("geometry    ok (the black nodes are exactly the %u boxes' union; every node and top cell bound holds)\n",
                h.boxCount);
    if (proof_.rebuilds()) {
      const MemoryWatch watch(proof_.maxMemory(bytes.size()), path_, proof_.wording(bytes.size(), kFailed));
      const RebuildComparison c = proof_.rebuild(bytes.data(), bytes.size(), path_);
      if (!c.identical) return failed(path_ + ": " + c.difference + ": not the map its own boxes build");
      std::printf("rebuild     ok (identical to the map its %llu obstacle nodes and recorded options build, %.3f s)\n",
                  static_cast<unsigned long long>(c.obstacleNodes), c.seconds);
    }
    std::printf("verified %zu bytes in %.3f s\n", bytes.size(), secondsSince(start));
    return 0;
  }

  // The manifest, then tile by tile in record order: mapped as a query maps it (Map::open, its
  // size and content hash, its frame), then Verify::Full and the rebuild over the mapped bytes.
  // One tile mapped at a time. The first bad file ends it, named by its FAILED line.
  int verifyAtlas() {
    const Clock::time_point start = Clock::now();
    std::printf("atlas       %s\n", path_.c_str());
    eodm::AtlasOptions options;
    options.checkTileHashes = true;
    options.maxMappedBytes = 1;  // each tile unmapped when the next is mapped
    const eodm::Atlas atlas = eodm::Atlas::open(path_, options);
    const eodm::format::AtlasHeader& h = atlas.header();
    std::printf("manifest    ok (generation %llu, %zu tiles, header checksum 0x%08x, records crc32c 0x%08x)\n",
                static_cast<unsigned long long>(atlas.generation()), atlas.tileCount(), h.headerCrc, h.recordsCrc);
    // One watch for every tile's rebuild, under the cap of the largest (each rebuild's estimate
    // is checked against its own tile's).
    uint64_t largest = 0;
    for (size_t i = 0; i < atlas.tileCount(); ++i) largest = std::max<uint64_t>(largest, atlas.tile(i).byteSize);
    const MemoryWatch watch(proof_.rebuilds() ? proof_.maxMemory(largest) : 0, path_, proof_.wording(largest, kFailed));
    uint64_t bytes = 0;
    for (size_t i = 0; i < atlas.tileCount(); ++i) {
      const std::string tile = atlas.tilePath(i);
      const eodm::Map& map = atlas.tileMap(i);  // throws naming the file and the field
      const eodm::Map full = eodm::Map::view(map.data(), map.byteSize(), eodm::OpenOptions{eodm::Verify::Full, tile.c_str()});
      std::string rebuilt;
      if (proof_.rebuilds()) {
        const RebuildComparison c = proof_.rebuild(static_cast<const unsigned char*>(map.data()), map.byteSize(), tile);
        if (!c.identical) return failed(tile + ": " + c.difference + ": not the map its own boxes build");
        rebuilt = "; rebuild identical";
      }
      const eodm::format::TileRecord& r = atlas.tile(i);
      std::string place = std::to_string(r.index[0]) + "," + std::to_string(r.index[1]);
      if (atlas.dimension() == 3) place += "," + std::to_string(r.index[2]);
      std::printf("tile %-6zu ok (%s: %s, %llu bytes; its hash and frame as the manifest says; indices and geometry, %u box%s%s)\n",
                  i, place.c_str(), tile.c_str(), static_cast<unsigned long long>(map.byteSize()), full.header().boxCount,
                  full.header().boxCount == 1 ? "" : "es", rebuilt.c_str());
      bytes += map.byteSize();
    }
    std::printf("verified %zu tiles, %llu bytes in %.3f s\n", atlas.tileCount(), static_cast<unsigned long long>(bytes),
                secondsSince(start));
    return 0;
  }

  static constexpr const char* kFailed = "FAILED      ";

  // On stdout with the report, and on stderr, where a script that discards the report looks.
  static int failed(const std::string& what) {
    std::printf("%s%s\n", kFailed, what.c_str());
    std::fflush(stdout);
    std::fprintf(stderr, "eodmc: error: %s\n", what.c_str());
    return 1;
  }

  bool isPacked() const {
    const AlignedBytes head = readWholeFile(path_, 4);
    return isZstdFrame(head.data(), head.size());
  }

  std::string path_;
  MapProof proof_;
};

const Registration kVerify{"verify",
                           "Prove a map sound: checksums, indices, black set and bounds, then a rebuild from its own "
                           "boxes compared byte for byte",
                           [] { return std::make_unique<VerifyCommand>(); }};

}  // namespace

}  // namespace eodmc::cli
