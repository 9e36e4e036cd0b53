#include "octree.hpp"

#include <algorithm>
#include <utility>

namespace eodmc {

namespace {

// Appends the leaves of [begin, end) as the largest aligned blocks (heights in whole levels).
void splitRange(uint64_t begin, uint64_t end, int d, int levels, bool black, LeafSet& out) {
  while (begin < end) {
    int h = levels;
    while (h > 0) {
      const uint64_t span = uint64_t{1} << (d * h);
      if (begin % span == 0 && end - begin >= span) break;
      --h;
    }
    out.leaves.push_back({begin, static_cast<uint8_t>(h), black});
    if (black) ++out.blackCount;
    begin += uint64_t{1} << (d * h);
  }
}

}  // namespace

LeafSet buildOctree(const NodeList& input) {
  const int d = input.dimension;
  const uint64_t world = uint64_t{1} << (d * input.levels);
  std::vector<std::pair<uint64_t, uint64_t>> ranges;
  ranges.reserve(input.nodes.size());
  for (const BlackNode& n : input.nodes)
    ranges.emplace_back(n.morton, n.morton + (uint64_t{1} << (d * (input.levels - n.depth))));
  std::sort(ranges.begin(), ranges.end());

  LeafSet out;
  out.dimension = d;
  out.levels = input.levels;
  uint64_t cursor = 0;  // everything before it has been emitted
  size_t i = 0;
  while (i < ranges.size()) {
    uint64_t begin = ranges[i].first, end = ranges[i].second;
    for (++i; i < ranges.size() && ranges[i].first <= end; ++i) end = std::max(end, ranges[i].second);
    splitRange(cursor, begin, d, input.levels, false, out);
    splitRange(begin, end, d, input.levels, true, out);
    cursor = end;
  }
  splitRange(cursor, world, d, input.levels, false, out);
  return out;
}

}  // namespace eodmc
