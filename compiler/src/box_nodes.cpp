#include "eodmc/box_nodes.hpp"

#include "eodm/morton.hpp"

namespace eodmc {

namespace {

void cover(NodeList& list, const uint32_t* lo, const uint32_t* hi, const uint32_t* base, int depth) {
  const int d = list.dimension;
  const uint32_t size = 1u << (list.levels - depth);
  bool inside = true, meets = true;
  for (int a = 0; a < d; ++a) {
    inside &= base[a] >= lo[a] && base[a] + size <= hi[a];
    meets &= base[a] < hi[a] && base[a] + size > lo[a];
  }
  if (!meets) return;
  if (inside) {
    list.nodes.push_back({d == 2 ? eodm::morton::encode<2>(base) : eodm::morton::encode<3>(base), depth});
    return;
  }
  const uint32_t half = size / 2;
  for (int c = 0; c < (1 << d); ++c) {
    uint32_t child[3] = {0, 0, 0};
    for (int a = 0; a < d; ++a) child[a] = base[a] + (((c >> a) & 1) ? half : 0);
    cover(list, lo, hi, child, depth + 1);
  }
}

}  // namespace

void appendBoxNodes(NodeList& list, const uint32_t* lo, const uint32_t* hi) {
  const uint32_t root[3] = {0, 0, 0};
  cover(list, lo, hi, root, 0);
}

}  // namespace eodmc
