// EODM atlas: a large map as immutable tiles plus one manifest, answering exactly as the single
// map built from the same source would (docs/atlas.md).
//
//   eodm::Atlas atlas = eodm::Atlas::open("city.atlas");  // maps and checks the manifest only
//   double d = atlas.distance(p);                         // maps p's tile on first touch
//
// Points are world coordinates, as for eodm::Map; a point outside the atlas's extent is
// Outside (distance() NaN). Every query is const and thread-safe. A tile is mapped the first
// time a query needs it (under a lock, once); after that a query reads it without a lock. A
// tile that is missing or is not the file the manifest names makes that query throw
// eodm::Error naming the file; the atlas stays usable and a later query tries again.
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

struct AtlasOptions {
  // Hash each tile's bytes when it is first mapped and compare with the manifest (reads the
  // tile once). Off: only its size and its header are checked, O(1).
  bool checkTileHashes = true;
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
  size_t mappedTiles() const;                      // tiles mapped so far
  // Tile i's map, mapped and checked now if it was not yet. Throws Error naming the file.
  const Map& tileMap(size_t i) const;

  // As eodm::Map's calls of the same names, with the same answers as the single map.
  double distance(const double* p, Metric metric = Metric::L1) const;
  Status check(const double* p, double r, Metric metric = Metric::L1) const;
  bool collides(const double* p, double r, Metric metric = Metric::L1) const;
  // The distance and a nearest obstacle: the tile's own closest() where that tile decides,
  // otherwise the neighbouring tile's nearest box, whose black voxel at the nearest point is
  // the node (depth levels()). signedDistance is the distance (0 inside): signed distances
  // across tiles are not implemented yet.
  Hit closest(const double* p, Metric metric = Metric::L1) const;

  void distance(const double* points, size_t n, double* out, Metric metric = Metric::L1) const;
  void check(const double* points, const double* radii, size_t n, Status* out, Metric metric = Metric::L1) const;
  void collides(const double* points, const double* radii, size_t n, bool* out, Metric metric = Metric::L1) const;

 private:
  struct Impl;
  friend struct AtlasQueries;  // atlas_query.cpp
  explicit Atlas(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace eodm
