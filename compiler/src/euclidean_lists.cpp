#include "euclidean_lists.hpp"

#include <algorithm>

namespace eodmc {

namespace {

// How many times a cell is halved, at most, to show that a box is nowhere needed (each half
// dominated by some kept box). Measured on factoryMapping (docs/benchmarks.md): 1 halving took
// its parts from 2.75 to 2.20 million entries, 2 to 1.94 at the same build time, 3 to 1.82 at a
// third more.
constexpr int kPieceDepth = 2;

// The gap from t to [lo, hi] along one axis.
int64_t gapTo(int64_t t, int64_t lo, int64_t hi) { return std::max<int64_t>({0, lo - t, t - hi}); }

}  // namespace

template <int D>
typename EuclideanLists<D>::HalfBox EuclideanLists<D>::halfBox(uint32_t box) const {
  const Box<D>& b = index_.boxes()[box];
  HalfBox h;
  for (int a = 0; a < D; ++a) h.lo[a] = 2 * int64_t{b.lo[a]}, h.hi[a] = 2 * int64_t{b.hi[a]};
  return h;
}

template <int D>
typename EuclideanLists<D>::Ranked EuclideanLists<D>::rank(uint32_t box, const int64_t* lo, const int64_t* hi) const {
  const HalfBox b = halfBox(box);
  Ranked r{0, 0, box};
  for (int a = 0; a < D; ++a) {
    const int64_t near = std::max<int64_t>({0, b.lo[a] - hi[a], lo[a] - b.hi[a]});
    const int64_t far = std::max(gapTo(lo[a], b.lo[a], b.hi[a]), gapTo(hi[a], b.lo[a], b.hi[a]));  // convex: an end
    r.near += near * near;
    r.far += far * far;
  }
  return r;
}

template <int D>
bool EuclideanLists<D>::nowhereFarther(const HalfBox& x, const HalfBox& y, const int64_t* lo, const int64_t* hi) {
  // Per axis, the least of y's squared term less x's over [lo, hi]. Between consecutive
  // coordinates of the two boxes each term is 0 or a square of unit leading coefficient, so the
  // difference is linear, concave, or a square whose vertex is one of y's coordinates: its least
  // value is at a cell end or at one of the four coordinates inside the cell (docs/math.md §8).
  int64_t least = 0;
  for (int a = 0; a < D; ++a) {
    const int64_t at[6] = {lo[a], hi[a], x.lo[a], x.hi[a], y.lo[a], y.hi[a]};
    int64_t m = INT64_MAX;
    for (const int64_t t : at) {
      if (t < lo[a] || t > hi[a]) continue;
      const int64_t gy = gapTo(t, y.lo[a], y.hi[a]), gx = gapTo(t, x.lo[a], x.hi[a]);
      m = std::min(m, gy * gy - gx * gx);
    }
    least += m;
  }
  return least >= 0;
}

template <int D>
bool EuclideanLists<D>::dominatedPiecewise(const HalfBox& y, const int64_t* lo, const int64_t* hi, int depth) const {
  // Each of the cell's 2^D halves (split at the middle of every axis) needs a kept box nowhere
  // farther than y there, or else each of its own halves does, down to `depth`; the boxes may
  // differ from piece to piece (docs/math.md §8). Pieces end on half-voxel coordinates, where
  // nowhereFarther is exact.
  for (int piece = 0; piece < (1 << D); ++piece) {
    int64_t plo[D], phi[D];
    for (int a = 0; a < D; ++a) {
      const int64_t mid = (lo[a] + hi[a]) / 2;
      if (piece >> a & 1) plo[a] = mid, phi[a] = hi[a];
      else plo[a] = lo[a], phi[a] = mid;
    }
    bool covered = false;
    for (size_t k = 0; k < kept_.size() && !covered; ++k) covered = nowhereFarther(kept_[k].box, y, plo, phi);
    if (!covered && !(depth > 1 && phi[0] - plo[0] >= 2 && dominatedPiecewise(y, plo, phi, depth - 1))) return false;
  }
  return true;
}

template <int D>
bool EuclideanLists<D>::extend(const int64_t* lo, const int64_t* hi, const std::vector<uint32_t>& listed,
                               std::vector<uint32_t>& extra) {
  extra.clear();
  if (maxLength_ == 0 || listed.empty()) return false;
  int64_t bound = INT64_MAX;  // F: no point of the cell is farther than this from its nearest box
  for (const uint32_t b : listed) bound = std::min(bound, rank(b, lo, hi).far);
  // The search's time stays in proportion to the list it may produce.
  const size_t cap = std::max<size_t>(256, 64 * maxLength_);
  size_t seen = 0;
  ranked_.clear();
  index_.withinSquared(lo, hi, bound, [&](uint32_t i) {
    if (++seen > cap) return false;
    const Ranked r = rank(i, lo, hi);
    ranked_.push_back(r);
    bound = std::min(bound, r.far);  // any box's farthest distance bounds F
    return true;
  });
  if (seen > cap) return false;
  // Nearer boxes first, as likely dominators; ties by index, so the list is the same every build.
  std::sort(ranked_.begin(), ranked_.end(),
            [](const Ranked& x, const Ranked& y) { return x.near != y.near ? x.near < y.near : x.box < y.box; });
  sortedListed_.assign(listed.begin(), listed.end());
  std::sort(sortedListed_.begin(), sortedListed_.end());
  kept_.clear();
  for (const Ranked& r : ranked_) {
    if (r.near > bound) break;  // sorted: no later box is nearer than F anywhere
    const HalfBox y = halfBox(r.box);
    bool dominated = false;
    // A box nowhere farther than y has no larger farthest distance, which rejects most pairs.
    for (size_t k = 0; k < kept_.size() && !dominated; ++k)
      dominated = kept_[k].far <= r.far && nowhereFarther(kept_[k].box, y, lo, hi);
    if (!dominated && !kept_.empty()) dominated = dominatedPiecewise(y, lo, hi, kPieceDepth);
    if (dominated) continue;
    kept_.push_back({y, r.far});
    if (!std::binary_search(sortedListed_.begin(), sortedListed_.end(), r.box)) {
      extra.push_back(r.box);
      if (extra.size() > maxLength_) return false;
    }
  }
  // By box: the parts of the cells that share a list are merged (list_store.hpp).
  std::sort(extra.begin(), extra.end());
  return true;
}

template class EuclideanLists<2>;
template class EuclideanLists<3>;

}  // namespace eodmc
