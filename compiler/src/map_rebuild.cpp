#include "map_rebuild.hpp"

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstring>
#include <stdexcept>
#include <string>

#include "eodm/format.hpp"
#include "box_nodes.hpp"
#include "eodm_builder.hpp"
#include "compiled_map.hpp"
#include "memory_budget.hpp"
#include "eodmc/node_list.hpp"

namespace eodmc {

namespace fmt = eodm::format;

namespace {

// The header's fields by offset, to say which one a difference falls in.
struct HeaderField {
  size_t offset;
  const char* name;
};
#define EODM_FIELD(f) HeaderField{offsetof(fmt::Header, f), #f}
constexpr HeaderField kHeaderFields[] = {
    EODM_FIELD(magic),       EODM_FIELD(versionMajor), EODM_FIELD(versionMinor), EODM_FIELD(dimension),
    EODM_FIELD(levels),      EODM_FIELD(topLevels),    EODM_FIELD(boundShift),   EODM_FIELD(headerSize),
    EODM_FIELD(sectionCount), EODM_FIELD(fileSize),    EODM_FIELD(origin),       EODM_FIELD(voxelSize),
    EODM_FIELD(leafCount),   EODM_FIELD(whiteCount),   EODM_FIELD(blackCount),   EODM_FIELD(nodeCount),
    EODM_FIELD(faceCount),   EODM_FIELD(boxCount),     EODM_FIELD(brickCount),   EODM_FIELD(headerCrc),
    EODM_FIELD(sourceFlags), EODM_FIELD(topLowerLevels), EODM_FIELD(reserved1),    EODM_FIELD(occupiedThreshold), EODM_FIELD(extentLo),
    EODM_FIELD(extentHi),    EODM_FIELD(topLo),        EODM_FIELD(topDims),      EODM_FIELD(sections),
};
#undef EODM_FIELD

const char* headerFieldAt(size_t offset) {
  const char* name = kHeaderFields[0].name;
  for (const HeaderField& f : kHeaderFields)
    if (f.offset <= offset) name = f.name;
  return name;
}

// The first byte where two ranges differ, or SIZE_MAX.
size_t firstDifference(const unsigned char* a, const unsigned char* b, size_t n) {
  const auto m = std::mismatch(a, a + n, b);
  return m.first == a + n ? SIZE_MAX : static_cast<size_t>(m.first - a);
}

// The node list the boxes describe, with the header's world, extent and source: what the
// original build was handed, up to the order and overlap of its nodes, which the octree removes.
template <int D>
NodeList nodesOfBoxes(const fmt::Header& h, const fmt::BuildRecord& record, const int32_t* boxes,
                      const std::string& name, const RebuildOptions& options) {
  NodeList list;
  list.dimension = D;
  list.levels = h.levels;
  for (int a = 0; a < 3; ++a) list.origin[a] = h.origin[a];
  list.voxelSize = h.voxelSize;
  list.sourceFlags = h.sourceFlags;
  list.occupiedThreshold = h.occupiedThreshold;
  Extent extent;
  for (int a = 0; a < D; ++a) extent.lo[a] = h.extentLo[a], extent.hi[a] = h.extentHi[a];
  list.extent = extent;
  // A box the merger made is a union of the canonical octree's black leaves, and its own
  // decomposition into aligned nodes is the coarsest: the nodes never outnumber blackCount. Nor
  // the black leaves the file can hold: one per black node, 64 per brick, and a mixed cell's
  // (its black voxels lie in maxMixedBricks bricks), so a header that claims more is bounded too.
  const uint64_t perNode = 64 * std::max<uint64_t>(1, std::min<uint64_t>(record.maxMixedBricks, 1u << 20));
  const uint64_t held = h.nodeCount > UINT64_MAX / perNode ? UINT64_MAX : h.nodeCount * perNode;
  const uint64_t limit = std::min<uint64_t>(h.blackCount, held);
  auto boxAt = [&](uint64_t i, uint32_t* lo, uint32_t* hi) {
    for (int a = 0; a < D; ++a)
      lo[a] = static_cast<uint32_t>(boxes[2 * D * i + a]), hi[a] = static_cast<uint32_t>(boxes[2 * D * i + D + a]);
  };
  // Counted first, without storing them: a header can claim black leaves that a small file does
  // not hold (960 bytes claiming a 65536^3 world's worth), and the rebuild's memory is refused
  // before it is allocated, as a build's is (~1 KiB per obstacle node, memory_budget.hpp).
  uint64_t count = 0;
  for (uint64_t i = 0; i < h.boxCount; ++i) {
    uint32_t lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
    boxAt(i, lo, hi);
    count += boxNodeCount(D, h.levels, lo, hi, limit - count);
    if (count > limit)
      throw std::runtime_error(name + ": the boxes decompose into more octree nodes (over " + std::to_string(limit) +
                               ") than the map's black leaves: not a map this compiler built");
  }
  checkMemoryBudget(name, count, "obstacle nodes", options.maxMemory, kBytesPerInputNode, options.task.c_str(),
                    options.maxMemoryText);
  list.nodes.reserve(count);
  for (uint64_t i = 0; i < h.boxCount; ++i) {
    uint32_t lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
    boxAt(i, lo, hi);
    appendBoxNodes(list, lo, hi);
  }
  return list;
}

}  // namespace

uint64_t defaultRebuildMemory(uint64_t fileBytes, bool packed) {
  const uint64_t perByte = packed ? kRebuildBytesPerPackedByte : kRebuildBytesPerMapByte;
  const uint64_t byFile = fileBytes > UINT64_MAX / perByte ? UINT64_MAX : perByte * fileBytes;
  const uint64_t cap = std::max(kRebuildMemoryFloor, byFile), machine = defaultMemoryBudget();
  return machine == 0 ? cap : std::min(cap, machine);
}

std::string defaultRebuildMemoryText(uint64_t fileBytes, bool packed) {
  return formatBytes(defaultRebuildMemory(fileBytes, packed)) + ", the default cap for " +
         (packed ? "a packed map of " : "a map of ") + std::to_string(fileBytes) + " bytes (the larger of " +
         formatBytes(kRebuildMemoryFloor) + " and " +
         std::to_string(packed ? kRebuildBytesPerPackedByte : kRebuildBytesPerMapByte) + " bytes per byte of the " +
         (packed ? "packed file" : "map") + ", at most half the physical memory)";
}

RebuildComparison rebuildAndCompare(const unsigned char* data, size_t size, const std::string& name,
                                    const RebuildOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  fmt::Header h;
  std::memcpy(&h, data, sizeof h);
  const uint32_t buildIndex = static_cast<uint32_t>(fmt::SectionId::Build) - 1;
  if (h.sectionCount <= buildIndex)
    throw std::runtime_error(name + ": format " + std::to_string(h.versionMajor) + "." + std::to_string(h.versionMinor) +
                             " records no build options, so it cannot be rebuilt to compare; rebuild it from its "
                             "source with this eodmc");
  if (h.versionMinor != fmt::kVersionMinor)
    throw std::runtime_error(name + ": format " + std::to_string(h.versionMajor) + "." + std::to_string(h.versionMinor) +
                             " cannot be compared with a rebuild by this eodmc, which writes " +
                             std::to_string(fmt::kVersionMajor) + "." + std::to_string(fmt::kVersionMinor) +
                             "; `eodmc verify --quick` checks it, or rebuild it from its source");
  fmt::BuildRecord record;
  std::memcpy(&record, data + h.sections[buildIndex].offset, sizeof record);
  BuildOptions build = buildOptionsOf(record);
  build.threads = options.threads;
  build.progress = options.progress;

  const int32_t* boxes =
      reinterpret_cast<const int32_t*>(data + h.sections[static_cast<uint32_t>(fmt::SectionId::Boxes) - 1].offset);
  if (options.progress) options.progress("decomposing the boxes", 0.0);
  const NodeList list =
      h.dimension == 2 ? nodesOfBoxes<2>(h, record, boxes, name, options)
                       : nodesOfBoxes<3>(h, record, boxes, name, options);
  const AlignedBytes rebuilt = serialize(buildEodm(list, nullptr, build));

  RebuildComparison result;
  result.obstacleNodes = list.nodes.size();
  fmt::Header r;
  std::memcpy(&r, rebuilt.data(), sizeof r);
  // Sections first: a difference there is the cause, the header's counts and checksums follow.
  for (uint32_t i = 0; i < std::max(h.sectionCount, r.sectionCount) && result.difference.empty(); ++i) {
    const char* section = fmt::sectionName(i + 1) ? fmt::sectionName(i + 1) : "(unknown)";
    if (i >= h.sectionCount || i >= r.sectionCount) {
      result.difference = std::string("section ") + section + " is in only one of the file and the rebuild";
      break;
    }
    const fmt::SectionEntry &a = h.sections[i], &b = r.sections[i];
    const uint64_t recordSize = i < fmt::kSectionCount ? fmt::kSections[i].recordSize(h.dimension) : 1;
    const size_t at = firstDifference(data + a.offset, rebuilt.data() + b.offset, std::min(a.size, b.size));
    if (at != SIZE_MAX)
      result.difference = std::string("section ") + section + " differs from the rebuild at record " +
                          std::to_string(at / recordSize) + " (byte " + std::to_string(a.offset + at) + ")";
    else if (a.size != b.size)
      result.difference = std::string("section ") + section + " holds " + std::to_string(a.size / recordSize) +
                          " records where the rebuild holds " + std::to_string(b.size / recordSize);
  }
  if (result.difference.empty()) {
    const size_t at = firstDifference(data, rebuilt.data(), sizeof h);
    if (at != SIZE_MAX)
      result.difference = std::string("header field ") + headerFieldAt(at) + " differs from the rebuild (byte " +
                          std::to_string(at) + ")";
    else if (size != rebuilt.size() || firstDifference(data, rebuilt.data(), size) != SIZE_MAX)
      result.difference = "the bytes between sections differ from the rebuild";
  }
  result.identical = result.difference.empty();
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace eodmc
