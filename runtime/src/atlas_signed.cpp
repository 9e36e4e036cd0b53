// The atlas's signed distance and gradient (docs/atlas.md, "Signed distance"): outside
// obstacles the distance; inside one minus the distance to the nearest free point, which the
// tile holding p finds in its own extent and which, where its ball leaves that extent through a
// face inside the atlas's, the neighbouring tiles' parts of the extent are searched for.
#include "atlas_queries.hpp"
#include "query_engine.hpp"
#include "surface_direction.hpp"

namespace eodm {

namespace {

// Minus a distance to free space, and +0 on a surface (as Map::signedDistance has it).
double negated(double distance) { return distance > 0 ? -distance : 0.0; }

// A tile's free distance from v (voxels, anywhere in the world), below `bound`, else +inf.
double tileFreeDistance(const Map& tile, const double* v, Metric metric, double bound, double* nearest) {
  return tile.dimension() == 2 ? QueryEngine<2>(tile).freeDistanceInVoxels(v, metric, nearest, bound)
                               : QueryEngine<3>(tile).freeDistanceInVoxels(v, metric, nearest, bound);
}

}  // namespace

double AtlasQueries::freeCompleteWithin(const Located& q) const {
  uint32_t lo[3], hi[3];
  m.tileExtent(q.tile, lo, hi);
  double least = kInfinity;
  for (int a = 0; a < m.d; ++a) {
    if (lo[a] > m.extentLo[a]) least = std::min(least, q.v[a] - lo[a]);
    if (hi[a] < m.extentHi[a]) least = std::min(least, hi[a] - q.v[a]);
  }
  return least;
}

double AtlasQueries::freeDistance(const Located& q, Metric metric, double* nearest) const {
  // The tile's map holds the source's voxels over its extent, and nothing beyond it is free to
  // it: its free space is the atlas's inside that extent, so its answer f is never below the
  // atlas's, and it is the atlas's when every point nearer than f lies in that extent or beyond
  // the atlas's (freeDecidedByTile). Otherwise the nearest free point lies in some tile's part
  // of the extent, which that tile's map holds: the least answer over the parts within f is
  // the distance.
  double best = tileFreeDistance(*m.use(q.tile), q.v, metric, kInfinity, nearest);
  if (freeDecidedByTile(q, best)) return best;
  double bound = best * m.voxelSize;
  forFreeNeighbours(q, metric, &bound, [&](size_t i) {
    double at[3];
    const double f = tileFreeDistance(*m.use(i), q.v, metric, best, at);
    if (f < best) {
      best = f, bound = f * m.voxelSize;
      for (int a = 0; a < m.d; ++a) nearest[a] = at[a];
    }
    return false;
  });
  return best;
}

void AtlasQueries::completeInside(const Located& q, Metric metric, Hit& hit) const {
  double nearest[3];
  const double free = freeDistance(q, metric, nearest);
  hit.signedDistance = negated(free * m.voxelSize);
  if (!std::isfinite(free)) return;
  for (int a = 0; a < m.d; ++a) hit.point[a] = m.origin[a] + nearest[a] * m.voxelSize;
}

double AtlasQueries::signedDistance(const double* p, Metric metric) const {
  const double d = distance(p, metric);
  if (!(d == 0.0)) return d;  // outside obstacles, or NaN outside the map
  Located q;
  locate(p, q);
  double nearest[3];
  return negated(freeDistance(q, metric, nearest) * m.voxelSize);
}

bool AtlasQueries::freeVoxel(const double* centre) const {
  uint32_t cell[3] = {0, 0, 0};
  for (int a = 0; a < m.d; ++a) cell[a] = (static_cast<uint32_t>(centre[a]) >> m.tileLevels) - m.tileLo[a];
  // The voxel lies in its tile's own cube, which the tile's map holds as the source does.
  const TileUse u = m.use(m.tileIndex(cell));
  return m.d == 2 ? QueryEngine<2>(*u).distanceInHalfVoxels(centre) != 0.0
                  : QueryEngine<3>(*u).distanceInHalfVoxels(centre) != 0.0;
}

bool AtlasQueries::gradient(const double* p, Metric metric, double* g) const {
  for (int a = 0; a < m.d; ++a) g[a] = 0.0;
  Located q;
  if (!locate(p, q)) return false;
  // Outside obstacles, where the tile decides the distance, its nearest obstacles are the
  // atlas's: its own gradient (Map::gradient's, from its lists) is the answer. Where it does
  // not, closest() walks the neighbours once for the distance and a nearest obstacle point.
  double own;
  {
    const TileUse u = m.use(q.tile);
    own = u->distance(p, metric);
    if (own > 0 && decidedByTile(q, own)) return u->gradient(p, metric, g);
  }
  double dir[3] = {0, 0, 0};
  auto normOf = [&](const double* u) {
    double l1 = 0, squares = 0;
    for (int a = 0; a < m.d; ++a) l1 += std::fabs(u[a]), squares += u[a] * u[a];
    return metric == Metric::L1 ? l1 : std::sqrt(squares);
  };
  bool surface = false, inside = own == 0.0;
  if (!inside) {
    // Map::gradient's rule on closest()'s answer: away from the nearest obstacle point.
    const Hit h = closest(p, metric);
    if (!h.found() || !std::isfinite(h.distance)) return false;
    inside = h.distance == 0.0;  // on a neighbour's obstacle
    for (int a = 0; a < m.d; ++a) dir[a] = p[a] - h.point[a];
    surface = !(normOf(dir) > 0);
  }
  if (inside) {
    // Inside an obstacle (not on its surface) toward the nearest free point, in voxels as
    // Map::gradient has it (a point a rounding error inside keeps its tiny direction).
    double nearest[3];
    const double free = freeDistance(q, metric, nearest);
    if (!std::isfinite(free)) return false;  // no free point
    for (int a = 0; a < m.d; ++a) dir[a] = nearest[a] - q.v[a];
    surface = !(free > 0) || !(normOf(dir) > 0);
  }
  // On a surface the free voxels' rule (docs/math.md §10), each voxel asked of its own tile.
  if (surface) {
    auto isFree = [&](const double* centre) { return freeVoxel(centre); };
    const bool found = m.d == 2 ? detail::surfaceDirection<2>(q.v, m.extentLo, m.extentHi, isFree, dir)
                                : detail::surfaceDirection<3>(q.v, m.extentLo, m.extentHi, isFree, dir);
    if (!found) return false;
  }
  const double norm = normOf(dir);
  if (!(norm > 0)) return false;
  for (int a = 0; a < m.d; ++a) g[a] = dir[a] / norm;
  return true;
}

double Atlas::signedDistance(const double* p, Metric metric) const { return AtlasQueries{*impl_}.signedDistance(p, metric); }

void Atlas::signedDistance(const double* points, size_t n, double* out, Metric metric) const {
  for (size_t i = 0; i < n; ++i) out[i] = signedDistance(points + i * impl_->d, metric);
}

bool Atlas::gradient(const double* p, Metric metric, double* g) const { return AtlasQueries{*impl_}.gradient(p, metric, g); }

}  // namespace eodm
