#include "atlas_tile_digest.hpp"

#include <cstring>

#include "eodm/format.hpp"

namespace eodmc {

namespace fmt = eodm::format;
using fmt::detail::avalanche;
using fmt::detail::rotl;

namespace {

// Raised whenever what the digest covers, or how, changes: every tile is then recompiled once.
constexpr uint64_t kDigestVersion = 1;

struct Accumulator {
  uint64_t pieces = 0, a = 0, b = 0;
};

// A voxel box as two 64-bit keys (coordinates are at most 2^16: 20 bits each) mixed into two
// independent lanes.
void addBox(Accumulator& acc, const uint32_t* lo, const uint32_t* hi) {
  const uint64_t k1 = uint64_t{lo[0]} | uint64_t{lo[1]} << 20 | uint64_t{lo[2]} << 40;
  const uint64_t k2 = uint64_t{hi[0]} | uint64_t{hi[1]} << 20 | uint64_t{hi[2]} << 40;
  acc.a += avalanche(k1 ^ avalanche(k2 + 0x9e3779b97f4a7c15ull));
  acc.b += avalanche(k2 ^ rotl(avalanche(k1 + 0xc2b2ae3d27d4eb4full), 29));
  ++acc.pieces;
}

uint64_t bitsOf(double v) {
  uint64_t w;
  std::memcpy(&w, &v, sizeof w);
  return w;
}


// The digest of tile i from its pieces' accumulator.
fmt::ContentHash digestOf(const NodeList& source, const TileGrid& g, uint64_t i, const BuildOptions& build,
                          const Accumulator& acc) {
  int64_t t[3];
  g.position(i, t);
  std::vector<uint64_t> words{kDigestVersion, fmt::kVersionMajor, fmt::kVersionMinor, uint64_t(g.d), uint64_t(source.levels),
                              bitsOf(source.voxelSize), source.sourceFlags, bitsOf(source.occupiedThreshold)};
  for (int a = 0; a < 3; ++a) {
    words.push_back(bitsOf(source.origin[a]));
    if (a >= g.d) continue;
    words.insert(words.end(), {uint64_t(t[a]), uint64_t(g.ownLo(a, t[a])), uint64_t(g.ownHi(a, t[a])),
                               uint64_t(g.reachLo(a, t[a])), uint64_t(g.reachHi(a, t[a])), g.extentLoOf(a, t[a]),
                               g.extentHiOf(a, t[a])});
  }
  words.insert(words.end(), {build.maxListLength, uint64_t(int64_t(build.maxSplitLevels)), build.maxLongListLength,
                             build.maxBrickListLength, uint64_t(int64_t(build.maxMixedLevels)), build.maxMixedBricks});
  words.insert(words.end(), {acc.pieces, acc.a, acc.b});
  return fmt::contentHash(words.data(), words.size() * sizeof(uint64_t));
}

}  // namespace

std::vector<TileSummary> summarizeTiles(const NodeList& source, const TileGrid& g, const BuildOptions& build) {
  std::vector<Accumulator> acc(g.count);
  std::vector<TileSummary> out(g.count);
  forEachPiece(source, g, [&](const TilePiece& piece) {
    addBox(acc[piece.tile], piece.lo, piece.hi);
    int64_t t[3];
    g.position(piece.tile, t);
    out[piece.tile].own.add(g, t, piece);
  });
  for (uint64_t i = 0; i < g.count; ++i) out[i].source = digestOf(source, g, i, build, acc[i]);
  return out;
}

TileSummary summarizeTile(const NodeList& source, const TileGrid& g, uint64_t i, const BuildOptions& build) {
  Accumulator acc;
  TileSummary out;
  int64_t t[3];
  g.position(i, t);
  forEachPiece(source, g, [&](const TilePiece& piece) {
    if (piece.tile != i) return;
    addBox(acc, piece.lo, piece.hi);
    out.own.add(g, t, piece);
  });
  out.source = digestOf(source, g, i, build, acc);
  return out;
}

}  // namespace eodmc
