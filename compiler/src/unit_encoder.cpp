#include "unit_encoder.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "eodm/morton.hpp"

namespace eodmc {

namespace fmt = eodm::format;
using fmt::NodeKind;
using fmt::NodeRecord;

namespace {

// The bounds of docs/math.md §4 as stored: the centre distance rounded up (it serves as an upper
// bound, and the faces are pruned against exactly this value), the lower bound rounded down.
uint16_t roundedUp(int64_t v, int shift) {
  if (v >= kFar) return fmt::kUnbounded;
  return static_cast<uint16_t>((v + (int64_t{1} << shift) - 1) >> shift);
}

uint16_t roundedDown(int64_t v, int shift) {
  if (v >= kFar) return fmt::kUnbounded;
  return static_cast<uint16_t>(std::min<int64_t>(v >> shift, fmt::kUnbounded));
}

uint32_t checkedItem(uint64_t item, const char* what) {
  if (item > NodeRecord::kMaxItem)
    throw std::runtime_error(std::string("the map has more ") + what + " than the format's " +
                             std::to_string(NodeRecord::kMaxItem + 1));
  return static_cast<uint32_t>(item);
}

}  // namespace

template <int D>
UnitEncoder<D>::UnitEncoder(const BoxIndex<D>& index, const BuildOptions& options, CompiledMap& image,
                                      FunctionStore& store, ListStore& lists, BuildStats& stats)
    : index_(index),
      image_(image),
      builder_(store),
      lists_(lists),
      stats_(stats),
      shift_(image.boundShift),
      maxList_(options.maxListLength),
      maxLongList_(options.maxListLength > 0 ? options.maxLongListLength : 0),
      maxSplit_(options.maxListLength > 0 ? options.maxSplitLevels : 0),
      maxBrickList_(options.maxListLength > 0 ? options.maxBrickListLength : 0),
      euclidean_(index, options.maxEuclideanListLength) {}

template <int D>
uint32_t UnitEncoder<D>::addList(const std::vector<uint32_t>& boxes, const int64_t* lo, const int64_t* hi) {
  const bool complete = euclidean_.extend(lo, hi, boxes, euclideanPart_);
  return lists_.add(boxes, complete ? &euclideanPart_ : nullptr);
}

template <int D>
void UnitEncoder<D>::push(NodeRecord record, const uint32_t* base, int height) {
  image_.nodes.push_back(record);
  image_.places.push_back({eodm::morton::encode<D>(base), static_cast<uint8_t>(height)});
}

template <int D>
void UnitEncoder<D>::encode(const uint32_t* base, int height, int splitsLeft) {
  tried_.clear();
  triedParts_.clear();
  supersets_.clear();
  parts_.clear();
  if (collectLists(base, height, splitsLeft, parts_)) {
    emitParts(parts_);
    if (parts_.size() > 1) ++stats_.splitLeaves;
    return;
  }
  encodeWithFaces(base, height, splitsLeft);
}

template <int D>
void UnitEncoder<D>::emitParts(const std::vector<ListPart>& parts) {
  for (const ListPart& part : parts) {
    emitList(part);
    if (!part.brick) ++stats_.listLeaves;
  }
}

template <int D>
void UnitEncoder<D>::encodeWithFaces(const uint32_t* base, int height, int splitsLeft) {
  // Some part of the cell needs more than a short list. The cell is split into its children
  // when one of them is short lists all through: that child answers from its lists, and the
  // others are encoded the same way, one level down, ending in face leaves where no split helps.
  // Where no child has short lists the whole cell keeps faces: splitting it would only multiply
  // the face work and the file.
  if (splitsLeft > 0 && height > fmt::brickLevels(D)) {
    constexpr uint32_t kChildren = 1u << D;
    const uint32_t half = uint32_t{1} << (height - 1);
    std::vector<ListPart> childParts[kChildren];
    bool listed[kChildren];
    uint32_t child[kChildren][D];
    bool any = false;
    for (uint32_t c = 0; c < kChildren; ++c) {
      for (int a = 0; a < D; ++a) child[c][a] = base[a] + (((c >> a) & 1) ? half : 0);
      listed[c] = collectLists(child[c], height - 1, splitsLeft - 1, childParts[c]);
      any |= listed[c];
    }
    if (any) {
      ++stats_.splitLeaves;
      for (uint32_t c = 0; c < kChildren; ++c) {
        if (listed[c]) emitParts(childParts[c]);
        else encodeWithFaces(child[c], height - 1, splitsLeft - 1);
      }
      return;
    }
  }
  // The cell, unsplit, gets a long list or, past that, faces.
  const int64_t s = int64_t{1} << height;
  int64_t centre[D], lo[D];
  for (int a = 0; a < D; ++a) lo[a] = 2 * int64_t{base[a]}, centre[a] = lo[a] + s;
  const int64_t exact = index_.nearest(centre);
  const uint16_t centreBound = roundedUp(exact, shift_);
  const int64_t dc = exact >= kFar ? kFar : int64_t{centreBound} << shift_;
  if (dc < kFar && maxLongList_ > maxList_ && candidates(lo, s, dc, maxLongList_) == Thinned::Short) {
    emitList(listPart(base, height, centreBound));
    ++stats_.listLeaves;
    ++stats_.longListLeaves;
    return;
  }
  emitFaces(base, height, centre, dc, exact);
}

template <int D>
typename UnitEncoder<D>::ListPart UnitEncoder<D>::listPart(const uint32_t* base, int height,
                                                                     uint16_t centreBound) const {
  ListPart part;
  std::copy(base, base + D, part.base);
  part.height = height;
  part.centre = centreBound;
  int64_t lo[D];
  for (int a = 0; a < D; ++a) lo[a] = 2 * int64_t{base[a]};
  part.lower = roundedDown(lowestOverCell(lo, int64_t{1} << height), shift_);
  part.brick = false;
  part.boxes = list_;
  return part;
}

template <int D>
bool UnitEncoder<D>::collectLists(const uint32_t* base, int height, int splitsLeft, std::vector<ListPart>& parts) {
  if (maxList_ == 0) return false;
  const int64_t own = ownList(base, height);
  if (own >= 0) {
    parts.push_back(triedParts_[static_cast<size_t>(own)]);
    return true;
  }
  if (own == kNoObstacle) return false;  // the face encoding stores nothing
  if (height == fmt::brickLevels(D) && splitsLeft == maxSplit_ && maxBrickList_ > 0) {
    // A brick-sized part: its voxels' own lists are far shorter than the cell's (§6 with the
    // voxel's size instead of the cell's).
    const int64_t lowest = brickCandidates(base, 0);
    if (brickList_.size() > maxBrickList_) return false;
    ListPart part;
    std::copy(base, base + D, part.base);
    part.height = height;
    part.centre = 0;
    part.lower = roundedDown(lowest, shift_);
    part.brick = true;
    part.boxes = brickList_;
    parts.push_back(std::move(part));
    return true;
  }
  if (splitsLeft == 0 || height <= fmt::brickLevels(D)) return false;
  const uint32_t half = uint32_t{1} << (height - 1);
  for (uint32_t c = 0; c < (1u << D); ++c) {
    uint32_t child[D];
    for (int a = 0; a < D; ++a) child[a] = base[a] + (((c >> a) & 1) ? half : 0);
    if (!collectLists(child, height - 1, splitsLeft - 1, parts)) return false;
  }
  return true;
}

template <int D>
int64_t UnitEncoder<D>::ownList(const uint32_t* base, int height) {
  // The split search asks for some cells more than once: each cell's own list is found once.
  const uint64_t key = eodm::morton::encode<D>(base) * 32 + static_cast<uint64_t>(height);
  const auto seen = tried_.find(key);
  if (seen != tried_.end()) return seen->second;
  const int64_t s = int64_t{1} << height;  // voxels; also the centre offset in half voxels
  int64_t centre[D], lo[D];
  for (int a = 0; a < D; ++a) lo[a] = 2 * int64_t{base[a]}, centre[a] = lo[a] + s;
  const int64_t exact = index_.nearest(centre);
  // The runtime's upper bound U(p) = dc + L1(p - centre) uses the rounded value; so does the list.
  const uint16_t centreBound = roundedUp(exact, shift_);
  int64_t own = kNoObstacle;
  if (exact < kFar) {
    // A cell whose children may be tried is thinned on past the limit, so that they can start
    // from its thinned boxes rather than from the whole map.
    const bool parent = height > fmt::brickLevels(D);
    const Thinned t = candidates(lo, s, int64_t{centreBound} << shift_, maxList_,
                                 parent ? supersetLimit() : maxList_, parentSuperset(base, height));
    own = kLongList;
    if (t == Thinned::Short) {
      own = static_cast<int64_t>(triedParts_.size());
      triedParts_.push_back(listPart(base, height, centreBound));
    } else if (t == Thinned::Long && parent) {
      std::vector<uint32_t>& kept = supersets_[key];
      kept = list_;
      std::sort(kept.begin(), kept.end());  // the order candidates() expects of its boxes
    }
  }
  tried_.emplace(key, own);
  return own;
}

template <int D>
const std::vector<uint32_t>* UnitEncoder<D>::parentSuperset(const uint32_t* base, int height) const {
  uint32_t parent[D];
  const uint32_t mask = ~((uint32_t{2} << height) - 1);
  for (int a = 0; a < D; ++a) parent[a] = base[a] & mask;
  const auto found = supersets_.find(eodm::morton::encode<D>(parent) * 32 + static_cast<uint64_t>(height + 1));
  return found == supersets_.end() ? nullptr : &found->second;
}

template <int D>
typename UnitEncoder<D>::Thinned UnitEncoder<D>::candidates(const int64_t* lo, int64_t s, int64_t dc,
                                                                      size_t limit, size_t keepUpTo,
                                                                      const std::vector<uint32_t>* from) {
  // §6: every point's nearest box is within U(p) <= dc + D*s/2 voxels (dc + D*s half voxels) of
  // the point, so within that distance of the cell. Of those, the boxes another one is nowhere
  // farther than on the cell are dropped (§7). A cell with very many boxes around it (more than
  // 128 times the limit) is not thinned: it keeps its face functions, and the build's time stays
  // in proportion.
  //
  // A thinned list of an enclosing cell holds, at every point of this one too, a box at the
  // exact distance (§7), and that box passes the same radius test: when it is given, only its
  // boxes are looked at.
  int64_t hi[D];
  for (int a = 0; a < D; ++a) hi[a] = lo[a] + 2 * s;
  const int64_t radius = dc + D * s;
  const size_t cap = limit == SIZE_MAX ? SIZE_MAX : std::max<size_t>(64, 128 * limit);
  // Two kinds of box are not even ranked, as the thinning would drop them anyway (docs/math.md
  // §7), and the search passes over the subtrees of the box index that hold only such boxes:
  // - a box nearer nowhere on the cell than the smallest farthest distance F of any box so far
  //   (F only falls as boxes come in): that box, or the kept box that dominates it, is nowhere
  //   farther;
  // - a box that the first box of the thinning's order (the nearest to the cell, of equally near
  //   ones the lowest index), always kept, is nowhere farther than; a subtree qualifies when
  //   that box is nowhere farther than its bounds, since no box inside them is nearer than
  //   they are.
  // The list is the same. The cap counts the boxes within the radius that the search reaches.
  ranked_.clear();
  size_t seen = 0;
  int64_t smallestFar = INT64_MAX;
  uint64_t least = UINT64_MAX;  // the first box's Ranked::order
  if (from) {
    for (uint32_t i : *from) {
      const Ranked r = rankOnCell(i, lo, hi);
      if (r.near() <= radius) least = std::min(least, r.order);
    }
  } else if (const auto n = index_.firstNearestToBox(lo, hi, std::min(dc, radius));  // the centre's box is that near
             n.box != BoxIndex<D>::Nearest::kNone) {
    least = static_cast<uint64_t>(n.distance) << 32 | n.box;
  }
  const bool anyFirst = least != UINT64_MAX;
  const uint32_t first = static_cast<uint32_t>(least);
  const Dominator firstBox(anyFirst ? halfBox(first) : HalfBox{}, lo, hi);
  if (anyFirst) smallestFar = firstBox.far;  // F can only be smaller: the search meets that box
  auto skip = [&](const Box<D>& bounds, int64_t near) {
    if (near > smallestFar) return true;
    if (!anyFirst) return false;
    HalfBox b;
    bool holdsFirst = true;
    for (int a = 0; a < D; ++a) {
      b.lo[a] = 2 * int64_t{bounds.lo[a]}, b.hi[a] = 2 * int64_t{bounds.hi[a]};
      holdsFirst &= b.lo[a] <= firstBox.box.lo[a] && firstBox.box.hi[a] <= b.hi[a];
    }
    return !holdsFirst && firstBox.nowhereFartherThan(b);
  };
  auto rank = [&](uint32_t i) {
    const Ranked r = rankOnCell(i, lo, hi);
    if (r.near() > radius) return true;  // only an enclosing cell's list holds such boxes
    if (++seen > cap) return false;
    if (r.near() > smallestFar) return true;  // dropped below in any case
    if (anyFirst && i != first && firstBox.nowhereFartherThan(halfBox(i))) return true;
    smallestFar = std::min(smallestFar, r.far);
    ranked_.push_back(r);
    return true;
  };
  if (from) {
    for (uint32_t i : *from)
      if (!rank(i)) break;
  } else {
    index_.within(lo, hi, radius, skip, rank);
  }
  if (seen > cap) return Thinned::GivenUp;
  ranked_.erase(std::remove_if(ranked_.begin(), ranked_.end(), [&](const Ranked& r) { return r.near() > smallestFar; }),
                ranked_.end());
  if (!dropDominated(lo, hi, std::max(limit, keepUpTo))) return Thinned::GivenUp;
  return list_.size() <= limit ? Thinned::Short : Thinned::Long;
}

template <int D>
int64_t UnitEncoder<D>::lowestOverCell(const int64_t* lo, int64_t s) const {
  int64_t hi[D];
  for (int a = 0; a < D; ++a) hi[a] = lo[a] + 2 * s;
  int64_t lower = kFar;  // the cell's nearest box is in the list
  for (uint32_t i : list_) {
    const Box<D>& b = index_.boxes()[i];
    int64_t blo[D], bhi[D];
    for (int a = 0; a < D; ++a) blo[a] = 2 * int64_t{b.lo[a]}, bhi[a] = 2 * int64_t{b.hi[a]};
    lower = std::min(lower, l1BoxBox<D>(lo, hi, blo, bhi));
  }
  return lower;
}

template <int D>
void UnitEncoder<D>::sortByDistance(std::vector<uint32_t>& boxes, const int64_t* c) const {
  auto distance = [&](uint32_t i) {
    const Box<D>& b = index_.boxes()[i];
    int64_t blo[D], bhi[D];
    for (int a = 0; a < D; ++a) blo[a] = 2 * int64_t{b.lo[a]}, bhi[a] = 2 * int64_t{b.hi[a]};
    return l1PointBox<D>(c, blo, bhi);
  };
  std::sort(boxes.begin(), boxes.end(),
            [&](uint32_t x, uint32_t y) { return std::make_pair(distance(x), x) < std::make_pair(distance(y), y); });
}

template <int D>
void UnitEncoder<D>::emitList(const ListPart& part) {
  if (part.brick) {
    brickList_ = part.boxes;  // sorted already
    emitBrick(part.base, 0, int64_t{part.lower} << shift_);
    return;
  }
  std::vector<uint32_t> boxes = part.boxes;
  int64_t centre[D];
  for (int a = 0; a < D; ++a) centre[a] = 2 * int64_t{part.base[a]} + (int64_t{1} << part.height);
  sortByDistance(boxes, centre);
  int64_t lo[D], hi[D];
  for (int a = 0; a < D; ++a) lo[a] = 2 * int64_t{part.base[a]}, hi[a] = lo[a] + (int64_t{2} << part.height);
  // A Box node's one box is its Euclidean list too (format.hpp): one box stays a Box node only
  // when no other box is ever nearer in L2 on the cell.
  const bool complete = euclidean_.extend(lo, hi, boxes, euclideanPart_);
  const NodeRecord record =
      boxes.size() == 1 && complete && euclideanPart_.empty()
          ? NodeRecord::make(NodeKind::Box, boxes[0], part.centre, part.lower)
          : NodeRecord::make(NodeKind::List, lists_.add(boxes, complete ? &euclideanPart_ : nullptr), part.centre,
                             part.lower);
  push(record, part.base, part.height);
}

template <int D>
typename UnitEncoder<D>::Ranked UnitEncoder<D>::rankOnCell(uint32_t box, const int64_t* lo,
                                                                     const int64_t* hi) const {
  const Box<D>& b = index_.boxes()[box];
  int64_t near = 0, far = 0;
  for (int a = 0; a < D; ++a) {
    const int64_t bl = 2 * int64_t{b.lo[a]}, bh = 2 * int64_t{b.hi[a]};
    near += std::max<int64_t>({0, bl - hi[a], lo[a] - bh});
    far += std::max(std::max<int64_t>({0, bl - lo[a], lo[a] - bh}), std::max<int64_t>({0, bl - hi[a], hi[a] - bh}));
  }
  return {static_cast<uint64_t>(near) << 32 | box, far};
}

template <int D>
bool UnitEncoder<D>::dropDominated(const int64_t* lo, const int64_t* hi, size_t limit) {
  // Nearer boxes first: they are the likely dominators (a dominator is nowhere farther, so its
  // nearest distance is no larger). The boxes come in index order, so a stable sort by the
  // nearest distance orders them by (distance, index); the distances are small integers, and a
  // counting sort does it in one pass.
  sortRankedByNear();
  list_.clear();
  kept_.clear();
  for (const Ranked& r : ranked_) {
    const HalfBox y = halfBox(r.box());
    bool dominated = false;
    // A box can only be nowhere farther than another if its farthest distance is no larger,
    // which rejects most pairs at once.
    for (size_t k = 0; k < kept_.size() && !dominated; ++k)
      dominated = kept_[k].far <= r.far && kept_[k].nowhereFartherThan(y);
    if (!dominated) kept_.emplace_back(y, lo, hi), list_.push_back(r.box());
    if (kept_.size() > limit) return false;  // the caller will not use the list
  }
  return true;
}

template <int D>
UnitEncoder<D>::Dominator::Dominator(const HalfBox& b, const int64_t* lo, const int64_t* hi) : box(b), far(0) {
  for (int a = 0; a < D; ++a) {
    cellLo[a] = lo[a], cellHi[a] = hi[a];
    atCellLo[a] = axisTerm(lo[a], b, a), atCellHi[a] = axisTerm(hi[a], b, a);
    far += std::max(atCellLo[a], atCellHi[a]);  // the term is convex: largest at an end
  }
}

template <int D>
void UnitEncoder<D>::sortRankedByNear() {
  int64_t largest = 0;
  for (const Ranked& r : ranked_) largest = std::max(largest, r.near());
  if (largest > int64_t{4} * static_cast<int64_t>(ranked_.size()) + 64) {
    std::sort(ranked_.begin(), ranked_.end(), [](const Ranked& x, const Ranked& y) { return x.order < y.order; });
    return;
  }
  nearCount_.assign(static_cast<size_t>(largest) + 2, 0);
  for (const Ranked& r : ranked_) ++nearCount_[static_cast<size_t>(r.near()) + 1];
  for (size_t d = 1; d < nearCount_.size(); ++d) nearCount_[d] += nearCount_[d - 1];
  sorted_.resize(ranked_.size());
  for (const Ranked& r : ranked_) sorted_[nearCount_[static_cast<size_t>(r.near())]++] = r;
  ranked_.swap(sorted_);
}

template <int D>
typename UnitEncoder<D>::HalfBox UnitEncoder<D>::halfBox(uint32_t box) const {
  const Box<D>& b = index_.boxes()[box];
  HalfBox h;
  for (int a = 0; a < D; ++a) h.lo[a] = 2 * int64_t{b.lo[a]}, h.hi[a] = 2 * int64_t{b.hi[a]};
  return h;
}

template <int D>
int64_t UnitEncoder<D>::brickCandidates(const uint32_t* base, uint64_t black) {
  // One search for the whole brick, then each voxel from its result. A voxel centre is within L1
  // D*(edge-1) half voxels of the brick's centre, so (§4) its distance is at most dB plus that,
  // and every box of its §6 set, its nearest one included, lies within dB + D*(edge-1) + D of the
  // brick: the brick's set holds them all.
  const int64_t edge = int64_t{1} << fmt::brickLevels(D);
  int64_t blo[D], bhi[D], bcentre[D];
  for (int a = 0; a < D; ++a) blo[a] = 2 * int64_t{base[a]}, bhi[a] = blo[a] + 2 * edge, bcentre[a] = blo[a] + edge;
  const int64_t dB = index_.nearest(bcentre);
  brickSet_.clear();
  index_.within(blo, bhi, dB + D * (edge - 1) + D, [&](uint32_t i) { return brickSet_.push_back(i), true; });
  brickList_.clear();
  const int64_t lowest = brickVoxels_.unite(base, black, brickSet_, index_.boxes(), kFar, brickList_);
  std::sort(brickList_.begin(), brickList_.end());
  brickList_.erase(std::unique(brickList_.begin(), brickList_.end()), brickList_.end());
  sortByDistance(brickList_, bcentre);
  return lowest;
}

template <int D>
void UnitEncoder<D>::emitBrick(const uint32_t* base, uint64_t black, int64_t lowest) {
  const uint32_t brick = checkedItem(image_.bricks.size(), "bricks");
  int64_t lo[D], hi[D];
  for (int a = 0; a < D; ++a) lo[a] = 2 * int64_t{base[a]}, hi[a] = lo[a] + (int64_t{2} << fmt::brickLevels(D));
  image_.bricks.push_back({black, addList(brickList_, lo, hi), 0});
  // `lower` bounds the distance at the brick's white voxels only: the runtime reads it after
  // the voxel's black bit.
  push(NodeRecord::make(NodeKind::Brick, brick, 0, roundedDown(lowest, shift_)), base, fmt::brickLevels(D));
  ++stats_.bricks;
  stats_.brickListEntries += brickList_.size();
}

template <int D>
bool UnitEncoder<D>::encodeMixed(const uint32_t* base, int height) {
  if (maxList_ == 0) return false;
  const int64_t s = int64_t{1} << height;
  int64_t centre[D], lo[D];
  for (int a = 0; a < D; ++a) lo[a] = 2 * int64_t{base[a]}, centre[a] = lo[a] + s;
  // §6 holds for any cell: every point's nearest box lies within U(p) <= dc + D*s half voxels of
  // the cell, black points included (their nearest box holds them, at distance 0).
  const uint16_t centreBound = roundedUp(index_.nearest(centre), shift_);
  if (candidates(lo, s, int64_t{centreBound} << shift_, maxList_) != Thinned::Short) return false;
  emitList(listPart(base, height, centreBound));
  ++stats_.mixedCells;
  return true;
}

template <int D>
void UnitEncoder<D>::encodeBrick(const uint32_t* base, uint64_t black) {
  emitBrick(base, black, brickCandidates(base, black));
}

template <int D>
void UnitEncoder<D>::emitFaces(const uint32_t* base, int height, const int64_t* centre, int64_t dc,
                                    int64_t exact) {
  const int64_t s = int64_t{1} << height;
  const size_t first = image_.faces.size();
  int64_t lower = exact;
  for (int f = 0; f < 2 * D && dc < kFar; ++f) {
    const int a = f >> 1;
    const bool upper = f & 1;
    const int32_t plane = static_cast<int32_t>(base[a] + (upper ? s : 0));
    int64_t faceCentre[D];
    std::copy(centre, centre + D, faceCentre);
    faceCentre[a] = 2 * int64_t{plane};
    // §5 with the leaf's own bound: only boxes this close can be nearest on the face.
    const int64_t radius = dc + s + 2 * (D - 1) * s;
    projected_.clear();
    index_.beyond(faceCentre, radius, a, upper, plane, [&](const Box<D>& b) {
      WeightedBox<D - 1> w;
      w.w = upper ? 2 * int64_t{b.lo[a] - plane} : 2 * int64_t{plane - b.hi[a]};
      for (int x = 0, k = 0; x < D; ++x)
        if (x != a) w.lo[k] = 2 * int64_t{b.lo[x]}, w.hi[k] = 2 * int64_t{b.hi[x]}, ++k;
      projected_.push_back(w);
    });
    int64_t faceLo[D - 1];
    Anchor<D - 1> anchor;
    anchor.base = dc + s;  // U(q) = dc + L1(q - centre) on the face
    for (int x = 0, k = 0; x < D; ++x)
      if (x != a) faceLo[k] = 2 * int64_t{base[x]}, anchor.point[k] = centre[x], ++k;
    const BuiltFunction fn = builder_.build<D - 1>(faceLo, 2 * s, projected_, kFar, &anchor);
    if (fn.ref == fmt::kNoRef) {
      ++stats_.facesPruned;
      continue;
    }
    ++stats_.facesStored;
    lower = std::min(lower, fn.min);
    const uint32_t min = static_cast<uint32_t>(std::min<int64_t>(fn.min, fmt::FaceEntry::kMaxMin));
    image_.faces.push_back(fmt::FaceEntry::make(fn.ref, f, false, min));
  }
  const size_t kept = image_.faces.size() - first;
  const uint16_t centreBound = roundedUp(exact, shift_);
  if (kept == 0) {
    // No face ever beats U(p): the bound alone is exact (or there is no obstacle at all).
    push(NodeRecord::make(NodeKind::Bounded, 0, centreBound, roundedDown(lower, shift_)), base, height);
    return;
  }
  fmt::FaceEntry& last = image_.faces.back();
  last = fmt::FaceEntry::make(last.ref, last.face(), true, last.minimum());
  push(NodeRecord::make(NodeKind::Faces, checkedItem(first, "faces"), centreBound, roundedDown(lower, shift_)), base,
       height);
}

template class UnitEncoder<2>;
template class UnitEncoder<3>;

}  // namespace eodmc
