#include "eodm_builder.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>

#include "eodm/format.hpp"
#include "eodm/morton.hpp"
#include "black_box_merger.hpp"
#include "box_index.hpp"
#include "leaf_index_builder.hpp"
#include "list_store.hpp"
#include "lower_grid_builder.hpp"
#include "region_builder.hpp"
#include "unit_encoder.hpp"

namespace eodmc {

namespace fmt = eodm::format;

namespace {

using Clock = std::chrono::steady_clock;
double seconds(Clock::time_point since) { return std::chrono::duration<double>(Clock::now() - since).count(); }

// What the encoder turns into nodes, in Morton order: a leaf at least as large as a brick, or a
// brick holding the smaller leaves of its cell.
struct Unit {
  uint64_t code;
  uint8_t height;
  enum Kind : uint8_t { BlackLeaf, WhiteLeaf, BrickCell, OutsideLeaf } kind;
  uint64_t black;  // BrickCell: its black voxels
};

std::vector<Unit> unitsOf(const LeafSet& leaves) {
  const int d = leaves.dimension, b = fmt::brickLevels(d);
  std::vector<Unit> units;
  for (const Leaf& leaf : leaves.leaves) {
    if (leaf.height >= b || leaves.levels < b) {
      units.push_back({leaf.morton, leaf.height, leaf.black ? Unit::BlackLeaf : Unit::WhiteLeaf, 0});
      continue;
    }
    const uint64_t cell = leaf.morton >> (d * b) << (d * b);
    if (units.empty() || units.back().kind != Unit::BrickCell || units.back().code != cell)
      units.push_back({cell, static_cast<uint8_t>(b), Unit::BrickCell, 0});
    if (leaf.black) {
      const uint64_t span = uint64_t{1} << (d * leaf.height);
      units.back().black |= (span == 64 ? ~uint64_t{0} : ((uint64_t{1} << span) - 1)) << (leaf.morton - cell);
    }
  }
  return units;
}

// A unit's voxel box [lo, lo + edge) meets [lo2, hi2)?
template <int D>
bool meets(const Unit& u, const uint32_t* lo2, const uint32_t* hi2) {
  uint32_t lo[D];
  eodm::morton::decode<D>(u.code, lo);
  const uint64_t edge = uint64_t{1} << u.height;
  for (int a = 0; a < D; ++a)
    if (lo[a] + edge <= lo2[a] || lo[a] >= hi2[a]) return false;
  return true;
}

// The top grid in voxels, [lo, hi) per axis.
template <int D>
struct GridBox {
  uint32_t lo[D], hi[D];
  explicit GridBox(const CompiledMap& image) {
    const int shift = image.levels - image.topLevels;
    for (int a = 0; a < D; ++a) lo[a] = image.topLo[a] << shift, hi[a] = (image.topLo[a] + image.topDims[a]) << shift;
  }
};

// The units the file stores: those meeting the top grid, a white leaf wholly outside the extent
// marked as such (no query reaches it, so it costs one record and no encoding).
template <int D>
std::vector<Unit> unitsInGrid(std::vector<Unit> units, const CompiledMap& image) {
  const GridBox<D> grid(image);
  size_t kept = 0;
  for (Unit u : units) {
    if (!meets<D>(u, grid.lo, grid.hi)) continue;
    if (u.kind == Unit::WhiteLeaf && !meets<D>(u, image.extentLo, image.extentHi)) u.kind = Unit::OutsideLeaf;
    units[kept++] = u;
  }
  units.resize(kept);
  return units;
}

// A white leaf that meets the grid may be split into children (UnitEncoder): those beyond
// the grid would be nodes no index entry reaches. They go, so that the leaf index reaches every
// node once (what Verify::Full checks).
template <int D>
void dropNodesOutsideGrid(CompiledMap& image) {
  const GridBox<D> grid(image);
  size_t kept = 0;
  for (size_t i = 0; i < image.nodes.size(); ++i) {
    Unit u{};
    u.code = image.places[i].code;
    u.height = image.places[i].height;
    if (!meets<D>(u, grid.lo, grid.hi)) continue;
    image.nodes[kept] = image.nodes[i];
    image.places[kept] = image.places[i];
    ++kept;
  }
  image.nodes.resize(kept);
  image.places.resize(kept);
}

// One piece of the encoding: the nodes of a run of units, with tables of its own.
struct Piece {
  CompiledMap image;
  FunctionStore functions;
  ListStore lists;
  BuildStats stats;
};

// The height of the largest cells that may become one mixed node (BuildOptions::maxMixedLevels).
int mixedHeight(int d, int levels, const BuildOptions& options) {
  if (options.maxMixedBricks == 0) return fmt::brickLevels(d);
  return std::min(levels, fmt::brickLevels(d) + std::max(0, options.maxMixedLevels));
}

template <int D>
class PieceEncoder {
 public:
  PieceEncoder(const std::vector<Unit>& units, const BoxIndex<D>& index, const BuildOptions& options, Piece& piece)
      : units_(units), piece_(piece), encoder_(index, options, piece.image, piece.functions, piece.lists, piece.stats),
        top_(mixedHeight(D, piece.image.levels, options)),
        maxBricks_(options.maxMixedBricks) {}

  // Units [begin, end), which start and end at cell boundaries of height top_.
  void encode(size_t begin, size_t end) {
    while (begin < end) {
      const Unit& u = units_[begin];
      if (u.height >= top_) {
        encodeUnit(u);
        ++begin;
        continue;
      }
      const uint64_t cell = u.code >> (D * top_) << (D * top_);
      size_t last = begin;
      while (last < end && units_[last].code < cell + (uint64_t{1} << (D * top_))) ++last;
      encodeCell(cell, top_, begin, last);
      begin = last;
    }
  }

 private:
  // The cell of `height` at `code`, made of units [begin, end): one unit, one mixed node, or
  // its children in turn.
  void encodeCell(uint64_t code, int height, size_t begin, size_t end) {
    if (end - begin == 1 && units_[begin].height == height) return encodeUnit(units_[begin]);
    if (height <= fmt::brickLevels(D)) {
      for (size_t u = begin; u < end; ++u) encodeUnit(units_[u]);
      return;
    }
    uint32_t base[D];
    eodm::morton::decode<D>(code, base);
    if (sparselyBlack(begin, end) && encoder_.encodeMixed(base, height)) return;
    const uint64_t span = uint64_t{1} << (D * (height - 1));
    for (uint64_t c = 0; c < (uint64_t{1} << D); ++c) {
      size_t last = begin;
      while (last < end && units_[last].code < code + (c + 1) * span) ++last;
      if (last > begin) encodeCell(code + c * span, height - 1, begin, last);
      begin = last;
    }
  }

  // Units [begin, end) hold no black leaf larger than a brick and at most maxMixedBricks bricks.
  bool sparselyBlack(size_t begin, size_t end) const {
    uint32_t bricks = 0;
    for (size_t u = begin; u < end; ++u) {
      if (units_[u].kind == Unit::BlackLeaf) return false;
      if (units_[u].kind == Unit::BrickCell && ++bricks > maxBricks_) return false;
    }
    return true;
  }

  void encodeUnit(const Unit& unit) {
    uint32_t base[D];
    eodm::morton::decode<D>(unit.code, base);
    switch (unit.kind) {
      case Unit::BlackLeaf: push(fmt::NodeRecord::make(fmt::NodeKind::Black, 0, 0, 0), unit); break;
      case Unit::WhiteLeaf: encoder_.encode(base, unit.height); break;
      case Unit::BrickCell: encoder_.encodeBrick(base, unit.black); break;
      case Unit::OutsideLeaf:
        push(fmt::NodeRecord::make(fmt::NodeKind::Outside, 0, fmt::kUnbounded, fmt::kUnbounded), unit);
        break;
    }
  }

  void push(fmt::NodeRecord record, const Unit& unit) {
    piece_.image.nodes.push_back(record);
    piece_.image.places.push_back({unit.code, unit.height});
  }

  const std::vector<Unit>& units_;
  Piece& piece_;
  UnitEncoder<D> encoder_;
  const int top_;
  const uint32_t maxBricks_;
};

template <int D>
void encodePiece(const std::vector<Unit>& units, size_t begin, size_t end, const BoxIndex<D>& index,
                 const BuildOptions& options, Piece& piece) {
  piece.image.dimension = D;
  PieceEncoder<D>(units, index, options, piece).encode(begin, end);
}

// Where the pieces start: about every kPieceUnits units, at a boundary of the cells that may
// become one mixed node, so that no such cell is cut.
std::vector<size_t> pieceStarts(const std::vector<Unit>& units, int d, int top) {
  constexpr size_t kPieceUnits = 4096;
  const uint64_t span = uint64_t{1} << (d * top);
  std::vector<size_t> starts;
  for (size_t u = 0; u < units.size();) {
    starts.push_back(u);
    u += kPieceUnits;
    while (u < units.size() && units[u].code % span != 0) ++u;
  }
  starts.push_back(units.size());
  return starts;
}

// Appends a piece to the image, its tables merged into the image's (identical functions and
// lists stored once, as one build over everything would).
template <int D>
void absorbPiece(Piece& piece, CompiledMap& image, FunctionStore& functions, ListStore& lists, BuildStats& stats) {
  const FunctionStore::RefMap refs = functions.absorb(piece.functions);
  const std::vector<uint32_t> listAt = lists.absorb(piece.lists);
  const uint64_t faceBase = image.faces.size(), brickBase = image.bricks.size();
  for (const fmt::FaceEntry& f : piece.image.faces)
    image.faces.push_back(fmt::FaceEntry::make(D == 2 ? refs.ref1(f.ref) : refs.ref2(f.ref), f.face(), f.last(), f.minimum()));
  for (fmt::Brick b : piece.image.bricks) {
    b.list = listAt[b.list];
    image.bricks.push_back(b);
  }
  if (faceBase + piece.image.faces.size() > fmt::NodeRecord::kMaxItem ||
      brickBase + piece.image.bricks.size() > fmt::NodeRecord::kMaxItem)
    throw std::runtime_error("the map has more faces or bricks than the format holds (2^29)");
  for (const fmt::NodeRecord& r : piece.image.nodes) {
    uint64_t item = r.item();
    switch (r.kind()) {
      case fmt::NodeKind::List: item = listAt[item]; break;
      case fmt::NodeKind::Faces: item += faceBase; break;
      case fmt::NodeKind::Brick: item += brickBase; break;
      default: break;
    }
    image.nodes.push_back(fmt::NodeRecord::make(r.kind(), static_cast<uint32_t>(item), r.centre, r.lower));
  }
  image.places.insert(image.places.end(), piece.image.places.begin(), piece.image.places.end());
  stats.facesStored += piece.stats.facesStored;
  stats.facesPruned += piece.stats.facesPruned;
  stats.listLeaves += piece.stats.listLeaves;
  stats.mixedCells += piece.stats.mixedCells;
  stats.splitLeaves += piece.stats.splitLeaves;
  stats.longListLeaves += piece.stats.longListLeaves;
  stats.bricks += piece.stats.bricks;
  stats.brickListEntries += piece.stats.brickListEntries;
  if (image.nodes.size() > fmt::kMaxNodes)
    throw std::runtime_error("the map needs more than 2^28 nodes, the most the .eodm format holds");
}

// A piece ready to encode: it shares the map's levels and bound scale.
void startPiece(Piece& piece, const CompiledMap& image) {
  piece.image.boundShift = image.boundShift;
  piece.image.levels = image.levels;
}

// The pieces encoded on `threads` workers (more than one) and handed to the caller in order. At
// most a few pieces per worker wait to be absorbed, which bounds the memory in flight; the first
// exception a worker throws stops the others and is rethrown to the caller.
template <int D>
class ParallelEncoding {
 public:
  ParallelEncoding(const std::vector<Unit>& units, const std::vector<size_t>& starts, const BoxIndex<D>& index,
                   const BuildOptions& options, const CompiledMap& image, int threads)
      : units_(units), starts_(starts), index_(index), options_(options), image_(image),
        pieces_(starts.size() - 1), window_(4 * static_cast<size_t>(threads)), done_(pieces_) {
    for (int t = 0; t < threads; ++t) workers_.emplace_back([this] { work(); });
  }

  // absorb(piece, k) for every piece k in order.
  template <class Absorb>
  void run(const Absorb& absorb) {
    try {
      for (size_t k = 0; k < pieces_; ++k) {
        std::unique_ptr<Piece> piece = waitFor(k);
        if (!piece) break;
        piece->image.boundShift = image_.boundShift;
        absorb(*piece, k);
        {
          std::lock_guard<std::mutex> lock(mutex_);
          absorbed_ = k + 1;
        }
        changed_.notify_all();
      }
    } catch (...) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        failed_ = true;
      }
      changed_.notify_all();
      joinAll();
      throw;
    }
    joinAll();
    if (error_) std::rethrow_exception(error_);
  }

 private:
  void work() {
    for (;;) {
      size_t k;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        changed_.wait(lock, [&] { return failed_ || next_ >= pieces_ || next_ < absorbed_ + window_; });
        if (failed_ || next_ >= pieces_) return;
        k = next_++;
      }
      auto piece = std::make_unique<Piece>();
      startPiece(*piece, image_);
      try {
        encodePiece<D>(units_, starts_[k], starts_[k + 1], index_, options_, *piece);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex_);
        if (!failed_) error_ = std::current_exception();
        failed_ = true;
        changed_.notify_all();
        return;
      }
      std::lock_guard<std::mutex> lock(mutex_);
      done_[k] = std::move(piece);
      changed_.notify_all();
    }
  }

  // Piece k once a worker has encoded it; nullptr when a worker failed.
  std::unique_ptr<Piece> waitFor(size_t k) {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return failed_ || done_[k] != nullptr; });
    if (failed_) return nullptr;
    return std::move(done_[k]);
  }

  void joinAll() {
    for (std::thread& w : workers_)
      if (w.joinable()) w.join();
  }

  const std::vector<Unit>& units_;
  const std::vector<size_t>& starts_;
  const BoxIndex<D>& index_;
  const BuildOptions& options_;
  const CompiledMap& image_;
  const size_t pieces_, window_;
  std::vector<std::unique_ptr<Piece>> done_;
  std::mutex mutex_;
  std::condition_variable changed_;
  size_t next_ = 0, absorbed_ = 0;
  bool failed_ = false;
  std::exception_ptr error_;
  std::vector<std::thread> workers_;
};

// Worker threads for `pieces` pieces: the option's count (0: one per core), at most one per piece.
int encodingThreads(const BuildOptions& options, size_t pieces) {
  const int threads = options.threads > 0 ? options.threads : static_cast<int>(std::thread::hardware_concurrency());
  return std::max(1, std::min<int>(threads, static_cast<int>(std::max<size_t>(pieces, 1))));
}

// Encodes the units in pieces and absorbs the pieces in order, so the result does not depend on
// the number of threads.
template <int D>
void encodeUnits(const std::vector<Unit>& units, const BoxIndex<D>& index, const BuildOptions& options,
                 CompiledMap& image, BuildStats& stats) {
  const std::vector<size_t> starts = pieceStarts(units, D, mixedHeight(D, image.levels, options));
  const size_t pieces = starts.size() - 1;
  const int threads = encodingThreads(options, pieces);
  stats.threads = threads;
  FunctionStore functions;
  ListStore lists;
  auto absorb = [&](Piece& piece, size_t k) {
    absorbPiece<D>(piece, image, functions, lists, stats);
    if (options.progress) options.progress("encoding", static_cast<double>(k + 1) / pieces);
  };
  if (threads == 1) {
    for (size_t k = 0; k < pieces; ++k) {
      Piece piece;
      startPiece(piece, image);
      encodePiece<D>(units, starts[k], starts[k + 1], index, options, piece);
      absorb(piece, k);
    }
  } else {
    ParallelEncoding<D>(units, starts, index, options, image, threads).run(absorb);
  }
  image.cell1 = std::move(functions.cell1);
  image.inner1 = std::move(functions.inner1);
  image.cell2 = std::move(functions.cell2);
  image.inner2 = std::move(functions.inner2);
  // The lists laid out: nodes and bricks named them by id until now.
  std::vector<uint32_t> offsets;
  image.lists = lists.release(options.maxEuclideanListLength, offsets);
  for (fmt::NodeRecord& r : image.nodes)
    if (r.kind() == fmt::NodeKind::List) r = fmt::NodeRecord::make(r.kind(), offsets[r.item()], r.centre, r.lower);
  for (fmt::Brick& b : image.bricks) b.list = offsets[b.list];
}

// The source's extent, checked against the world; the whole world when the source gives none.
void setExtent(const NodeList& input, CompiledMap& image) {
  const uint32_t edge = uint32_t{1} << image.levels;
  for (int a = 0; a < image.dimension; ++a) {
    const uint32_t lo = input.extent ? input.extent->lo[a] : 0, hi = input.extent ? input.extent->hi[a] : edge;
    if (!(lo < hi && hi <= edge))
      throw std::runtime_error("the extent [" + std::to_string(lo) + ", " + std::to_string(hi) + ") along axis " +
                               std::to_string(a) + " does not lie inside the world of " + std::to_string(edge) +
                               " voxels");
    image.extentLo[a] = lo;
    image.extentHi[a] = hi;
  }
}

template <int D>
void buildNodes(const LeafSet& leaves, const BuildOptions& options, CompiledMap& image, BuildStats& stats) {
  auto t0 = Clock::now();
  if (options.progress) options.progress("merging obstacles", 0.0);
  BoxIndex<D> index(mergeBlackLeaves<D>(leaves));
  stats.obstacleBoxes = index.boxes().size();
  stats.mergeSeconds = seconds(t0);
  t0 = Clock::now();
  for (const Box<D>& b : index.boxes()) {
    image.boxes.insert(image.boxes.end(), b.lo, b.lo + D);
    image.boxes.insert(image.boxes.end(), b.hi, b.hi + D);
  }
  for (const Box<D>& b : index.nodeBounds()) {
    image.boxTree.insert(image.boxTree.end(), b.lo, b.lo + D);
    image.boxTree.insert(image.boxTree.end(), b.hi, b.hi + D);
  }
  // The top grid covers the extent and every black leaf (padding made black lies outside the
  // extent but still bounds the distance inside it).
  uint32_t lo[D], hi[D];
  for (int a = 0; a < D; ++a) lo[a] = image.extentLo[a], hi[a] = image.extentHi[a];
  for (const Leaf& leaf : leaves.leaves) {
    if (!leaf.black) continue;
    uint32_t base[D];
    eodm::morton::decode<D>(leaf.morton, base);
    for (int a = 0; a < D; ++a)
      lo[a] = std::min(lo[a], base[a]), hi[a] = std::max(hi[a], base[a] + (uint32_t{1} << leaf.height));
  }
  std::vector<Unit> units = unitsOf(leaves);
  LeafIndexBuilder::chooseGrid(image, lo, hi, units.size());
  units = unitsInGrid<D>(std::move(units), image);
  encodeUnits<D>(units, index, options, image, stats);
  dropNodesOutsideGrid<D>(image);
  buildLowerGrid<D>(index, options.threads, image);
  stats.facesSeconds = seconds(t0);
}

}  // namespace

fmt::BuildRecord buildRecordOf(const BuildOptions& o) {
  fmt::BuildRecord r{};
  r.maxListLength = o.maxListLength;
  r.maxSplitLevels = static_cast<uint32_t>(std::max(0, o.maxSplitLevels));
  r.maxLongListLength = o.maxLongListLength;
  r.maxBrickListLength = o.maxBrickListLength;
  r.maxMixedLevels = static_cast<uint32_t>(std::max(0, o.maxMixedLevels));
  r.maxMixedBricks = o.maxMixedBricks;
  r.maxEuclideanListLength = o.maxEuclideanListLength;
  return r;
}

BuildOptions buildOptionsOf(const fmt::BuildRecord& r) {
  BuildOptions o;
  o.maxListLength = r.maxListLength;
  o.maxSplitLevels = static_cast<int>(std::min<uint32_t>(r.maxSplitLevels, 16));
  o.maxLongListLength = r.maxLongListLength;
  o.maxBrickListLength = r.maxBrickListLength;
  o.maxMixedLevels = static_cast<int>(std::min<uint32_t>(r.maxMixedLevels, 16));
  o.maxMixedBricks = r.maxMixedBricks;
  o.maxEuclideanListLength = r.maxEuclideanListLength;
  return o;
}

CompiledMap buildEodm(const LeafSet& leaves, const NodeList& input, BuildStats* statsOut, const BuildOptions& options) {
  BuildStats local;
  BuildStats& stats = statsOut ? *statsOut : local;
  CompiledMap image;
  image.dimension = leaves.dimension;
  image.levels = leaves.levels;
  for (int a = 0; a < 3; ++a) image.origin[a] = input.origin[a];
  image.voxelSize = input.voxelSize;
  image.sourceFlags = input.sourceFlags;
  image.occupiedThreshold = input.occupiedThreshold;
  image.leafCount = leaves.leaves.size();
  image.blackCount = leaves.blackCount;
  image.boundShift = fmt::boundShiftFor(leaves.dimension, leaves.levels);
  image.build = buildRecordOf(options);
  setExtent(input, image);
  if (leaves.dimension == 2) buildNodes<2>(leaves, options, image, stats);
  else buildNodes<3>(leaves, options, image, stats);
  if (options.progress) options.progress("indexing", 0.0);
  LeafIndexBuilder(image).build();
  return image;
}

CompiledMap buildEodm(const NodeList& input, BuildStats* stats, const BuildOptions& options) {
  auto t0 = Clock::now();
  if (options.progress) options.progress("octree", 0.0);
  const LeafSet leaves = buildOctree(input);
  if (stats) stats->octreeSeconds = seconds(t0);
  return buildEodm(leaves, input, stats, options);
}

}  // namespace eodmc
