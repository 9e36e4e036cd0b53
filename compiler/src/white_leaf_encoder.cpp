#include "eodmc/white_leaf_encoder.hpp"

#include <algorithm>

#include "eodm/morton.hpp"

namespace eodmc {

namespace fmt = eodm::format;

namespace {

// Fact 4's bounds as stored: the centre distance rounded up (it serves as an upper bound, and
// the faces are pruned against exactly this value), the lower bound rounded down.
uint16_t roundedUp(int64_t v, int shift) {
  if (v >= kFar) return fmt::kUnbounded;
  return static_cast<uint16_t>((v + (int64_t{1} << shift) - 1) >> shift);
}

uint16_t roundedDown(int64_t v, int shift) {
  if (v >= kFar) return fmt::kUnbounded;
  return static_cast<uint16_t>(std::min<int64_t>(v >> shift, fmt::kUnbounded));
}

}  // namespace

template <int D>
WhiteLeafEncoder<D>::WhiteLeafEncoder(const BoxIndex<D>& index, const BuildOptions& options, MapImage& image,
                                      FunctionStore& store, BuildStats& stats)
    : index_(index),
      image_(image),
      builder_(store),
      stats_(stats),
      shift_(image.boundShift),
      maxList_(std::min<uint64_t>(options.maxListLength, fmt::kCountMask)),
      maxLongList_(options.maxListLength > 0 ? std::min<uint64_t>(options.maxLongListLength, fmt::kCountMask) : 0),
      maxSplit_(options.maxListLength > 0 ? options.maxSplitLevels : 0) {}

template <int D>
void WhiteLeafEncoder<D>::encode(const uint32_t* base, int height, int splitsLeft) {
  const size_t leavesBefore = image_.leaves.size(), listsBefore = image_.lists.size();
  const uint64_t listLeavesBefore = stats_.listLeaves;
  if (encodeAsLists(base, height, splitsLeft)) {
    if (image_.leaves.size() - leavesBefore > 1) ++stats_.splitLeaves;
    return;
  }
  // Some part needs more: then the whole leaf, unsplit, gets a long list or, past that, faces (a
  // split that still needs faces multiplies the face work and the file instead of saving).
  image_.leaves.resize(leavesBefore);
  image_.lists.resize(listsBefore);
  stats_.listLeaves = listLeavesBefore;
  const int64_t s = int64_t{1} << height;
  int64_t centre[D], lo[D];
  for (int a = 0; a < D; ++a) lo[a] = 2 * int64_t{base[a]}, centre[a] = lo[a] + s;
  const int64_t exact = index_.nearest(centre);
  fmt::LeafEntry entry = entryFor(base, height, exact);
  const int64_t dc = exact >= kFar ? kFar : int64_t{entry.centre} << shift_;
  if (dc < kFar && maxLongList_ > maxList_ && candidates(lo, s, dc, maxLongList_)) {
    emitList(entry, lo, s);
    ++stats_.longListLeaves;
    return;
  }
  emitFaces(entry, base, centre, s, dc, exact);
}

template <int D>
fmt::LeafEntry WhiteLeafEncoder<D>::entryFor(const uint32_t* base, int height, int64_t exact) const {
  return {eodm::morton::encode<D>(base) | (uint64_t(height) << fmt::kHeightShift), 0, roundedUp(exact, shift_), 0};
}

template <int D>
bool WhiteLeafEncoder<D>::encodeAsLists(const uint32_t* base, int height, int splitsLeft) {
  if (maxList_ == 0) return false;
  const int64_t s = int64_t{1} << height;  // voxels; also the centre offset in half voxels
  int64_t centre[D], lo[D];
  for (int a = 0; a < D; ++a) lo[a] = 2 * int64_t{base[a]}, centre[a] = lo[a] + s;
  const int64_t exact = index_.nearest(centre);
  if (exact >= kFar) return false;  // no obstacle at all: the face encoding stores nothing
  fmt::LeafEntry entry = entryFor(base, height, exact);
  // The runtime's upper bound U(p) = dc + L1(p - centre) uses the rounded value; so does the list.
  const int64_t dc = int64_t{entry.centre} << shift_;
  if (candidates(lo, s, dc, maxList_)) {
    emitList(entry, lo, s);
    return true;
  }
  if (splitsLeft == 0 || height == 0) return false;
  const uint32_t half = uint32_t{1} << (height - 1);
  for (uint32_t c = 0; c < (1u << D); ++c) {
    uint32_t child[D];
    for (int a = 0; a < D; ++a) child[a] = base[a] + (((c >> a) & 1) ? half : 0);
    if (!encodeAsLists(child, height - 1, splitsLeft - 1)) return false;
  }
  return true;
}

template <int D>
bool WhiteLeafEncoder<D>::candidates(const int64_t* lo, int64_t s, int64_t dc, size_t limit) {
  // Fact 6: every point's nearest box is within U(p) <= dc + D*s/2 voxels (dc + D*s half
  // voxels) of the point, so within that distance of the leaf.
  int64_t hi[D];
  for (int a = 0; a < D; ++a) hi[a] = lo[a] + 2 * s;
  list_.clear();
  index_.within(lo, hi, dc + D * s, [&](uint32_t i) {
    list_.push_back(i);
    return list_.size() <= limit;
  });
  return list_.size() <= limit;
}

template <int D>
void WhiteLeafEncoder<D>::emitList(fmt::LeafEntry& entry, const int64_t* lo, int64_t s) {
  int64_t hi[D];
  for (int a = 0; a < D; ++a) hi[a] = lo[a] + 2 * s;
  int64_t lower = kFar;  // the exact minimum over the leaf: its nearest box is in the list
  for (uint32_t i : list_) {
    const Box<D>& b = index_.boxes()[i];
    int64_t blo[D], bhi[D];
    for (int a = 0; a < D; ++a) blo[a] = 2 * int64_t{b.lo[a]}, bhi[a] = 2 * int64_t{b.hi[a]};
    lower = std::min(lower, l1BoxBox<D>(lo, hi, blo, bhi));
  }
  // Nearest to the centre first: a collision query stops at the first box within its radius.
  int64_t centre[D];
  for (int a = 0; a < D; ++a) centre[a] = lo[a] + s;
  auto centreDistance = [&](uint32_t i) {
    const Box<D>& b = index_.boxes()[i];
    int64_t blo[D], bhi[D];
    for (int a = 0; a < D; ++a) blo[a] = 2 * int64_t{b.lo[a]}, bhi[a] = 2 * int64_t{b.hi[a]};
    return l1PointBox<D>(centre, blo, bhi);
  };
  std::sort(list_.begin(), list_.end(),
            [&](uint32_t x, uint32_t y) { return std::make_pair(centreDistance(x), x) < std::make_pair(centreDistance(y), y); });
  entry.key |= fmt::kListBit | (uint64_t{list_.size()} << fmt::kCountShift);
  if (list_.size() == 1) {
    entry.first = list_[0];
  } else {
    entry.first = static_cast<uint32_t>(image_.lists.size());
    image_.lists.insert(image_.lists.end(), list_.begin(), list_.end());
  }
  entry.lower = roundedDown(lower, shift_);
  image_.leaves.push_back(entry);
  ++stats_.listLeaves;
}

template <int D>
void WhiteLeafEncoder<D>::emitFaces(fmt::LeafEntry& entry, const uint32_t* base, const int64_t* centre, int64_t s,
                                    int64_t dc, int64_t exact) {
  entry.first = static_cast<uint32_t>(image_.faces.size());
  int64_t lower = exact;
  uint64_t kept = 0;
  for (int f = 0; f < 2 * D && dc < kFar; ++f) {
    const int a = f >> 1;
    const bool upper = f & 1;
    const int32_t plane = static_cast<int32_t>(base[a] + (upper ? s : 0));
    int64_t faceCentre[D];
    std::copy(centre, centre + D, faceCentre);
    faceCentre[a] = 2 * int64_t{plane};
    // Fact 5 with the leaf's own bound: only boxes this close can be nearest on the face.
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
    ++kept;
    lower = std::min(lower, fn.min);
    const uint32_t min = static_cast<uint32_t>(std::min<int64_t>(fn.min, fmt::kMaxFaceMin));
    image_.faces.push_back({fn.ref, (min << 3) | static_cast<uint32_t>(f)});
  }
  entry.key |= kept << fmt::kCountShift;
  entry.lower = roundedDown(lower, shift_);
  image_.leaves.push_back(entry);
}

template class WhiteLeafEncoder<2>;
template class WhiteLeafEncoder<3>;

}  // namespace eodmc
