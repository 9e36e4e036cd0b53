// The query path: find the leaf holding the point, then answer from the leaf's bounds (math
// note, Fact 4) or, when they do not decide, from its face functions (Facts 1-3). No
// allocation, no I/O; every index read from the file is clamped to its section.
#include <algorithm>
#include <cmath>
#include <string>

#include "eodm/detail/region_function.hpp"
#include "eodm/eodm.hpp"
#include "eodm/format.hpp"
#include "eodm/morton.hpp"

namespace eodm {

namespace fmt = eodm::format;
using detail::halfUnits;
using detail::kInf;

template <int D>
struct QueryEngine {
  const Map& m;

  struct Leaf {
    uint64_t index;
    uint32_t base[D];  // voxel coordinates of the leaf's low corner
    uint32_t size;     // edge length in voxels
  };

  // Converts world coordinates to voxels; false when outside the closed world box or NaN.
  bool toVoxels(const double* p, double* v) const {
    const double n = static_cast<double>(uint32_t{1} << m.levels_);
    for (int a = 0; a < D; ++a) {
      v[a] = (p[a] - m.origin_[a]) * m.invVoxelSize_;
      if (!(v[a] >= 0.0 && v[a] <= n)) return false;  // also false for NaN
    }
    return true;
  }

  Leaf findLeaf(const double* v) const {
    const uint32_t last = (uint32_t{1} << m.levels_) - 1;
    uint32_t cell[D];
    for (int a = 0; a < D; ++a) cell[a] = std::min(static_cast<uint32_t>(v[a]), last);
    const uint64_t code = morton::encode<D>(cell);
    // The top table names the leaf holding the first voxel of each top cell; the leaf holding
    // `code` lies between that entry and the next one.
    const int shift = D * (m.levels_ - m.topLevels_);
    const uint64_t top = code >> shift;
    uint64_t lo = m.topTable_[top], hi = m.topTable_[top + 1];
    const uint64_t maxIndex = m.leafCount_ - 1;
    lo = std::min<uint64_t>(lo, maxIndex);
    hi = std::min<uint64_t>(std::max(hi, lo), maxIndex);
    // last index in [lo, hi] whose code <= code
    const uint64_t* first = m.leafCodes_ + lo + 1;
    const uint64_t* it = std::upper_bound(first, m.leafCodes_ + hi + 1, code);
    Leaf leaf;
    leaf.index = static_cast<uint64_t>(it - m.leafCodes_) - 1;
    const uint64_t start = m.leafCodes_[leaf.index];
    const uint64_t end = leaf.index + 1 < m.leafCount_ ? m.leafCodes_[leaf.index + 1]
                                                       : uint64_t{1} << (D * m.levels_);
    // A leaf of height h covers 2^(D*h) codes; derive h from the span (clamped for bad files).
    const uint64_t span = end > start ? end - start : 1;
    int h = (63 - __builtin_clzll(span)) / D;
    h = std::min(h, static_cast<int>(m.levels_));
    leaf.size = uint32_t{1} << h;
    morton::decode<D>(start, leaf.base);
    return leaf;
  }

  detail::RegionTables tables() const {
    return {static_cast<const fmt::Cell1*>(m.cell1_),  m.cell1Count_,
            static_cast<const fmt::Inner1*>(m.inner1_), m.inner1Count_,
            static_cast<const fmt::Cell2*>(m.cell2_),  m.cell2Count_,
            static_cast<const fmt::Inner2*>(m.inner2_), m.inner2Count_};
  }

  const fmt::WhiteRecord<D>* whiteRecord(const Leaf& leaf) const {
    const uint32_t ref = m.leafRefs_[leaf.index];
    if (ref == fmt::kBlackLeaf || ref >= m.whiteCount_) return nullptr;
    return static_cast<const fmt::WhiteRecord<D>*>(m.white_) + ref;
  }

  // L1 distance from v to the leaf's centre, in voxels.
  static double centreOffset(const Leaf& leaf, const double* v) {
    double s = 0;
    for (int a = 0; a < D; ++a) s += std::fabs(v[a] - (leaf.base[a] + 0.5 * leaf.size));
    return s;
  }

  // Distance through the faces, in half voxels, exact when it is at most `limit` (otherwise some
  // number above the limit). `best` starts at the upper bound of Fact 4.
  double throughFaces(const fmt::WhiteRecord<D>& w, const Leaf& leaf, const double* v, double best,
                      double limit) const {
    const detail::RegionTables T = tables();
    const double s = leaf.size;
    for (int f = 0; f < 2 * D; ++f) {
      const uint32_t ref = w.faceRef[f];
      if (ref == fmt::kNoRef) continue;
      const int a = f >> 1;
      const double gap = 2.0 * ((f & 1) ? leaf.base[a] + s - v[a] : v[a] - leaf.base[a]);
      const double bound = std::min(best, limit);
      if (gap + halfUnits(w.faceMin[f]) > bound) continue;
      double q[D - 1];
      for (int b = 0, k = 0; b < D; ++b)
        if (b != a) q[k++] = v[b] - leaf.base[b];
      double value;
      if constexpr (D == 2)
        value = gap + detail::RegionFunction<1>::eval(T, ref, q[0], s, bound - gap);
      else
        value = gap + detail::RegionFunction<2>::eval(T, ref, q[0], q[1], s, bound - gap);
      if (value < best) best = value;
    }
    return best;
  }

  // Exact distance in voxels for a point inside the world (v in voxels).
  double distanceVoxels(const double* v) const {
    const Leaf leaf = findLeaf(v);
    const fmt::WhiteRecord<D>* w = whiteRecord(leaf);
    if (w == nullptr) return 0.0;
    const double upper = halfUnits(w->centreDistance) + 2.0 * centreOffset(leaf, v);
    return 0.5 * throughFaces(*w, leaf, v, upper, kInf);
  }

  Status check(const double* p, double r) const {
    double v[D];
    if (!toVoxels(p, v)) return Status::Outside;
    const double r2 = 2.0 * r * m.invVoxelSize_;  // radius in half voxels
    const Leaf leaf = findLeaf(v);
    const fmt::WhiteRecord<D>* w = whiteRecord(leaf);
    if (w == nullptr) return Status::Collision;
    const double offset = 2.0 * centreOffset(leaf, v);
    const double centre = halfUnits(w->centreDistance);
    if (r2 >= centre + offset) return Status::Collision;  // upper bound reached
    if (r2 < halfUnits(w->lowerBound) || r2 < centre - offset) return Status::Free;
    return throughFaces(*w, leaf, v, centre + offset, r2) <= r2 ? Status::Collision : Status::Free;
  }

  double distance(const double* p) const {
    double v[D];
    if (!toVoxels(p, v)) return std::numeric_limits<double>::quiet_NaN();
    return distanceVoxels(v) * m.voxelSize_;
  }

  // L1 distance in voxels from v to the box [base, base + size].
  static double boxDistance(const double* v, const uint32_t* base, double size) {
    double s = 0;
    for (int a = 0; a < D; ++a) {
      const double lo = base[a], hi = base[a] + size;
      if (v[a] < lo) s += lo - v[a];
      else if (v[a] > hi) s += v[a] - hi;
    }
    return s;
  }

  struct Search {
    double radius;  // voxels: nodes farther than this cannot hold the answer
    double best = kInf;
    uint64_t bestLeaf = 0;
  };

  // Bounded search of the implicit octree for the black leaf nearest to v (thesis: the node is
  // reported after the distance is known). Recursion depth is at most `levels`.
  void searchBlack(const double* v, uint64_t code, int height, Search& s) const {
    uint32_t base[D];
    morton::decode<D>(code, base);
    const double size = static_cast<double>(uint64_t{1} << height);
    const double d = boxDistance(v, base, size);
    if (d > s.radius || d >= s.best) return;
    double cellCentre[D];
    for (int a = 0; a < D; ++a) cellCentre[a] = base[a] + 0.5;
    const Leaf leaf = findLeaf(cellCentre);
    const uint64_t span = uint64_t{1} << (D * height);
    if (uint64_t{leaf.size} >= (uint64_t{1} << height) || height == 0) {
      if (m.leafRefs_[leaf.index] == fmt::kBlackLeaf) {
        const double dl = boxDistance(v, leaf.base, leaf.size);
        if (dl < s.best) {
          s.best = dl;
          s.bestLeaf = leaf.index;
        }
      }
      return;
    }
    const uint64_t childSpan = span >> D;
    for (uint64_t c = 0; c < (uint64_t{1} << D); ++c) searchBlack(v, code + c * childSpan, height - 1, s);
  }

  Hit closest(const double* p) const {
    Hit hit;
    double v[D];
    if (!toVoxels(p, v)) {
      hit.distance = std::numeric_limits<double>::quiet_NaN();
      return hit;
    }
    const double dist = distanceVoxels(v);
    hit.distance = dist * m.voxelSize_;
    hit.status = dist == 0.0 ? Status::Collision : Status::Free;
    if (!std::isfinite(dist)) return hit;
    Search s;
    s.radius = dist + 1e-9 * (1.0 + dist);
    searchBlack(v, 0, m.levels_, s);
    if (s.best <= s.radius) {
      const Leaf leaf = [&] {
        double c[D];
        uint32_t b[D];
        morton::decode<D>(m.leafCodes_[s.bestLeaf], b);
        for (int a = 0; a < D; ++a) c[a] = b[a] + 0.5;
        return findLeaf(c);
      }();
      hit.morton = m.leafCodes_[leaf.index];
      hit.depth = m.levels_ - (31 - __builtin_clz(leaf.size));
    }
    return hit;
  }
};

double Map::distance(const double* p) const {
  return dimension_ == 2 ? QueryEngine<2>{*this}.distance(p) : QueryEngine<3>{*this}.distance(p);
}

Status Map::check(const double* p, double r) const {
  return dimension_ == 2 ? QueryEngine<2>{*this}.check(p, r) : QueryEngine<3>{*this}.check(p, r);
}

bool Map::collides(const double* p, double r) const { return check(p, r) != Status::Free; }

Hit Map::closest(const double* p) const {
  return dimension_ == 2 ? QueryEngine<2>{*this}.closest(p) : QueryEngine<3>{*this}.closest(p);
}

std::string Map::locationalCode(uint64_t morton, int depth) const {
  std::string lc;
  if (depth < 0) return lc;
  const int d = dimension_;
  for (int j = 0; j < depth; ++j) {
    const int shift = d * (levels_ - 1 - j);
    lc.push_back(static_cast<char>('0' + ((morton >> shift) & ((1u << d) - 1))));
  }
  return lc;
}

}  // namespace eodm
