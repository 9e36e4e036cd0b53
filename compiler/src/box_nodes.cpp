#include "box_nodes.hpp"

#include <algorithm>

#include "eodm/morton.hpp"

namespace eodmc {

namespace {

// Calls emit(base, depth) for each maximal node inside [lo, hi), in Morton order, until it returns false.
template <class Emit>
bool cover(int d, int levels, const uint32_t* lo, const uint32_t* hi, const uint32_t* base, int depth, Emit& emit) {
  const uint32_t size = 1u << (levels - depth);
  bool inside = true, meets = true;
  for (int a = 0; a < d; ++a) {
    inside &= base[a] >= lo[a] && base[a] + size <= hi[a];
    meets &= base[a] < hi[a] && base[a] + size > lo[a];
  }
  if (!meets) return true;
  if (inside) return emit(base, depth);
  const uint32_t half = size / 2;
  for (int c = 0; c < (1 << d); ++c) {
    uint32_t child[3] = {0, 0, 0};
    for (int a = 0; a < d; ++a) child[a] = base[a] + (((c >> a) & 1) ? half : 0);
    if (!cover(d, levels, lo, hi, child, depth + 1, emit)) return false;
  }
  return true;
}

}  // namespace

bool appendBoxNodes(NodeList& list, const uint32_t* lo, const uint32_t* hi, uint64_t maxNodes) {
  const uint32_t root[3] = {0, 0, 0};
  const int d = list.dimension;
  auto append = [&](const uint32_t* base, int depth) {
    if (list.nodes.size() >= maxNodes) return false;
    list.nodes.push_back({d == 2 ? eodm::morton::encode<2>(base) : eodm::morton::encode<3>(base), depth});
    return true;
  };
  return cover(d, list.levels, lo, hi, root, 0, append);
}

uint64_t boxNodeCount(int dimension, int levels, const uint32_t* lo, const uint32_t* hi, uint64_t maxNodes) {
  const uint32_t root[3] = {0, 0, 0};
  uint64_t count = 0;
  auto tally = [&](const uint32_t*, int) { return count++ < maxNodes; };
  cover(dimension, levels, lo, hi, root, 0, tally);
  return count;
}

void appendPaddingNodes(NodeList& list) {
  if (!list.extent) return;
  const uint32_t edge = uint32_t{1} << list.levels;
  // Axis by axis: the slabs below and above the extent, across what earlier axes left.
  uint32_t lo[3] = {0, 0, 0}, hi[3] = {edge, edge, edge};
  for (int a = 0; a < list.dimension; ++a) {
    uint32_t slabLo[3], slabHi[3];
    std::copy(lo, lo + 3, slabLo);
    std::copy(hi, hi + 3, slabHi);
    if (list.extent->lo[a] > 0) {
      slabHi[a] = list.extent->lo[a];
      appendBoxNodes(list, slabLo, slabHi);
    }
    if (list.extent->hi[a] < edge) {
      slabLo[a] = list.extent->hi[a], slabHi[a] = edge;
      appendBoxNodes(list, slabLo, slabHi);
    }
    lo[a] = list.extent->lo[a], hi[a] = list.extent->hi[a];
  }
}

}  // namespace eodmc
