#include "black_box_merger.hpp"

#include <algorithm>
#include <array>

#include "eodm/morton.hpp"

namespace eodmc {

namespace {

// One pass along `axis`: sorts by the cross-section, then by position, and joins runs.
template <int D>
bool mergeAlong(std::vector<Box<D>>& boxes, int axis) {
  auto key = [axis](const Box<D>& b) {
    std::array<int32_t, 2 * D> k{};
    int j = 0;
    for (int a = 0; a < D; ++a)
      if (a != axis) k[j++] = b.lo[a], k[j++] = b.hi[a];
    k[j++] = b.lo[axis];
    k[j++] = b.hi[axis];
    return k;
  };
  std::sort(boxes.begin(), boxes.end(), [&](const Box<D>& x, const Box<D>& y) { return key(x) < key(y); });
  auto sameSection = [axis](const Box<D>& x, const Box<D>& y) {
    for (int a = 0; a < D; ++a)
      if (a != axis && (x.lo[a] != y.lo[a] || x.hi[a] != y.hi[a])) return false;
    return true;
  };
  size_t out = 0;
  bool merged = false;
  for (size_t i = 0; i < boxes.size(); ++i) {
    if (out > 0 && sameSection(boxes[out - 1], boxes[i]) && boxes[out - 1].hi[axis] == boxes[i].lo[axis]) {
      boxes[out - 1].hi[axis] = boxes[i].hi[axis];
      merged = true;
    } else {
      boxes[out++] = boxes[i];
    }
  }
  boxes.resize(out);
  return merged;
}

}  // namespace

template <int D>
std::vector<Box<D>> mergeBlackLeaves(const LeafSet& set) {
  std::vector<Box<D>> boxes;
  boxes.reserve(set.blackCount);
  for (const Leaf& l : set.leaves) {
    if (!l.black) continue;
    uint32_t base[D];
    eodm::morton::decode<D>(l.morton, base);
    Box<D> b;
    for (int a = 0; a < D; ++a) {
      b.lo[a] = static_cast<int32_t>(base[a]);
      b.hi[a] = static_cast<int32_t>(base[a] + (1u << l.height));
    }
    boxes.push_back(b);
  }
  // A few rounds suffice in practice; each round can only reduce the count.
  for (int round = 0; round < 3; ++round) {
    bool any = false;
    for (int a = 0; a < D; ++a) any |= mergeAlong(boxes, a);
    if (!any) break;
  }
  return boxes;
}

template std::vector<Box<2>> mergeBlackLeaves<2>(const LeafSet&);
template std::vector<Box<3>> mergeBlackLeaves<3>(const LeafSet&);

}  // namespace eodmc
