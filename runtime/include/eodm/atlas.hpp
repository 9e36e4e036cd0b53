// EODM atlas: a large map as immutable tiles plus one manifest, answering exactly as the single
// map built from the same source would (docs/atlas.md).
//
//   eodm::Atlas atlas = eodm::Atlas::open("city.atlas");  // maps and checks the manifest only
//   double d = atlas.distance(p);                         // maps p's tile on first touch
//
// Points are world coordinates, as for eodm::Map; a point outside the atlas's extent is
// Outside (distance() NaN). Every query is const and thread-safe. A tile is mapped the first
// time a query needs it (under a lock, once); after that a query reads it without a lock. A
// tile that is missing (TileMissing) or is not the file the manifest names makes that query
// throw eodm::Error naming the file; the atlas stays usable and a later query tries again.
//
// An atlas changes by generations (eodmc atlas update, pull): new tiles, then a new manifest
// renamed into place. An open Atlas keeps answering from the generation it opened, whose files
// are never rewritten, until refresh() moves it to the newest (docs/atlas.md, "Updates").
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "eodm/eodm.hpp"

namespace eodm {

namespace format {
struct AtlasHeader;
struct TileRecord;
}  // namespace format

// What a query throws when a tile it needs has no file (DIR/tiles/<hash>.eodm does not exist): an
// Error naming the file, which also says which tile. A caller that fetches tiles on demand (the
// viewer's page, a robot that pulls only the tiles around it) places the file and asks again.
class TileMissing : public Error {
 public:
  TileMissing(size_t tile, const std::string& what) : Error(what), tile_(tile) {}
  size_t tile() const { return tile_; }

 private:
  size_t tile_;
};

struct AtlasOptions {
  // Hash each tile's bytes when it is first mapped and compare with the manifest (reads the
  // tile once). Off: only its size and its header are checked, O(1).
  bool checkTileHashes = true;
  // 0: the current generation, DIR/manifest.eodm-atlas. Otherwise that generation as kept in
  // DIR/generations/ (until eodmc atlas gc removes it); refresh() then never moves.
  uint64_t generation = 0;
  // 0: tiles stay mapped once touched. Otherwise mapping a tile that brings the mapped bytes
  // past this unmaps the least recently used tiles first (docs/atlas.md, "Threads"); tiles in
  // use by a query at that moment stay mapped until it ends, so the cap may be passed by them.
  uint64_t maxMappedBytes = 0;
};

class Atlas {
 public:
  // Maps DIR/manifest.eodm-atlas and validates it (header, checksums, every record); maps no
  // tile. Throws Error naming the file and byte on anything that is not a well-formed manifest.
  static Atlas open(const std::string& dir, const AtlasOptions& options = {});

  Atlas(Atlas&& other) noexcept;
  Atlas& operator=(Atlas&& other) noexcept;
  Atlas(const Atlas&) = delete;
  Atlas& operator=(const Atlas&) = delete;
  ~Atlas();

  int dimension() const;
  int levels() const;
  double voxelSize() const;
  const double* origin() const;
  void extent(double* lo, double* hi) const;  // world units, as Map::extent
  const format::AtlasHeader& header() const;
  size_t tileCount() const;
  const format::TileRecord& tile(size_t i) const;  // i < tileCount(), row-major over the grid
  std::string tilePath(size_t i) const;            // DIR/tiles/<hash>.eodm
  uint64_t generation() const;                     // the manifest's generation
  size_t mappedTiles() const;                      // tiles mapped now
  uint64_t mappedBytes() const;                    // their bytes
  // Tile i's map, mapped and checked now if it was not yet. Throws Error naming the file. The
  // reference lasts until refresh() or, under maxMappedBytes, until another tile is mapped.
  const Map& tileMap(size_t i) const;
  // Tile i's map if it is mapped now, else nullptr; never maps it. The pointer lasts as
  // tileMap()'s reference does.
  const Map* mappedTile(size_t i) const;

  // Moves to the newest generation: reopens DIR/manifest.eodm-atlas if it was replaced since,
  // checks it as open() does, and keeps the tiles mapped that the new generation names too
  // (the same file). True when it moved. On any error it throws and stays where it was. Not
  // const: no query of this Atlas may run during it (between queries; threads that share an
  // Atlas pause theirs, e.g. with a std::shared_mutex, or each holds its own Atlas).
  bool refresh();

  // As eodm::Map's calls of the same names, with the same answers as the single map.
  double distance(const double* p, Metric metric = Metric::L1) const;
  Status check(const double* p, double r, Metric metric = Metric::L1) const;
  bool collides(const double* p, double r, Metric metric = Metric::L1) const;
  // The distance and a nearest obstacle: the tile's own closest() where that tile decides,
  // otherwise the neighbouring tile's nearest box, whose black voxel at the nearest point is
  // the node (depth levels()). Inside an obstacle, as Map::closest: signedDistance and point
  // are the signed distance and a nearest free point, found across tiles as signedDistance().
  Hit closest(const double* p, Metric metric = Metric::L1) const;
  // As Map::signedDistance (docs/math.md §10): the distance outside obstacles, minus the
  // distance to the nearest free point of the extent inside one (-inf when there is none), NaN
  // outside the map; the free point may lie in any tile (docs/atlas.md, "Signed distance").
  double signedDistance(const double* p, Metric metric = Metric::L1) const;
  // As Map::gradient, with its tie rule: from the tile whose answer it is, or from closest().
  bool gradient(const double* p, Metric metric, double* g) const;

  void distance(const double* points, size_t n, double* out, Metric metric = Metric::L1) const;
  void check(const double* points, const double* radii, size_t n, Status* out, Metric metric = Metric::L1) const;
  void collides(const double* points, const double* radii, size_t n, bool* out, Metric metric = Metric::L1) const;
  void signedDistance(const double* points, size_t n, double* out, Metric metric = Metric::L1) const;

  // As Map::firstContact and Map::collides(from, to, r, metric) (docs/math.md §11): a sphere
  // swept from `from` to `to` across tiles, the same answers for the same input (bad end
  // points and radii too), the least t of contact within 1e-9 (docs/atlas.md, "Motions").
  Motion firstContact(const double* from, const double* to, double r, Metric metric = Metric::L1) const;
  bool collides(const double* from, const double* to, double r, Metric metric) const;
  void firstContact(const double* from, const double* to, const double* radii, size_t n, Motion* out,
                    Metric metric) const;
  void collides(const double* from, const double* to, const double* radii, size_t n, bool* out, Metric metric) const;

 private:
  struct Impl;
  friend struct AtlasQueries;  // atlas_query.cpp
  explicit Atlas(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace eodm
