#include "region_builder.hpp"

#include <algorithm>
#include <cassert>
#include <cstdlib>

namespace eodmc {

namespace fmt = eodm::format;

namespace {

int32_t stored(int64_t v) { return v >= kFar ? fmt::kInfinity : static_cast<int32_t>(v); }

// Projections lying wholly beyond face e of the cell (axis e/2, upper side when e is odd), as
// boxes one dimension down with the normal gap added to their weight. Those that cannot go
// below `cap` are left out.
template <int K>
std::vector<WeightedBox<K - 1>> beyondFace(const std::vector<WeightedBox<K>>& boxes, const int64_t* lo,
                                           int64_t size, int e, int64_t cap) {
  const int b = e >> 1;
  const bool upper = e & 1;
  const int64_t plane = lo[b] + (upper ? size : 0);
  std::vector<WeightedBox<K - 1>> out;
  for (const WeightedBox<K>& box : boxes) {
    int64_t gap;
    if (upper) {
      if (box.lo[b] < plane) continue;
      gap = box.lo[b] - plane;
    } else {
      if (box.hi[b] > plane) continue;
      gap = plane - box.hi[b];
    }
    WeightedBox<K - 1> p;
    p.w = box.w + gap;
    if (p.w >= cap) continue;
    for (int a = 0, k = 0; a < K; ++a)
      if (a != b) p.lo[k] = box.lo[a], p.hi[k] = box.hi[a], ++k;
    out.push_back(p);
  }
  return out;
}

// The anchor's bound (§4 at the face level) tightens the cap over the region [lo, hi].
template <int K>
int64_t anchoredCap(const int64_t* lo, const int64_t* hi, int64_t cap, const Anchor<K>* anchor) {
  if (anchor == nullptr) return cap;
  int64_t far = 0;
  for (int b = 0; b < K; ++b) far += std::max(std::llabs(lo[b] - anchor->point[b]), std::llabs(hi[b] - anchor->point[b]));
  return std::min(cap, anchor->base + far);
}

// Drops the boxes that cannot be the nearest anywhere in the region [lo, hi].
template <int K>
void keepCandidates(std::vector<WeightedBox<K>>& boxes, const int64_t* lo, const int64_t* hi, int64_t cap) {
  // Keep what can go below the cap somewhere in the region.
  boxes.erase(std::remove_if(boxes.begin(), boxes.end(),
                             [&](const WeightedBox<K>& x) { return x.w + l1BoxBox<K>(lo, hi, x.lo, x.hi) >= cap; }),
              boxes.end());
  if (boxes.empty()) return;
  // §5 inside the region: any one box bounds the function from above everywhere in it (by
  // its weight plus its farthest distance from the region); a box that stays above the best
  // such bound everywhere is never the nearest here. Far from obstacles this drops most of
  // thousands of candidates at once.
  int64_t upper = kFar;
  for (const WeightedBox<K>& x : boxes) {
    int64_t far = x.w;
    for (int b = 0; b < K; ++b) far += std::max<int64_t>({0, x.lo[b] - lo[b], hi[b] - x.hi[b]});
    upper = std::min(upper, far);
  }
  boxes.erase(std::remove_if(boxes.begin(), boxes.end(),
                             [&](const WeightedBox<K>& x) { return x.w + l1BoxBox<K>(lo, hi, x.lo, x.hi) > upper; }),
              boxes.end());
}

// The lowest projection meeting the region's interior (kFar for none), and whether one of that
// height covers it.
template <int K>
int64_t lowestHeight(const std::vector<WeightedBox<K>>& boxes, const int64_t* lo, const int64_t* hi, bool& covered) {
  int64_t eta = kFar;
  covered = false;
  for (const WeightedBox<K>& x : boxes) {
    bool meets = true, covers = true;
    for (int b = 0; b < K; ++b) {
      meets &= x.lo[b] < hi[b] && x.hi[b] > lo[b];
      covers &= x.lo[b] <= lo[b] && x.hi[b] >= hi[b];
    }
    if (!meets) continue;
    if (x.w < eta) eta = x.w, covered = covers;
    else if (x.w == eta) covered |= covers;
  }
  return eta;
}

}  // namespace

template <int K>
BuiltFunction RegionBuilder::build(const int64_t* lo, int64_t size, std::vector<WeightedBox<K>>& boxes,
                                   int64_t cap, const Anchor<K>* anchor) {
  static_assert(K == 1 || K == 2);
  int64_t hi[K];
  for (int b = 0; b < K; ++b) hi[b] = lo[b] + size;
  cap = anchoredCap<K>(lo, hi, cap, anchor);
  keepCandidates<K>(boxes, lo, hi, cap);
  if (boxes.empty()) return {};
  bool covered;
  const int64_t eta = lowestHeight<K>(boxes, lo, hi, covered);
  // Heights vary inside: split. Integer boxes always cover a unit cell they meet.
  if (eta < kFar && !covered) return split<K>(lo, size, boxes, cap, anchor);
  return cell<K>(lo, size, boxes, eta, cap);
}

template <int K>
BuiltFunction RegionBuilder::split(const int64_t* lo, int64_t size, const std::vector<WeightedBox<K>>& boxes,
                                   int64_t cap, const Anchor<K>* anchor) {
  assert(size > 2);
  const int64_t half = size / 2;
  uint32_t child[1 << K];
  BuiltFunction result;
  bool any = false;
  for (int c = 0; c < (1 << K); ++c) {
    int64_t clo[K];
    for (int b = 0; b < K; ++b) clo[b] = lo[b] + (((c >> b) & 1) ? half : 0);
    // Only what can go below the child's cap is handed down (the child filters again with its
    // own, tighter cap; this pass just avoids copying everything).
    int64_t chi[K];
    for (int b = 0; b < K; ++b) chi[b] = clo[b] + half;
    std::vector<WeightedBox<K>> sub;
    sub.reserve(boxes.size());
    for (const WeightedBox<K>& x : boxes)
      if (x.w + l1BoxBox<K>(clo, chi, x.lo, x.hi) < cap) sub.push_back(x);
    const BuiltFunction f = build<K>(clo, half, sub, cap, anchor);
    child[c] = f.ref;
    any |= f.ref != fmt::kNoRef;
    result.min = std::min(result.min, f.min);
  }
  if (!any) return {};
  if constexpr (K == 1) result.ref = store_.add(fmt::Inner1{{child[0], child[1]}});
  else result.ref = store_.add(fmt::Inner2{{child[0], child[1], child[2], child[3]}});
  return result;
}

template <int K>
BuiltFunction RegionBuilder::cell(const int64_t* lo, int64_t size, const std::vector<WeightedBox<K>>& boxes,
                                  int64_t eta, int64_t cap) {
  if (eta >= cap) eta = kFar;
  const int64_t faceCap = std::min(cap, eta);
  int64_t cellMin = eta;
  BuiltFunction result;
  if constexpr (K == 1) {
    int64_t end[2];
    for (int e = 0; e < 2; ++e) {
      end[e] = kFar;
      for (const WeightedBox<0>& p : beyondFace<1>(boxes, lo, size, e, faceCap)) end[e] = std::min(end[e], p.w);
      cellMin = std::min(cellMin, end[e]);
    }
    if (cellMin >= cap) return {};
    result.ref = store_.add(fmt::Cell1{stored(eta), {stored(end[0]), stored(end[1])}});
  } else {
    fmt::Cell2 cell{stored(eta), {fmt::kNoRef, fmt::kNoRef, fmt::kNoRef, fmt::kNoRef}};
    for (int e = 0; e < 4; ++e) {
      std::vector<WeightedBox<1>> edge = beyondFace<2>(boxes, lo, size, e, faceCap);
      const int b = e >> 1;
      const BuiltFunction f = build<1>(&lo[1 - b], size, edge, faceCap, nullptr);
      cell.edge[e] = f.ref;
      cellMin = std::min(cellMin, f.min);
    }
    if (cellMin >= cap) return {};
    result.ref = store_.add(cell);
  }
  result.min = cellMin;
  return result;
}

template BuiltFunction RegionBuilder::build<1>(const int64_t*, int64_t, std::vector<WeightedBox<1>>&, int64_t,
                                               const Anchor<1>*);
template BuiltFunction RegionBuilder::build<2>(const int64_t*, int64_t, std::vector<WeightedBox<2>>&, int64_t,
                                               const Anchor<2>*);

}  // namespace eodmc
