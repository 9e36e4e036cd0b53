// eodmc verify: everything Map::open can check — header, every section's checksum, every
// stored index — with a report, for a map that is about to be shipped or was just received.
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>

#include "command.hpp"
#include "eodm/crc32c.hpp"
#include "eodm/eodm.hpp"
#include "eodm/format.hpp"
#include "eodmc/map_image.hpp"
#include "eodmc/zstd_packing.hpp"

namespace eodmc::cli {

namespace {

class VerifyCommand : public Command {
 public:
  void addOptions(CLI::App& cmd) override {
    cmd.add_option("map", path_, ".eodm file, or a zstd-packed one")->required();
  }

  int run() override {
    const Clock::time_point start = Clock::now();
    const AlignedBytes bytes = readMapFile(path_);  // unpacks a packed file
    std::printf("map         %s%s\n", path_.c_str(), isPacked() ? " (zstd-packed)" : "");
    try {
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
    } catch (const eodm::Error& e) {
      // On stdout with the report, and on stderr, where a script that discards the report looks.
      std::printf("FAILED      %s\n", e.what());
      std::fflush(stdout);
      std::fprintf(stderr, "eodmc: error: %s\n", e.what());
      return 1;
    }
    std::printf("verified %zu bytes in %.3f s\n", bytes.size(), secondsSince(start));
    return 0;
  }

 private:
  bool isPacked() const {
    const AlignedBytes head = readWholeFile(path_, 4);
    return isZstdFrame(head.data(), head.size());
  }

  std::string path_;
};

const Registration kVerify{"verify", "Check a map in full (checksums and indices) and report",
                           [] { return std::make_unique<VerifyCommand>(); }};

}  // namespace

}  // namespace eodmc::cli
