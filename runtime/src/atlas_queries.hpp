// The atlas's queries on Atlas::Impl (docs/atlas.md, "Why the answers are exact"), shared by
// atlas_query.cpp (distance, check, closest), atlas_signed.cpp (signed distance, gradient) and
// atlas_motion.cpp (motion checks): where a point lies, how far its tile decides, and the walk
// over the neighbouring tiles. Private: included only by runtime/src.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "atlas_impl.hpp"
#include "query_engine.hpp"

namespace eodm {

// Queries on Atlas::Impl, kept out of the public header.
struct AtlasQueries {
  const Atlas::Impl& m;

  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  static constexpr double kInfinity = std::numeric_limits<double>::infinity();
  // As QueryEngine::toVoxels: a point a rounding error outside the extent is on its boundary.
  static constexpr double kBoundarySlack = 1e-9;
  // Comparisons of a distance with a box's, made strict by this much so that rounding can only
  // send a query to the neighbours (which is always exact), never keep one from them.
  static constexpr double kRoundingMargin = 1e-12;
  // The relative rounding a Euclidean lower bound (neighbourDistance) is trusted beyond.
  static constexpr double kLowerBoundSlack = 1e-9;

  struct Located {
    double v[3];                   // voxels, clamped into the extent
    uint32_t cell[3] = {0, 0, 0};  // the tile's grid position, relative to tileLo
    size_t tile;                   // the record of the tile holding v (record i is grid cell i)
  };

  // The distance in `metric` (voxels) from v to the box [lo, hi].
  static double boxDistance(const double* v, const int64_t* lo, const int64_t* hi, int d, Metric metric) {
    double l1 = 0, squares = 0;
    for (int a = 0; a < d; ++a) {
      const double gap = std::max({0.0, lo[a] - v[a], v[a] - hi[a]});
      l1 += gap;
      squares += gap * gap;
    }
    return metric == Metric::L1 ? l1 : std::sqrt(squares);
  }

  bool locate(const double* p, Located& q) const {
    for (int a = 0; a < m.d; ++a) {
      double v = (p[a] - m.origin[a]) * m.invVoxelSize;
      const double lo = m.extentLo[a], hi = m.extentHi[a];
      if (!(v >= lo - kBoundarySlack && v <= hi + kBoundarySlack)) return false;  // also NaN
      v = std::min(std::max(v, lo), hi);
      q.v[a] = v;
      const uint32_t voxel = std::min(static_cast<uint32_t>(v), m.extentHi[a] - 1);
      q.cell[a] = (voxel >> m.tileLevels) - m.tileLo[a];
    }
    q.tile = m.tileIndex(q.cell);
    return true;
  }

  // How far the tile's answers are complete: the least distance from v to a face of its reach
  // that is not on the world's edge (voxels; +inf when its reach is the world). A tile's reach,
  // the voxel box its obstacles are complete in, is the tile (the first and last along an axis
  // reaching on to the world's edge) grown by the halo and clipped to the world; computed from
  // the tile's grid position alone, so that a query reads no record.
  double completeWithin(const Located& q) const {
    const int64_t edge = int64_t{1} << m.tileLevels, world = m.world, halo = m.halo;
    double least = kInfinity;
    for (int a = 0; a < m.d; ++a) {
      const int64_t t = int64_t{q.cell[a]} + m.tileLo[a];
      const int64_t lo = q.cell[a] == 0 ? 0 : t * edge - halo;
      const int64_t hi = q.cell[a] + 1 == m.tileDims[a] ? world : (t + 1) * edge + halo;
      if (lo > 0) least = std::min(least, q.v[a] - static_cast<double>(lo));
      if (hi < world) least = std::min(least, static_cast<double>(hi) - q.v[a]);
    }
    return least;
  }

  // A world distance r (or a radius) that the tile alone decides: every obstacle within r of v
  // lies in its reach, since both metrics' balls lie in the L-infinity ball of radius r. Any
  // point of a tile's cube lies at least the halo inside its reach, which settles most checks
  // with one comparison.
  bool decidedByTile(const Located& q, double r) const {
    const double reach = r * m.invVoxelSize * (1 + kRoundingMargin);
    return reach < static_cast<double>(m.halo) || reach < completeWithin(q);
  }

  // Calls visit(tile) for every tile other than q's that has obstacles whose own bounding box
  // lies within `*bound` (world units) of v, in `metric`, until visit returns true; visit may
  // lower *bound. The tiles are taken ring by ring around q's (Chebyshev distance k on the tile
  // grid), each ring's candidates nearest box first, and the walk stops at the first ring whose
  // inside lies wholly beyond the bound: the own parts partition the world, so every obstacle
  // of a tile in ring k or further lies outside the block of rings < k, at least as far from v
  // as that block's nearest inner face (both metrics' distances are at least the L-infinity
  // one). A query thus costs the few tiles around it, not the grid, even with an infinite bound.
  template <class Visit>
  void forNeighbours(const Located& q, Metric metric, const double* bound, Visit visit) const {
    forTiles(q, metric, bound, [&](size_t i, int64_t* lo, int64_t* hi) {
      const format::TileRecord& r = m.records[i];
      if (!(r.flags & format::kTileHasObstacles)) return false;
      for (int a = 0; a < m.d; ++a) lo[a] = r.ownLo[a], hi[a] = r.ownHi[a];
      return true;
    }, visit);
  }

  // The same walk over the tiles other than q's whose part of the extent (their cube, clipped
  // to it) lies within `*bound`: every free point of the extent is in one of these parts
  // (docs/atlas.md, "Signed distance").
  template <class Visit>
  void forFreeNeighbours(const Located& q, Metric metric, const double* bound, Visit visit) const {
    const int64_t edge = int64_t{1} << m.tileLevels;
    forTiles(q, metric, bound, [&](size_t i, int64_t* lo, int64_t* hi) {
      for (int a = 0; a < m.d; ++a) {
        const int64_t t = m.records[i].index[a];
        lo[a] = std::max<int64_t>(m.extentLo[a], t * edge), hi[a] = std::min<int64_t>(m.extentHi[a], (t + 1) * edge);
      }
      return true;
    }, visit);
  }

  // The walk of forNeighbours over the tiles for which boxOf(i, lo, hi) gives a box (voxels)
  // that holds what is looked for in them.
  template <class BoxOf, class Visit>
  void forTiles(const Located& q, Metric metric, const double* bound, BoxOf boxOf, Visit visit) const {
    int64_t t[3] = {0, 0, 0}, last[3] = {0, 0, 0};
    for (int a = 0; a < m.d; ++a) t[a] = int64_t{m.records[q.tile].index[a]} - m.tileLo[a], last[a] = int64_t{m.tileDims[a]} - 1;
    const int64_t edge = int64_t{1} << m.tileLevels;
    struct Candidate {
      double distance;  // voxels, to the tile's own-obstacle box
      size_t tile;
    };
    constexpr int kChunk = 64;
    Candidate chunk[kChunk];
    int count = 0;
    bool stop = false;
    // Visits the gathered candidates nearest first, each while it can still be within the bound.
    auto flush = [&] {
      std::sort(chunk, chunk + count, [](const Candidate& x, const Candidate& y) { return x.distance < y.distance; });
      for (int k = 0; k < count && !stop; ++k) {
        if (chunk[k].distance * m.voxelSize > *bound * (1 + kRoundingMargin)) break;
        stop = visit(chunk[k].tile);
      }
      count = 0;
    };
    for (int64_t k = 1; !stop; ++k) {
      // The block of rings < k, clipped to the grid: how far v is from leaving it.
      double inside = kInfinity;
      bool wider = false;  // ring k has a cell on the grid
      int64_t from[3] = {0, 0, 0}, to[3] = {0, 0, 0};
      for (int a = 0; a < m.d; ++a) {
        const int64_t lo = t[a] - (k - 1), hi = t[a] + (k - 1);
        if (lo > 0) inside = std::min(inside, q.v[a] - static_cast<double>((lo + m.tileLo[a]) * edge)), wider = true;
        if (hi < last[a]) inside = std::min(inside, static_cast<double>((hi + 1 + m.tileLo[a]) * edge) - q.v[a]), wider = true;
        from[a] = std::max<int64_t>(0, t[a] - k), to[a] = std::min(last[a], t[a] + k);
      }
      if (!wider || inside * m.voxelSize > *bound * (1 + kRoundingMargin)) break;
      // The cells of ring k: along axis 0 only its two ends where the other axes are inside.
      for (int64_t c2 = from[2]; c2 <= to[2] && !stop; ++c2)
        for (int64_t c1 = from[1]; c1 <= to[1] && !stop; ++c1) {
          const bool innerRow = std::abs(c1 - t[1]) < k && (m.d < 3 || std::abs(c2 - t[2]) < k);
          const int64_t step = innerRow ? 2 * k : 1;
          for (int64_t c0 = innerRow ? t[0] - k : from[0]; c0 <= to[0] && !stop; c0 += step) {
            if (c0 < 0) continue;
            uint32_t cell[3] = {static_cast<uint32_t>(c0), static_cast<uint32_t>(c1), static_cast<uint32_t>(c2)};
            const size_t i = m.tileIndex(cell);
            int64_t lo[3], hi[3];
            if (!boxOf(i, lo, hi)) continue;
            const double gap = boxDistance(q.v, lo, hi, m.d, metric);
            if (gap * m.voxelSize > *bound * (1 + kRoundingMargin)) continue;
            chunk[count++] = {gap, i};
            if (count == kChunk) flush();
          }
        }
      if (!stop) flush();
    }
  }

  // Tile i's least obstacle distance from p when it is at most `bound`, else some value above
  // `bound`, by a leaf lookup of its map wherever that is exact instead of obstacleDistance's
  // box-tree walk. Let x be p clamped into the tile's extent (for p in the atlas's extent this
  // is p clamped into its reach, which holds all its obstacles o). Along each axis p - x and
  // x - o have the same sign or one is 0, so in L1 |p - o| = |p - x| + |x - o| for every o:
  // the distance at p is |p - x| plus the one at x, exactly. In Euclidean the same gives
  // |p - o|^2 >= |p - x|^2 + |x - o|^2, a lower bound; above the bound by more than rounding,
  // the tile cannot improve on it, and otherwise its box tree is walked.
  double neighbourDistance(size_t i, const double* p, Metric metric, double bound) const {
    const TileUse u = m.use(i);
    uint32_t lo[3], hi[3];
    m.tileExtent(i, lo, hi);
    double x[3], l1 = 0, squares = 0;
    for (int a = 0; a < m.d; ++a) {
      const double low = m.origin[a] + lo[a] * m.voxelSize, high = m.origin[a] + hi[a] * m.voxelSize;
      x[a] = std::min(std::max(p[a], low), high);
      const double gap = std::abs(p[a] - x[a]);
      l1 += gap;
      squares += gap * gap;
    }
    const double at = u->distance(x, metric);
    if (!std::isnan(at)) {  // NaN: x off the extent by a rounding; the box tree answers
      if (l1 == 0 || metric == Metric::L1) return l1 + at;
      const double least = std::sqrt(squares + at * at);
      if (least > bound * (1 + kLowerBoundSlack)) return least;
    }
    return u->obstacleDistance(p, metric, bound);
  }

  double distance(const double* p, Metric metric) const {
    return m.d == 3 ? distanceIn<3>(p, metric) : distanceIn<2>(p, metric);
  }

  // distance() with the tile's engine called directly, as checkIn() calls it.
  template <int D>
  double distanceIn(const double* p, Metric metric) const {
    Located q;
    if (!locate(p, q)) return kNaN;
    double best = QueryEngine<D>(*m.use(q.tile)).distanceAt(q.v, metric);
    if (decidedByTile(q, best)) return best;
    forNeighbours(q, metric, &best, [&](size_t i) {
      best = std::min(best, neighbourDistance(i, p, metric, best));
      return false;
    });
    return best;
  }

  Status check(const double* p, double r, Metric metric) const {
    return m.d == 3 ? checkIn<3>(p, r, metric) : checkIn<2>(p, r, metric);
  }

  // check() with the tile's engine called directly: the tile is in the atlas's frame, so it
  // takes the same point in voxels, which lies in its cube and so in its extent.
  template <int D>
  Status checkIn(const double* p, double r, Metric metric) const {
    Located q;
    if (!locate(p, q)) return Status::Outside;
    Status own;
    {
      const TileUse u = m.use(q.tile);
      const QueryEngine<D> tile(*u);
      own = metric == Metric::L1 ? tile.checkAt(q.v, r)
                                 : tile.checkEuclideanAt(q.v, QueryEngine<D>::failClosed(r) * m.invVoxelSize);
    }
    if (own != Status::Free || decidedByTile(q, r)) return own;
    bool hit = false;
    const double bound = r;
    forNeighbours(q, metric, &bound, [&](size_t i) {
      hit = neighbourDistance(i, p, metric, r) <= r;
      return hit;
    });
    return hit ? Status::Collision : Status::Free;
  }

  Hit closest(const double* p, Metric metric) const {
    Located q;
    if (!locate(p, q)) {
      Hit outside;
      outside.distance = outside.signedDistance = kNaN;
      return outside;
    }
    Hit best = m.use(q.tile)->closest(p, metric);
    // When the tile finds p inside an obstacle its closest() carries its own free search.
    const bool ownInside = best.distance == 0.0;
    if (!decidedByTile(q, best.distance)) {
      double bound = best.distance;
      forNeighbours(q, metric, &bound, [&](size_t i) {
        Hit h;
        if (m.use(i)->obstacleDistance(p, metric, bound, &h) < bound) best = h, bound = h.distance;
        return false;
      });
    }
    if (best.distance == 0.0 && !(ownInside && freeDecidedByTile(q, -best.signedDistance * m.invVoxelSize)))
      completeInside(q, metric, best);
    return best;
  }

  // --- The signed distance and its gradient (atlas_signed.cpp) ---

  // How far the tile's free space is complete: the least distance from v to a face of its map's
  // extent that is not on the atlas's extent (voxels; +inf when its extent is the atlas's).
  // Beyond the atlas's extent nothing is free, so those faces hide nothing.
  double freeCompleteWithin(const Located& q) const;
  // A free distance f (voxels) that the tile's own search decides: 0, or its ball lies in the
  // tile's extent but for faces on the atlas's.
  bool freeDecidedByTile(const Located& q, double f) const {
    const double c = freeCompleteWithin(q);
    return f == 0.0 || c == kInfinity || f * (1 + kRoundingMargin) < c;
  }
  // The distance (voxels) from q to the nearest free point of the atlas, +inf when there is
  // none; that point goes to `nearest` (voxels, q's point when there is none).
  double freeDistance(const Located& q, Metric metric, double* nearest) const;
  // closest()'s answer at a point inside an obstacle completed: the signed distance and the
  // nearest free point, as Map::closest gives them.
  void completeInside(const Located& q, Metric metric, Hit& hit) const;
  double signedDistance(const double* p, Metric metric) const;
  bool gradient(const double* p, Metric metric, double* g) const;
  // Whether voxel `centre` (voxels, a voxel's centre in the extent) is free, from its own tile.
  bool freeVoxel(const double* centre) const;
};

}  // namespace eodm
