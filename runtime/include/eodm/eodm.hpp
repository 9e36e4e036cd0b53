// EODM runtime: exact L1 distance and sphere-collision queries against a compiled .eodm map.
//
//   eodm::Map map = eodm::Map::open("scan.eodm");   // maps the file read-only, validates it
//   double p[3] = {1.0, 2.5, 0.75};
//   double d = map.distance(p);                      // exact L1 distance to the nearest obstacle
//   bool hit = map.collides(p, 0.3);                 // r >= distance(p): contact is a collision
//
// Points are `const double*` with dimension() coordinates, in the map's world units (voxels for
// maps compiled from .lin files). Every query is const, thread-safe and allocation-free. The
// world is the closed box [origin, origin + voxelSize * 2^levels]^d; a point outside it, or with
// a NaN coordinate, is reported as Status::Outside (distance() returns NaN for it).
//
// The metric is L1 (the thesis' Manhattan robot): a "sphere" of radius r is the set of points
// within L1 distance r, a diamond in 2D and an octahedron in 3D.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace eodm {

// Every failure to open or validate a map. what() says what is wrong and where (file, byte offset).
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Status : uint8_t { Free, Collision, Outside };

const char* toString(Status s);

// The answer of closest(): the exact distance and one black octree node at exactly that distance.
// How much of a file Map::open checks. Both are safe: after any successful open no query reads
// outside the mapping or loops, whatever the bytes are (a damaged file gives wrong answers).
enum class Verify : uint8_t {
  Header,  // the header, its checksum and every section's bounds: O(1) in the file's size
  Full,    // also every section's checksum and every stored index: O(file size)
};

struct OpenOptions {
  Verify verify = Verify::Header;
  const char* name = nullptr;  // view(): what error messages call the buffer (default "<memory>")
};

struct Hit {
  Status status = Status::Outside;  // Collision when distance == 0, Free otherwise
  double distance = 0.0;            // world units; +inf when the map has no obstacle
  uint64_t morton = 0;              // Morton code of the node's base voxel (finest level)
  int depth = -1;                   // node depth from the root; -1 when there is no node

  bool found() const { return depth >= 0; }
};

class Map {
 public:
  // Maps `path` read-only and shared (MAP_SHARED): processes opening the same file share its
  // pages. Throws Error on anything that is not a well-formed map.
  static Map open(const std::string& path, const OpenOptions& options = {});

  // A map over bytes the caller owns and keeps alive for the Map's lifetime (a build in memory,
  // an embedded resource). Validated exactly like open().
  static Map view(const void* data, size_t size, const OpenOptions& options = {});

  Map(Map&& other) noexcept;
  Map& operator=(Map&& other) noexcept;
  Map(const Map&) = delete;
  Map& operator=(const Map&) = delete;
  ~Map();

  int dimension() const { return dimension_; }
  int levels() const { return levels_; }
  double voxelSize() const { return voxelSize_; }
  const double* origin() const { return origin_; }
  uint64_t leafCount() const { return leafCount_; }
  uint64_t whiteCount() const { return whiteCount_; }
  size_t byteSize() const { return size_; }
  const void* data() const { return data_; }

  // Exact L1 distance from p to the nearest obstacle; 0 inside or on one; +inf when the map has
  // no obstacle; NaN when p is outside the world.
  double distance(const double* p) const;

  // r >= distance(p), answered by the cheapest path that is still exact. Outside: true (a
  // planner must not leave the map); use check() to tell the two apart.
  bool collides(const double* p, double r) const;

  // Free, Collision (r >= distance) or Outside.
  Status check(const double* p, double r) const;

  // The distance and one black node at exactly that distance.
  Hit closest(const double* p) const;

  // Batches: n points packed (dimension() coordinates each), n radii, n results; the same
  // answers as the single-point calls. check() and collides() overlap the memory reads of
  // independent queries, which raises throughput (docs/benchmarks.md, "Latency and throughput");
  // a planner checking a robot's spheres or a motion's samples should pass them together.
  void check(const double* points, const double* radii, size_t n, Status* out) const;
  void collides(const double* points, const double* radii, size_t n, bool* out) const;
  void distance(const double* points, size_t n, double* out) const;

  // The locational code of a node as the thesis writes it: `depth` digits, root first, each
  // 4z+2y+x (base 4 in 2D, base 8 in 3D). "" for the root.
  std::string locationalCode(uint64_t morton, int depth) const;

  // The same without allocating: writes at most `size` bytes including a terminating NUL and
  // returns the code's length (truncated when the length >= size). Depth is clamped to
  // [0, levels()].
  size_t locationalCode(uint64_t morton, int depth, char* buffer, size_t size) const;

  // The deepest tree the format holds (format::kMaxLevels).
  static constexpr int kMaxLevels = 16;

 private:
  Map() = default;
  void release();
  void bind(const void* data, size_t size, const std::string& name, const OpenOptions& options);
  void verifyContents(const std::string& name) const;  // Verify::Full, map_verify.cpp

  // Raw section pointers, set once by bind() after validation (see map_open.cpp).
  const void* data_ = nullptr;
  size_t size_ = 0;
  bool mapped_ = false;
  int dimension_ = 0;
  int levels_ = 0;
  int topLevels_ = 0;
  double origin_[3] = {0, 0, 0};
  double voxelSize_ = 1.0;
  double invVoxelSize_ = 1.0;
  int boundShift_ = 0;
  uint64_t leafCount_ = 0;
  uint64_t whiteCount_ = 0;
  const void* leaves_ = nullptr;     // format::LeafEntry[leafCount_]
  const void* topCells_ = nullptr;   // format::TopCell[2^(d*topLevels)]
  const uint32_t* indexBlocks_ = nullptr;
  uint64_t indexBlockCount_ = 0;     // blocks of 2^d entries
  const void* faces_ = nullptr;      // format::FaceEntry[faceCount_]
  uint64_t faceCount_ = 0;
  const uint32_t* lists_ = nullptr;
  uint64_t listCount_ = 0;
  const int32_t* boxes_ = nullptr;  // lo[d], hi[d] per box
  uint64_t boxCount_ = 0;
  const void* cell1_ = nullptr;
  uint64_t cell1Count_ = 0;
  const void* inner1_ = nullptr;
  uint64_t inner1Count_ = 0;
  const void* cell2_ = nullptr;
  uint64_t cell2Count_ = 0;
  const void* inner2_ = nullptr;
  uint64_t inner2Count_ = 0;

  template <int D>
  friend struct QueryEngine;
};

}  // namespace eodm
