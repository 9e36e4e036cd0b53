// EODM runtime: exact L1 distance and sphere-collision queries against a compiled .eodm map.
//
//   eodm::Map map = eodm::Map::open("scan.eodm");   // maps the file read-only, validates it
//   double p[3] = {1.0, 2.5, 0.75};
//   double d = map.distance(p);                      // exact L1 distance to the nearest obstacle
//   bool hit = map.collides(p, 0.3);                 // r >= distance(p): contact is a collision
//
// Points are `const double*` with dimension() coordinates, in the map's world units (voxels for
// maps compiled from .lin files). Every query is const, thread-safe and allocation-free. The
// map answers in its extent (extent(): the part of the world its source describes); a point
// outside it, or with a NaN coordinate, is reported as Status::Outside (distance() returns NaN).
//
// Two metrics, both exact: L1 (the thesis' Manhattan robot, the default: a "sphere" of radius r is
// a diamond in 2D and an octahedron in 3D) and Euclidean (round spheres, what robots live in),
// chosen per call with eodm::Metric. docs/math.md §8 says how the Euclidean answers are found.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace eodm {

namespace detail {
template <int D>
class ObstacleVerifier;  // Verify::Full's geometry (runtime/src/obstacle_verifier.hpp)
}

namespace format {
struct Header;
struct NodeRecord;
struct TopCell;
struct Brick;
struct FaceEntry;
struct Cell1;
struct Inner1;
struct Cell2;
struct Inner2;
}  // namespace format

// Every failure to open or validate a map. what() says what is wrong and where (file, byte offset).
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Status : uint8_t { Free, Collision, Outside };

// The distance a query measures. L1 is the thesis' metric and every call's default.
enum class Metric : uint8_t { L1, Euclidean };

const char* toString(Status s);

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

// The answer of closest(): the exact distance and one black octree node at exactly that distance.
struct Hit {
  Status status = Status::Outside;  // Collision when distance == 0, Free otherwise
  double distance = 0.0;            // world units; +inf when the map has no obstacle
  double signedDistance = 0.0;      // signedDistance(p): distance outside, <= 0 inside
  uint64_t morton = 0;              // Morton code of the node's base voxel (finest level)
  int depth = -1;                   // node depth from the root; -1 when there is no node
  // The nearest surface point, world units, valid when found() (unused axes 0): outside an
  // obstacle a nearest obstacle point, inside one a nearest free point (p itself on a surface,
  // and inside when the extent holds no free point).
  double point[3] = {0, 0, 0};

  bool found() const { return depth >= 0; }
};

// The answer of a motion check: where a sphere swept along a segment first touches an obstacle.
struct Motion {
  // Collision: it touches at t; Outside: it leaves the extent at t first (or an end point is
  // outside the map or not finite: t 0); Free: neither, t NaN.
  Status status = Status::Outside;
  double t = 0.0;  // the parameter of the point from + t (to - from), in [0, 1]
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

  int dimension() const { return s_.dimension; }
  int levels() const { return s_.levels; }
  double voxelSize() const { return s_.voxelSize; }
  const double* origin() const { return s_.origin; }
  // The source's extent, world coordinates of its low and high corners (dimension() values
  // each): a grid's image, a scan's crop, a .lin file's world. A point outside it is outside
  // the map, even where the octree's cube goes on.
  void extent(double* lo, double* hi) const {
    for (int a = 0; a < s_.dimension; ++a)
      lo[a] = s_.origin[a] + s_.extentLo[a] * s_.voxelSize, hi[a] = s_.origin[a] + s_.extentHi[a] * s_.voxelSize;
  }
  uint64_t leafCount() const { return s_.leafCount; }    // leaves of the canonical octree
  uint64_t whiteCount() const { return s_.whiteCount; }
  uint64_t nodeCount() const { return s_.t.nodeCount; }  // stored nodes (leaves and bricks)
  size_t byteSize() const { return s_.size; }
  const void* data() const { return s_.data; }

  // The validated header, for tools that print it (eodmc info, verify).
  const format::Header& header() const;

  // Exact L1 distance from p to the nearest obstacle; 0 inside or on one; +inf when the map has
  // no obstacle; NaN when p is outside the world.
  double distance(const double* p) const;

  // r >= distance(p), answered by the cheapest path that is still exact. Outside: true (a
  // planner must not leave the map); use check() to tell the two apart.
  // Radii: a NaN or negative r fails closed. At every point of the map it is a Collision (as
  // if r were infinite), in check() and collides(), single and batch, L1 and Euclidean; outside
  // the map it is still Outside. A bad number never answers Free.
  bool collides(const double* p, double r) const;

  // Free, Collision (r >= distance) or Outside.
  Status check(const double* p, double r) const;

  // The distance and one black node at exactly that distance, with a nearest point on it.
  Hit closest(const double* p) const;

  // The same in either metric. Euclidean: distance() is the exact Euclidean distance to the
  // nearest obstacle point, check() and collides() test round spheres (contact is a collision).
  double distance(const double* p, Metric metric) const;
  bool collides(const double* p, double r, Metric metric) const;
  Status check(const double* p, double r, Metric metric) const;
  Hit closest(const double* p, Metric metric) const;

  // A lower bound of distance(p, metric) from the one byte the map keeps for p's cell of its
  // lower grid (docs/format.md, TopLower): one read, from a table small enough to stay in the
  // cache. It holds at every point of that cell, so the ball of that radius around p is free of
  // obstacles. 0 where the byte says nothing (near obstacles, inside them, files before 2.2);
  // NaN outside the map. For broad phases that need a free ball fast (eodm::robot's motion check).
  double distanceLowerBound(const double* p, Metric metric = Metric::L1) const;

  // The signed distance (docs/math.md §10): distance(p, metric) outside obstacles; inside one,
  // minus the distance from p to the nearest free point, 0 on a surface. Free points are the
  // points of the extent that no obstacle holds (unknown space is free or an obstacle as the
  // build's --unknown rule made it; beyond the extent is outside the map and neither). -inf
  // inside when the extent holds no free point; NaN outside the map. Exact in both metrics.
  double signedDistance(const double* p, Metric metric = Metric::L1) const;
  void signedDistance(const double* points, size_t n, double* out, Metric metric = Metric::L1) const;

  // The gradient of the signed distance, a unit vector in `metric`'s norm pointing away from
  // obstacles: outside, from a nearest obstacle point to p; inside, from p to a nearest free
  // point, so that moving along it leaves the obstacle. On a surface (signed distance 0) it is
  // the sum of the directions to the centres of the free voxels that touch p, or the first of
  // them when they cancel. Where several points are nearest (a medial surface) it is the vector
  // of one of them; in L1 the gradient proper is its sign pattern. Writes dimension() values
  // and returns true; false with zeros outside the map, where the map has no obstacle, or no
  // free point.
  bool gradient(const double* p, Metric metric, double* g) const;

  // Batches: n points packed (dimension() coordinates each), n radii, n results; the same
  // answers as the single-point calls. check(), collides() and distance() (L1) overlap the
  // memory reads of independent queries, which raises throughput (docs/benchmarks.md, "Latency
  // and throughput", "Compact maps");
  // a planner checking a robot's spheres or a motion's samples should pass them together.
  void check(const double* points, const double* radii, size_t n, Status* out) const;
  void collides(const double* points, const double* radii, size_t n, bool* out) const;
  void distance(const double* points, size_t n, double* out) const;
  void check(const double* points, const double* radii, size_t n, Status* out, Metric metric) const;
  void collides(const double* points, const double* radii, size_t n, bool* out, Metric metric) const;
  void distance(const double* points, size_t n, double* out, Metric metric) const;

  // Motion checks (docs/math.md §11): a sphere of radius r swept from `from` to `to` (a capsule).
  // firstContact() gives the least t at which the sphere at from + t (to - from) touches an
  // obstacle (r >= its distance there: contact counts), exact to within 1e-9 in t; or where the
  // segment first leaves the extent, when that comes first. collides() is true unless the whole
  // motion is free: a contact anywhere, or a segment that leaves the map. A NaN or negative
  // radius is a collision at t = 0 (fail closed); a NaN or infinite end point is Outside. A
  // segment L voxels long inside the extent takes at most 2L + 2 collision checks and L + 1
  // exact solves against the boxes within reach.
  Motion firstContact(const double* from, const double* to, double r, Metric metric = Metric::L1) const;
  bool collides(const double* from, const double* to, double r, Metric metric) const;
  // n segments: from and to packed (dimension() coordinates each), n radii, n results.
  void firstContact(const double* from, const double* to, const double* radii, size_t n, Motion* out,
                    Metric metric) const;
  void collides(const double* from, const double* to, const double* radii, size_t n, bool* out, Metric metric) const;

  // The index of the stored node (a leaf, or a brick of 64 voxels near obstacles) holding p, or
  // kNoNode when p is outside the world: equal indices, same node (eodmc render outlines them).
  static constexpr uint64_t kNoNode = ~uint64_t{0};
  uint64_t nodeAt(const double* p) const;

  // The locational code of a node as the thesis writes it: `depth` digits, root first, each
  // 4z+2y+x (base 4 in 2D, base 8 in 3D). "" for the root.
  std::string locationalCode(uint64_t morton, int depth) const;

  // The same without allocating: writes at most `size` bytes including a terminating NUL and
  // returns the code's length (truncated when the length >= size). Depth is clamped to
  // [0, levels()].
  size_t locationalCode(uint64_t morton, int depth, char* buffer, size_t size) const;

  // The least distance in `metric` (world units) from p to the file's obstacle boxes, whether
  // p lies in the extent or not: the box tree searched with `bound` as the initial radius, +inf
  // when no box lies within it, NaN for a NaN coordinate. It is how an atlas (eodm::Atlas,
  // docs/atlas.md) asks a neighbouring tile about a point outside that tile. `nearest`, when
  // given and a box is found, receives the distance, a nearest obstacle point and the black
  // voxel (depth levels()) holding it.
  double obstacleDistance(const double* p, Metric metric, double bound, Hit* nearest = nullptr) const;

  // The deepest tree the format holds (format::kMaxLevels).
  static constexpr int kMaxLevels = 16;

 private:
  // The sections, bound once by open()/view() after validation (map_open.cpp).
  struct Tables {
    const format::NodeRecord* nodes = nullptr;
    uint64_t nodeCount = 0;
    const format::TopCell* topCells = nullptr;
    // TopLower's bytes, read at topLower[cell & topLowerMask]: a file before 2.2 has none, and
    // then a single zero byte with mask 0 sends every check on to the TopCell.
    const uint8_t* topLower = nullptr;
    uint64_t topLowerMask = 0;
    const uint32_t* indexBlocks = nullptr;
    uint64_t indexBlockCount = 0;  // blocks of 2^d entries
    const format::Brick* bricks = nullptr;
    uint64_t brickCount = 0;
    const format::FaceEntry* faces = nullptr;
    uint64_t faceCount = 0;
    const uint32_t* lists = nullptr;
    uint64_t listCount = 0;        // words
    const int32_t* boxes = nullptr;  // lo[d], hi[d] per box
    uint64_t boxCount = 0;
    const format::Cell1* cell1 = nullptr;
    uint64_t cell1Count = 0;
    const format::Inner1* inner1 = nullptr;
    uint64_t inner1Count = 0;
    const format::Cell2* cell2 = nullptr;
    uint64_t cell2Count = 0;
    const format::Inner2* inner2 = nullptr;
    uint64_t inner2Count = 0;
    const int32_t* boxTree = nullptr;  // lo[d], hi[d] per node, format::boxTreeNodes(boxCount) of them
  };

  // Everything a Map holds; a move hands it over whole and leaves the source empty.
  struct State {
    const void* data = nullptr;
    size_t size = 0;
    bool mapped = false;  // data is our mmap
    int dimension = 0;
    int levels = 0;
    int topLevels = 0;
    uint32_t extentLo[3] = {0, 0, 0}, extentHi[3] = {0, 0, 0};  // voxels, [lo, hi) per axis
    uint32_t topLo[3] = {0, 0, 0}, topDims[3] = {1, 1, 1};      // the top grid, in top cells
    uint32_t gridLo[3] = {0, 0, 0}, gridHi[3] = {0, 0, 0};      // the same in voxels
    uint32_t lowerLo[3] = {0, 0, 0}, lowerDims[3] = {1, 1, 1};  // TopLower's grid, in its cells
    int lowerShift = 0;                                         // log2 of its cells' edge in voxels
    double origin[3] = {0, 0, 0};
    double voxelSize = 1.0;
    double invVoxelSize = 1.0;
    int boundShift = 0;
    uint64_t leafCount = 0;
    uint64_t whiteCount = 0;
    bool euclideanLists = false;  // every list carries its Euclidean part (format 2.3)
    // The box tree's subtree sizes by depth: a node at depth k holds boxCount >> k boxes or one
    // more, and boxTreeNodes of those two counts are entries [k][0] and [k][1]. Walking the tree
    // then costs no recursion per node.
    uint64_t boxTreeNodesAt[64][2] = {};
    Tables t;
  };

  Map() = default;
  void release();
  // Validation in steps (map_open.cpp): the header's fields, the section table, the header's
  // checksum, then binding; Verify::Full adds the content check of map_verify.cpp.
  static void checkHeader(const format::Header& h, size_t size, const std::string& name);
  static void checkHeaderCrc(const format::Header& h, const std::string& name);
  static Tables checkSections(const format::Header& h, const void* data, size_t size, const std::string& name);
  void bind(const void* data, size_t size, const std::string& name, const OpenOptions& options);
  void verifyContents(const std::string& name) const;

  State s_;

  template <int D>
  friend struct QueryEngine;
  template <int D>
  friend struct ContentVerifier;
  template <int D>
  friend class detail::ObstacleVerifier;
};

}  // namespace eodm
