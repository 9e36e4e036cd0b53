#include "atlas_tiling.hpp"

#include <string>

#include "box_nodes.hpp"
#include "eodmc/input_error.hpp"

namespace eodmc {

namespace {

// A manifest holds a record per tile; past this a larger --tile-size is the answer.
constexpr uint64_t kMaxTiles = uint64_t{1} << 22;

}  // namespace

TileGrid tileGridOf(const NodeList& source, int tileLevels, uint32_t halo) {
  TileGrid g;
  g.d = source.dimension;
  g.k = std::min(std::max(tileLevels, 0), source.levels);
  g.edge = int64_t{1} << g.k;
  g.world = int64_t{1} << source.levels;
  g.halo = std::min<int64_t>(halo, g.world);
  for (int a = 0; a < g.d; ++a) {
    g.extentLo[a] = source.extent ? source.extent->lo[a] : 0;
    g.extentHi[a] = source.extent ? source.extent->hi[a] : static_cast<uint32_t>(g.world);
    g.lo[a] = g.extentLo[a] >> g.k;
    g.dims[a] = ((g.extentHi[a] - 1) >> g.k) - g.lo[a] + 1;
    g.count *= g.dims[a];
  }
  if (g.count > kMaxTiles)
    throw InputError("atlas: " + std::to_string(g.count) + " tiles of " + std::to_string(g.edge) + " voxels; at most " +
                     std::to_string(kMaxTiles) + ": choose a larger --tile-size");
  return g;
}

void OwnBounds::add(const TileGrid& g, const int64_t* t, const TilePiece& piece) {
  int64_t l[3], h[3];
  for (int a = 0; a < g.d; ++a) {
    l[a] = std::max<int64_t>(piece.lo[a], g.ownLo(a, t[a]));
    h[a] = std::min<int64_t>(piece.hi[a], g.ownHi(a, t[a]));
    if (l[a] >= h[a]) return;
  }
  for (int a = 0; a < g.d; ++a) {
    lo[a] = any ? std::min<uint32_t>(lo[a], static_cast<uint32_t>(l[a])) : static_cast<uint32_t>(l[a]);
    hi[a] = any ? std::max<uint32_t>(hi[a], static_cast<uint32_t>(h[a])) : static_cast<uint32_t>(h[a]);
  }
  any = true;
}

std::vector<NodeList> tileLists(const NodeList& source, const TileGrid& g, const std::vector<bool>& wanted) {
  std::vector<NodeList> lists(g.count);
  for (uint64_t i = 0; i < g.count; ++i) {
    if (!wanted[i]) continue;
    NodeList& l = lists[i];
    l.dimension = source.dimension;
    l.levels = source.levels;
    std::copy(source.origin, source.origin + 3, l.origin);
    l.voxelSize = source.voxelSize;
    l.sourceFlags = source.sourceFlags;
    l.occupiedThreshold = source.occupiedThreshold;
    int64_t t[3];
    g.position(i, t);
    Extent e;
    for (int a = 0; a < g.d; ++a) e.lo[a] = g.extentLoOf(a, t[a]), e.hi[a] = g.extentHiOf(a, t[a]);
    l.extent = e;
  }
  forEachPiece(source, g, [&](const TilePiece& piece) {
    if (!wanted[piece.tile]) return;
    NodeList& l = lists[piece.tile];
    if (piece.whole) l.nodes.push_back(*piece.node);
    else appendBoxNodes(l, piece.lo, piece.hi);
  });
  return lists;
}

}  // namespace eodmc
