// How a source is cut into an atlas's tiles (docs/atlas.md, "Tiles"): the grid, each tile's own
// part and reach, and every source node clipped to every reach it meets. The builder, the
// update's digests and the tile lists all walk the source through forEachPiece, so that the
// piece a digest covers is the piece a tile is compiled from.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "eodm/morton.hpp"
#include "eodmc/node_list.hpp"

namespace eodmc {

struct TileGrid {
  int d = 0, k = 0;
  int64_t edge = 1, world = 1, halo = 0;
  uint32_t extentLo[3] = {0, 0, 0}, extentHi[3] = {0, 0, 0};
  uint32_t lo[3] = {0, 0, 0}, dims[3] = {1, 1, 1};
  uint64_t count = 1;

  bool first(int a, int64_t t) const { return t == lo[a]; }
  bool last(int a, int64_t t) const { return t + 1 == int64_t{lo[a]} + dims[a]; }
  // The tile's own part of the world: the first and last tiles along an axis own the world
  // beyond the grid too, so that obstacles outside the extent (the padding of `--unknown
  // occupied`) belong to a tile.
  int64_t ownLo(int a, int64_t t) const { return first(a, t) ? 0 : t * edge; }
  int64_t ownHi(int a, int64_t t) const { return last(a, t) ? world : (t + 1) * edge; }
  // Where the tile's obstacles are complete: its own part grown by the halo, in the world.
  int64_t reachLo(int a, int64_t t) const { return std::max<int64_t>(0, ownLo(a, t) - halo); }
  int64_t reachHi(int a, int64_t t) const { return std::min<int64_t>(world, ownHi(a, t) + halo); }
  // The tile map's extent: the tile grown by the halo, clipped to the extent.
  uint32_t extentLoOf(int a, int64_t t) const { return static_cast<uint32_t>(std::max<int64_t>(extentLo[a], t * edge - halo)); }
  uint32_t extentHiOf(int a, int64_t t) const {
    return static_cast<uint32_t>(std::min<int64_t>(extentHi[a], (t + 1) * edge + halo));
  }

  void position(uint64_t i, int64_t* t) const {
    for (int a = 0; a < 3; ++a) {
      t[a] = a < d ? lo[a] + static_cast<int64_t>(i % dims[a]) : 0;
      if (a < d) i /= dims[a];
    }
  }
  uint64_t index(const int64_t* t) const {
    uint64_t i = 0;
    for (int a = d - 1; a >= 0; --a) i = i * dims[a] + static_cast<uint64_t>(t[a] - lo[a]);
    return i;
  }
};

// The grid of tiles of 2^tileLevels voxels (clamped to the world) meeting the source's extent.
// Throws InputError past the manifest's limit on tiles.
TileGrid tileGridOf(const NodeList& source, int tileLevels, uint32_t halo);

// One source node's part inside one tile's reach: the voxel box [lo, hi), and whether it is the
// whole node (then the node itself goes into the tile's list, else the boxes tiling the part).
struct TilePiece {
  uint64_t tile;
  const BlackNode* node;
  uint32_t lo[3], hi[3];
  bool whole;
};

// Calls visit(const TilePiece&) for every source node and every tile whose reach it meets with
// volume, in source order.
template <class Visit>
void forEachPiece(const NodeList& source, const TileGrid& g, Visit&& visit) {
  for (const BlackNode& n : source.nodes) {
    uint32_t base[3] = {0, 0, 0};
    if (g.d == 2) eodm::morton::decode<2>(n.morton, base);
    else eodm::morton::decode<3>(n.morton, base);
    const int64_t size = int64_t{1} << (source.levels - n.depth);
    int64_t from[3] = {0, 0, 0}, to[3] = {0, 0, 0};
    for (int a = 0; a < g.d; ++a) {
      // Tiles whose reach may meet the node, one more each side (the ends' reach is longer).
      from[a] = std::max<int64_t>(g.lo[a], ((base[a] - g.halo) >> g.k) - 1);
      to[a] = std::min<int64_t>(int64_t{g.lo[a]} + g.dims[a] - 1, ((base[a] + size + g.halo) >> g.k) + 1);
      if (from[a] > to[a]) from[a] = to[a] = base[a] < g.lo[a] * g.edge ? g.lo[a] : int64_t{g.lo[a]} + g.dims[a] - 1;
    }
    int64_t t[3] = {from[0], from[1], from[2]};
    while (true) {
      TilePiece piece{0, &n, {0, 0, 0}, {0, 0, 0}, true};
      bool meets = true;
      for (int a = 0; a < g.d; ++a) {
        const int64_t l = std::max<int64_t>(base[a], g.reachLo(a, t[a]));
        const int64_t h = std::min<int64_t>(base[a] + size, g.reachHi(a, t[a]));
        meets &= l < h;
        piece.whole &= l == base[a] && h == base[a] + size;
        piece.lo[a] = static_cast<uint32_t>(l), piece.hi[a] = static_cast<uint32_t>(std::max(l, h));
      }
      if (meets) {
        piece.tile = g.index(t);
        visit(piece);
      }
      int a = 0;
      while (a < g.d && ++t[a] > to[a]) t[a] = from[a], ++a;
      if (a == g.d) break;
    }
  }
}

// Calls visit(tile) for every tile whose reach holds the voxel v (forEachPiece's pieces of a
// one-voxel node, without the node): where a point cloud's streamed plan buckets a point.
template <class Visit>
void forEachTileReaching(const TileGrid& g, const uint32_t* v, Visit&& visit) {
  int64_t from[3] = {0, 0, 0}, to[3] = {0, 0, 0};
  for (int a = 0; a < g.d; ++a) {
    from[a] = std::max<int64_t>(g.lo[a], ((int64_t{v[a]} - g.halo) >> g.k) - 1);
    to[a] = std::min<int64_t>(int64_t{g.lo[a]} + g.dims[a] - 1, ((int64_t{v[a]} + 1 + g.halo) >> g.k) + 1);
    while (from[a] <= to[a] && !(g.reachLo(a, from[a]) <= v[a] && v[a] < g.reachHi(a, from[a]))) ++from[a];
    while (to[a] >= from[a] && !(g.reachLo(a, to[a]) <= v[a] && v[a] < g.reachHi(a, to[a]))) --to[a];
    if (from[a] > to[a]) return;
  }
  int64_t t[3] = {from[0], from[1], from[2]};
  while (true) {
    visit(g.index(t));
    int a = 0;
    while (a < g.d && ++t[a] > to[a]) t[a] = from[a], ++a;
    if (a == g.d) break;
  }
}

// What a tile's record says of its own obstacles, gathered piece by piece: the bounding box of
// the pieces' parts inside the tile's own part.
struct OwnBounds {
  bool any = false;
  uint32_t lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  void add(const TileGrid& g, const int64_t* t, const TilePiece& piece);
};

// The node lists of the tiles `wanted` marks (indexed like the grid; others stay empty), in the
// source's frame, each with its tile's extent.
std::vector<NodeList> tileLists(const NodeList& source, const TileGrid& g, const std::vector<bool>& wanted);

}  // namespace eodmc
