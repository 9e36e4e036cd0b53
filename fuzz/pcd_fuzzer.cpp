// libFuzzer target for the PCD point-cloud reader (docs/fuzzing.md): the input is a .pcd file,
// written to a scratch directory and read as `eodmc build cloud.pcd` reads it (readMapInput)
// with a 16 MiB memory budget (which bounds what one input may cost: its voxels, the rays' and the
// unknown space's nodes), at a resolution and with options the input's size chooses:
// 1 or 0.25 (units per voxel), --min-points 1 or 2, and for every third input --free-space rays
// with --unknown occupied. eodmc::InputError and std::runtime_error are accepted answers; any
// other exception (std::bad_alloc included), a crash, a sanitizer report, a hang or an allocation
// past libFuzzer's -rss_limit_mb is a finding. What the reader accepts must be a well-formed
// node list (checkNodeList: inside the world, aligned), in the world its extent says, and, when
// small, build into a map that passes Verify::Full.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <string>

#include <unistd.h>

#include "compiled_map.hpp"
#include "eodm/eodm.hpp"
#include "eodm_builder.hpp"
#include "eodmc/eodmc.hpp"
#include "eodmc/input_error.hpp"
#include "map_input.hpp"

#define FUZZ_TARGET "pcd_fuzzer"
#include "fuzz_check.hpp"

namespace {

constexpr uint64_t kBudget = uint64_t{16} << 20;
// Only small maps are built (the builder is lin_fuzzer's), so that the target runs past 10^6
// executions in well under an hour.
constexpr size_t kMaxBuildNodes = 256;
constexpr int kMaxBuildLevels = 5;

const std::string& path() {
  static const std::string p = [] {
    char tmpl[] = "/tmp/eodm_pcd_fuzz_XXXXXX";
    if (::mkdtemp(tmpl) == nullptr) std::abort();
    return std::string(tmpl) + "/in.pcd";
  }();
  return p;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::ofstream(path(), std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  eodmc::CompileOptions options;
  options.resolution = size % 2 == 0 ? 1.0 : 0.25;
  if (size % 5 == 0) options.pointCloud.minPoints = 2;
  if (size % 3 == 0) {
    options.pointCloud.freeSpace = eodmc::FreeSpace::Rays;
    options.occupancy.unknown = eodmc::UnknownSpace::Occupied;
  }
  eodmc::MapInput input;
  try {
    input = eodmc::readMapInput(path(), eodmc::InputFormat::PointCloud, options, kBudget);
  } catch (const eodmc::InputError&) {
    return 0;
  } catch (const std::runtime_error&) {
    return 0;
  }
  const eodmc::NodeList& list = input.list;
  try {
    eodmc::checkNodeList(list);
  } catch (const eodmc::InputError&) {
    FUZZ_CHECK(false, "an accepted cloud makes a well-formed node list");
  }
  FUZZ_CHECK(list.extent.has_value(), "a cloud's map has its crop as extent");
  if (list.nodes.size() > kMaxBuildNodes || list.levels > kMaxBuildLevels) return 0;
  eodmc::BuildOptions build;
  build.threads = 1;
  const eodmc::AlignedBytes bytes = eodmc::serialize(eodmc::buildEodm(list, nullptr, build));
  try {
    eodm::Map::view(bytes.data(), bytes.size(), eodm::OpenOptions{eodm::Verify::Full, "built"});
  } catch (const eodm::Error&) {
    FUZZ_CHECK(false, "a map built from an accepted cloud verifies");
  }
  return 0;
}
