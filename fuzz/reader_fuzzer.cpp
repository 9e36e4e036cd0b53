// libFuzzer targets for the compiler's readers, one executable per reader: fuzz/CMakeLists.txt
// compiles this file once per EODM_FUZZ_READER value below. Each input is written to a scratch
// directory as the reader's file and read by the same code `eodmc build` runs (readMapInput, or
// unpackZstdToFile for packed maps), with a 256 MiB memory budget. The reader must accept the
// bytes or throw eodmc::InputError / std::runtime_error: any crash, sanitizer report, hang, other
// exception (std::bad_alloc included) or allocation past libFuzzer's -rss_limit_mb is a finding.
// What a reader accepts must build into a map that passes Verify::Full when it is small enough to
// build quickly. See docs/fuzzing.md.
#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <string>

#include "eodm/eodm.hpp"
#include "eodm_builder.hpp"
#include "compiled_map.hpp"
#include "map_input.hpp"
#include "map_file_io.hpp"

#define FUZZ_TARGET "reader_fuzzer"
#include "fuzz_check.hpp"
#include "eodmc/input_error.hpp"

#define READER_OCTOMAP_BT 1
#define READER_OCTOMAP_OT 2
#define READER_MOVINGAI 3
#define READER_ROS_PGM 4
#define READER_ROS_PNG 5
#define READER_ROS_YAML 6
#define READER_ZSTD 7

#ifndef EODM_FUZZ_READER
#error "EODM_FUZZ_READER must name the reader (fuzz/CMakeLists.txt)"
#endif

namespace {

constexpr uint64_t kBudget = uint64_t{256} << 20;
// Building is what costs most per input: only small maps are built, so that each target runs
// past 10^6 executions in well under an hour (the builder itself is fuzzed by lin_fuzzer).
constexpr size_t kMaxBuildNodes = 256;
constexpr int kMaxBuildLevels = 5;
// Unpacked maps past this are refused by the limit, as --max-size does; the corpus maps are
// a few KB.
[[maybe_unused]] constexpr uint64_t kMaxUnpacked = uint64_t{4} << 20;


const std::string& scratch() {
  static const std::string dir = [] {
    char tmpl[] = "/tmp/eodm_reader_fuzz_XXXXXX";
    if (::mkdtemp(tmpl) == nullptr) std::abort();
    return std::string(tmpl);
  }();
  return dir;
}

std::string put(const std::string& name, const uint8_t* data, size_t size) {
  const std::string path = scratch() + "/" + name;
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data),
                                                                static_cast<std::streamsize>(size));
  return path;
}

[[maybe_unused]] std::string put(const std::string& name, const std::string& text) {
  return put(name, reinterpret_cast<const uint8_t*>(text.data()), text.size());
}

// A map a reader accepted builds into a file that verifies in full (when small).
void buildAndVerify(const eodmc::NodeList& list) {
  if (list.nodes.size() > kMaxBuildNodes || list.levels > kMaxBuildLevels) return;
  eodmc::BuildOptions options;
  options.threads = 1;
  const eodmc::AlignedBytes bytes = eodmc::serialize(eodmc::buildEodm(list, nullptr, options));
  try {
    eodm::Map::view(bytes.data(), bytes.size(), eodm::OpenOptions{eodm::Verify::Full, "built"});
  } catch (const eodm::Error&) {
    FUZZ_CHECK(false, "a map built from accepted input verifies");
  }
}

[[maybe_unused]] void readAndBuild(const std::string& path, eodmc::InputFormat format, bool unknownOccupied = false) {
  eodmc::CompileOptions options;
  if (unknownOccupied) options.occupancy.unknown = eodmc::UnknownSpace::Occupied;
  eodmc::MapInput input;
  try {
    input = eodmc::readMapInput(path, format, options, kBudget);
  } catch (const eodmc::InputError&) {
    return;
  } catch (const std::runtime_error&) {
    return;
  }
  buildAndVerify(input.list);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
#if EODM_FUZZ_READER == READER_OCTOMAP_BT
  readAndBuild(put("in.bt", data, size), eodmc::InputFormat::Octomap, size % 2 == 1);
#elif EODM_FUZZ_READER == READER_OCTOMAP_OT
  readAndBuild(put("in.ot", data, size), eodmc::InputFormat::Octomap, size % 2 == 1);
#elif EODM_FUZZ_READER == READER_MOVINGAI
  readAndBuild(put("in.map", data, size), eodmc::InputFormat::MovingAi);
#elif EODM_FUZZ_READER == READER_ROS_PGM || EODM_FUZZ_READER == READER_ROS_PNG
  const char* image = EODM_FUZZ_READER == READER_ROS_PGM ? "in.pgm" : "in.png";
  put(image, data, size);
  readAndBuild(put("in.yaml", std::string("image: ") + image + "\nresolution: 0.05\norigin: [-1.0, 2.0, 0.0]\n"),
               eodmc::InputFormat::RosMap, size % 2 == 1);
#elif EODM_FUZZ_READER == READER_ROS_YAML
  static const bool imagesWritten = [] {
    put("ok.pgm", std::string("P5\n3 2\n255\n") + std::string{0, char(254), char(205), char(255), 100, 0});
    return true;
  }();
  (void)imagesWritten;
  readAndBuild(put("in.yaml", data, size), eodmc::InputFormat::RosMap, size % 2 == 1);
#elif EODM_FUZZ_READER == READER_ZSTD
  const std::string path = put("in.zst", data, size);
  const int fd = ::memfd_create("unpacked", 0);
  if (fd < 0) std::abort();
  try {
    const uint64_t n = eodmc::unpackZstdToFile(path, fd, kMaxUnpacked);
    void* map = n > 0 ? ::mmap(nullptr, n, PROT_READ, MAP_SHARED, fd, 0) : MAP_FAILED;
    if (map != MAP_FAILED) {
      try {
        eodm::Map::view(map, n, eodm::OpenOptions{eodm::Verify::Full, "unpacked"});
      } catch (const eodm::Error&) {
      }
      ::munmap(map, n);
    }
  } catch (const std::runtime_error&) {
  }
  ::close(fd);
#else
#error "unknown EODM_FUZZ_READER"
#endif
  return 0;
}
