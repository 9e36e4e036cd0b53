// Building the distance function of a K-dimensional region (a white leaf's face, K = d-1, and
// recursively the edges of its cells) from the weighted obstacle projections that can reach it.
//
// The construction is docs/math.md §1-3 applied one dimension at a time, in exact
// integer arithmetic (half voxels):
//   * Split the region into 2^K quadrants until, in each, the lowest projection touching it
//     covers all of it: there the nearest height eta is constant (§2's Z-buffer). Heavier
//     projections that only partly cover the cell are never below eta, so they drop out.
//   * A cell then keeps eta and, for each of its 2K faces, the function of the projections
//     lying wholly beyond that face, one dimension down, their weights grown by the normal gap
//     (§1 inside the plane). At K = 0 that function is a single number.
//   * Anything whose value cannot fall below `cap` is dropped (§4's exact pruning): the
//     caller guarantees that values at or above the cap are never the answer.
// Identical nodes are stored once (hash-consing): the functions are highly repetitive.
#pragma once

#include <cstdint>
#include <vector>

#include "eodm/format.hpp"
#include "box.hpp"
#include "function_store.hpp"

namespace eodmc {

// An upper bound on the answer that varies over the region (§4 at the face level): for a
// face point q the leaf's distance never exceeds base + L1(q, point). Regions whose function
// stays at or above it everywhere are dropped.
template <int K>
struct Anchor {
  int64_t base;
  int64_t point[K];
};

struct BuiltFunction {
  uint32_t ref = eodm::format::kNoRef;
  int64_t min = kFar;  // minimum of the stored function over the region (half voxels)
};

class RegionBuilder {
 public:
  explicit RegionBuilder(FunctionStore& store) : store_(store) {}

  // The function over the region [lo, lo+size]^K (half voxels) of the projections `boxes`;
  // values >= cap (and, with an anchor, >= its bound) are not kept. `boxes` is consumed.
  template <int K>
  BuiltFunction build(const int64_t* lo, int64_t size, std::vector<WeightedBox<K>>& boxes, int64_t cap,
                      const Anchor<K>* anchor);

 private:
  // The region's heights vary: the function of each of its 2^K quadrants, under one inner node.
  template <int K>
  BuiltFunction split(const int64_t* lo, int64_t size, const std::vector<WeightedBox<K>>& boxes, int64_t cap,
                      const Anchor<K>* anchor);
  // The region has one height `eta`: a cell of eta and the functions on its faces.
  template <int K>
  BuiltFunction cell(const int64_t* lo, int64_t size, const std::vector<WeightedBox<K>>& boxes, int64_t eta,
                     int64_t cap);

  FunctionStore& store_;
};

}  // namespace eodmc
