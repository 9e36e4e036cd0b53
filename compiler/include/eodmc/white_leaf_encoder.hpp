// Encoding one white leaf of the octree as LeafEntries: the bounds of Fact 4, and either the
// candidate list of Fact 6 or the face functions of Facts 1-3 (math note).
//
// A leaf whose list would be long is split into its 2^d children, up to `maxSplit` levels, when
// that makes every part a short list: near clutter the children's lists are short, and a short
// list is both the smallest and the fastest exact encoding. Otherwise the leaf keeps its face
// functions, unsplit. Split leaves are still sorted by code and tile the leaf, so the leaf index
// needs nothing special; black leaves are never split.
#pragma once

#include <cstdint>
#include <vector>

#include "eodm/format.hpp"
#include "eodmc/box_index.hpp"
#include "eodmc/eodm_builder.hpp"
#include "eodmc/map_image.hpp"
#include "eodmc/region_builder.hpp"

namespace eodmc {

template <int D>
class WhiteLeafEncoder {
 public:
  WhiteLeafEncoder(const BoxIndex<D>& index, const BuildOptions& options, MapImage& image, FunctionStore& store,
                   BuildStats& stats);

  // Appends the entries of the white leaf with base voxel `base` and edge 2^height.
  void encode(const uint32_t* base, int height) { encode(base, height, maxSplit_); }

 private:
  void encode(const uint32_t* base, int height, int splitsLeft);
  // Appends the leaf as candidate lists, split into children where needed; false (with
  // partial output the caller discards) when some part would still need faces.
  bool encodeAsLists(const uint32_t* base, int height, int splitsLeft);
  eodm::format::LeafEntry entryFor(const uint32_t* base, int height, int64_t exact) const;
  // The candidate list of the leaf [lo, lo + 2s] (half voxels) given the rounded centre
  // distance dc, or false when it has more than maxList boxes.
  bool candidates(const int64_t* lo, int64_t s, int64_t dc, size_t limit);
  void emitList(eodm::format::LeafEntry& entry, const int64_t* lo, int64_t s);
  void emitFaces(eodm::format::LeafEntry& entry, const uint32_t* base, const int64_t* centre, int64_t s, int64_t dc,
                 int64_t exact);

  const BoxIndex<D>& index_;
  MapImage& image_;
  RegionBuilder builder_;
  BuildStats& stats_;
  const int shift_;
  const size_t maxList_;
  const size_t maxLongList_;
  const int maxSplit_;
  std::vector<uint32_t> list_;
  std::vector<WeightedBox<D - 1>> projected_;
};

}  // namespace eodmc
