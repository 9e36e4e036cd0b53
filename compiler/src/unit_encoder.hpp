// Encoding the white space of the octree as nodes: the bounds of docs/math.md §4, and either the
// candidate list of §6 or the face functions of §1-3; and the bricks near obstacle surfaces.
//
// A white leaf whose list would be long is split into its 2^d children, up to `maxSplit` levels
// (never below a brick's size), when some child is short lists all through: near clutter the
// children's lists are short, and a short list is both the smallest and the fastest exact
// encoding. The other children are split the same way one level down, and keep face functions
// where no child of theirs has short lists; a leaf none of whose children has them keeps its
// faces, unsplit. Split leaves are still sorted by code and tile the leaf, so the leaf index
// needs nothing special.
//
// A brick (64 voxels: 4^3, or 8^2 in 2D) replaces the leaves smaller than itself: one black bit
// per voxel and one candidate list, the union of its white voxels' lists (§6 per voxel), so a
// scanned surface costs a few bytes per voxel instead of a record per leaf.
#pragma once

#include <algorithm>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "eodm/format.hpp"
#include "box_index.hpp"
#include "brick_voxel_lists.hpp"
#include "eodm_builder.hpp"
#include "list_store.hpp"
#include "compiled_map.hpp"
#include "euclidean_lists.hpp"
#include "region_builder.hpp"

namespace eodmc {

template <int D>
class UnitEncoder {
 public:
  UnitEncoder(const BoxIndex<D>& index, const BuildOptions& options, CompiledMap& image, FunctionStore& store,
                   ListStore& lists, BuildStats& stats);

  // Appends the nodes of the white leaf with base voxel `base` and edge 2^height, height at
  // least brickLevels(D).
  void encode(const uint32_t* base, int height) { encode(base, height, maxSplit_); }

  // Appends the brick with base voxel `base` whose voxel i (its low Morton bits) is black when
  // bit i of `black` is set. Some voxel is black and some is white.
  void encodeBrick(const uint32_t* base, uint64_t black);

  // A cell of edge 2^height (larger than a brick) that the octree splits, holding black and
  // white leaves, as one node with one candidate list, when the list (§6 for the whole cell,
  // thinned by §7) is short: around a sparse obstacle the dozen leaves and the brick become one
  // record. False (nothing appended) when the list would be long. The caller chooses the cells.
  bool encodeMixed(const uint32_t* base, int height);

 private:
  // A list-encoded part of a leaf, held back until every part of the leaf has a short list; a
  // brick-sized part may instead carry the union of its voxels' lists, as a brick without black
  // voxels.
  struct ListPart {
    uint32_t base[D];
    int height;
    uint16_t centre, lower;
    bool brick;
    std::vector<uint32_t> boxes;
  };

  void encode(const uint32_t* base, int height, int splitsLeft);
  // A cell some part of which needs more than a short list: split where a child is short lists
  // all through, otherwise a long list or faces.
  void encodeWithFaces(const uint32_t* base, int height, int splitsLeft);
  void emitParts(const std::vector<ListPart>& parts);
  // Collects the leaf as candidate lists, split into children where needed; false when some
  // part would still need faces.
  bool collectLists(const uint32_t* base, int height, int splitsLeft, std::vector<ListPart>& parts);
  // The candidates of the cell [lo, lo + 2s] (half voxels) whose centre distance is dc (half
  // voxels) into list_, thinned by dropDominated: Short when at most `limit` remain; Long when
  // more do, but no more than `keepUpTo`, all in list_; else GivenUp. `from`, when given, is a
  // thinned list of an enclosing cell, in increasing index order, that the search is limited to.
  enum class Thinned { Short, Long, GivenUp };
  Thinned candidates(const int64_t* lo, int64_t s, int64_t dc, size_t limit, size_t keepUpTo = 0,
                     const std::vector<uint32_t>* from = nullptr);
  // How many boxes a cell whose children may be tried keeps thinning to, for them.
  size_t supersetLimit() const { return 4 * maxList_; }
  // The thinned list of the cell enclosing the child at `base` of edge 2^height, when it was
  // kept; else null.
  const std::vector<uint32_t>* parentSuperset(const uint32_t* base, int height) const;
  // The exact minimum distance over the cell [lo, lo + 2s] given its candidates in list_.
  int64_t lowestOverCell(const int64_t* lo, int64_t s) const;
  // Sorts `boxes` nearest to the centre c (half voxels) first: a collision query stops at the
  // first box within its radius.
  void sortByDistance(std::vector<uint32_t>& boxes, const int64_t* c) const;
  // The leaf at `base` of edge 2^height with the candidates in list_ as a list part.
  ListPart listPart(const uint32_t* base, int height, uint16_t centreBound) const;
  void emitList(const ListPart& part);
  // The list's offset in Lists, with its Euclidean part for the cell [lo, hi] (half voxels).
  uint32_t addList(const std::vector<uint32_t>& boxes, const int64_t* lo, const int64_t* hi);
  // The union of the candidate lists of the white voxels of the brick-sized cell at `base` into
  // brickList_ (black: its black voxels), and the exact minimum distance over those voxels.
  int64_t brickCandidates(const uint32_t* base, uint64_t black);
  void emitBrick(const uint32_t* base, uint64_t black, int64_t lowest);
  // Box `box`'s nearest and farthest distance over the cell [lo, hi] (half voxels).
  struct Ranked;
  Ranked rankOnCell(uint32_t box, const int64_t* lo, const int64_t* hi) const;
  // The boxes of ranked_ less those another one is nowhere farther than on the cell [lo, hi]
  // (half voxels; docs/math.md §7) into list_. Exact: the minimum over the list is the minimum
  // over ranked_ at every point of the cell. Stops, false, once more than `limit` boxes are kept.
  bool dropDominated(const int64_t* lo, const int64_t* hi, size_t limit);
  // Orders ranked_, which holds boxes in increasing index order, by (nearest distance, index).
  void sortRankedByNear();
  // A box in half voxels, the unit of the thinning's arithmetic.
  struct HalfBox {
    int64_t lo[D], hi[D];
  };
  HalfBox halfBox(uint32_t box) const;
  // The distance along axis a from coordinate t to box b's interval, half voxels: §7's per-axis
  // term.
  static int64_t axisTerm(int64_t t, const HalfBox& b, int a) { return std::max<int64_t>({0, b.lo[a] - t, t - b.hi[a]}); }
  // One box readied to be tested against many on the cell [lo, hi] (half voxels): its terms
  // at the cell's ends, so that a test computes only the other box's.
  struct Dominator {
    Dominator(const HalfBox& b, const int64_t* lo, const int64_t* hi);
    // §7: this box's distance is nowhere larger than y's on the cell. A box's L1 distance is a
    // sum over axes of convex piecewise-linear terms with breakpoints at its own two
    // coordinates, so the difference of two boxes' distances is separable and its maximum over
    // the cell is the sum of per-axis maxima, each at a cell end or where the difference bends
    // down, at a coordinate of y. y's coordinates count only strictly inside the cell
    // (elsewhere they clamp to an end), and there y's term is 0. Defined here, to be inlined
    // into the loops that call it for every box near a cell.
    bool nowhereFartherThan(const HalfBox& y) const {
      int64_t worst = 0;
      for (int a = 0; a < D; ++a) {
        const int64_t cl = cellLo[a], ch = cellHi[a];
        int64_t m = std::max(atCellLo[a] - axisTerm(cl, y, a), atCellHi[a] - axisTerm(ch, y, a));
        if (y.lo[a] > cl && y.lo[a] < ch) m = std::max(m, axisTerm(y.lo[a], box, a));
        if (y.hi[a] > cl && y.hi[a] < ch) m = std::max(m, axisTerm(y.hi[a], box, a));
        worst += m;
      }
      return worst <= 0;
    }
    HalfBox box;
    int64_t far;  // its largest distance over the cell
    int64_t cellLo[D], cellHi[D];
    int64_t atCellLo[D], atCellHi[D];
  };
  void emitFaces(const uint32_t* base, int height, const int64_t* centre, int64_t dc, int64_t exact);
  void push(eodm::format::NodeRecord record, const uint32_t* base, int height);

  const BoxIndex<D>& index_;
  CompiledMap& image_;
  RegionBuilder builder_;
  ListStore& lists_;
  BuildStats& stats_;
  const int shift_;
  const size_t maxList_;
  const size_t maxLongList_;
  const int maxSplit_;
  const size_t maxBrickList_;
  EuclideanLists<D> euclidean_;
  std::vector<uint32_t> euclideanPart_;

  std::vector<uint32_t> list_;
  std::vector<uint32_t> brickList_;
  std::vector<uint32_t> brickSet_;
  BrickVoxelLists<D> brickVoxels_;
  struct Ranked {
    uint64_t order;  // smallest distance over the cell (half voxels) << 32 | box: nearer first, then by index
    int64_t far;     // largest distance over the cell, half voxels
    int64_t near() const { return static_cast<int64_t>(order >> 32); }
    uint32_t box() const { return static_cast<uint32_t>(order); }
  };
  std::vector<Ranked> ranked_;
  std::vector<Ranked> sorted_;
  std::vector<uint32_t> nearCount_;
  std::vector<Dominator> kept_;
  std::vector<ListPart> parts_;
  // The cell's own short list (§6, thinned by §7): its index in triedParts_, or kLongList, or
  // kNoObstacle when the map has none.
  static constexpr int64_t kLongList = -1, kNoObstacle = -2;
  int64_t ownList(const uint32_t* base, int height);
  // The cells of the leaf being encoded whose own list was tried: key code * 32 + height, value
  // as ownList's.
  std::unordered_map<uint64_t, int64_t> tried_;
  std::vector<ListPart> triedParts_;
  // The full thinned lists of the cells of the leaf whose own lists were long: their children
  // search only these. Same key as tried_.
  std::unordered_map<uint64_t, std::vector<uint32_t>> supersets_;
  std::vector<WeightedBox<D - 1>> projected_;
};

}  // namespace eodmc
