// A lying map that Verify::Full accepts but whose rebuild the file's size cannot justify: one
// List node over a 65536^3 world, its one box grown to `edge` voxels a side from voxel 1 (so
// that it decomposes into millions of octree nodes), its bounds, top cells and lower grid made
// to agree with that box, the header claiming black leaves enough for the decomposition and the
// Build record claiming mixed cells of 2^20 bricks; every checksum right. A few KiB.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <vector>

#include "eodm/crc32c.hpp"
#include "eodm/format.hpp"
#include "eodm_builder.hpp"
#include "compiled_map.hpp"

namespace eodm::test {

inline std::vector<unsigned char> hollowWorldMap(int32_t edge) {
  namespace fmt = eodm::format;
  eodmc::NodeList list;
  list.dimension = 3;
  list.levels = 16;
  list.nodes.push_back({0, 16});  // voxel 0: one box, one brick
  eodmc::BuildOptions options;
  options.maxMixedLevels = 14;  // the whole world one mixed cell
  options.maxMixedBricks = 1u << 20;
  options.threads = 1;
  const eodmc::AlignedBytes bytes = eodmc::serialize(eodmc::buildEodm(list, nullptr, options));
  std::vector<unsigned char> b(bytes.data(), bytes.data() + bytes.size());
  fmt::Header& h = *reinterpret_cast<fmt::Header*>(b.data());
  auto section = [&](fmt::SectionId id) { return b.data() + h.sections[static_cast<uint32_t>(id) - 1].offset; };
  auto size = [&](fmt::SectionId id) { return h.sections[static_cast<uint32_t>(id) - 1].size; };
  int32_t* box = reinterpret_cast<int32_t*>(section(fmt::SectionId::Boxes));
  for (int a = 0; a < 3; ++a) box[a] = 1, box[3 + a] = 1 + edge;
  std::memcpy(section(fmt::SectionId::BoxTree), box, 24);  // one box: its tree is its bounds
  // The one node's bounds (docs/math.md §4): the distance at the world's centre rounded up to the
  // unit, and 0 over the node, which holds the box.
  auto* node = reinterpret_cast<fmt::NodeRecord*>(section(fmt::SectionId::Nodes));
  int64_t centreGap = 0;
  const int64_t centre = int64_t{1} << 16;  // half voxels
  for (int a = 0; a < 3; ++a) centreGap += std::max<int64_t>({0, 2 * int64_t{box[a]} - centre, centre - 2 * int64_t{box[3 + a]}});
  const int64_t unit = int64_t{1} << h.boundShift;
  node->centre = static_cast<uint16_t>((centreGap + unit - 1) / unit);
  node->lower = 0;
  auto* top = reinterpret_cast<fmt::TopCell*>(section(fmt::SectionId::TopCells));
  for (uint64_t i = 0; i < size(fmt::SectionId::TopCells) / 8; ++i) top[i].lower = 0;
  std::fill(section(fmt::SectionId::TopLower), section(fmt::SectionId::TopLower) + size(fmt::SectionId::TopLower), 0);
  h.leafCount = uint64_t{1} << 40;
  h.blackCount = uint64_t{1} << 39;
  h.whiteCount = h.leafCount - h.blackCount;
  for (uint32_t i = 0; i < h.sectionCount; ++i)
    h.sections[i].crc32c = eodm::crc32c::compute(b.data() + h.sections[i].offset, h.sections[i].size);
  h.headerCrc = 0;
  h.headerCrc = eodm::crc32c::compute(&h, sizeof h);
  return b;
}

}  // namespace eodm::test
