// The signed distance (docs/math.md §10): outside obstacles the distance, inside minus the
// distance to the nearest free point, found by a search of the implicit octree for the white
// points of the extent. The file stores nothing for it: the nodes already say which space is
// white, and the search reads them as closest()'s fallback reads the black ones.
#include "query_engine.hpp"
#include "surface_direction.hpp"

namespace eodm {

namespace {

// Minus a distance to free space, and +0 on a surface (where -0 would print as "-0").
double negated(double distance) { return distance > 0 ? -distance : 0.0; }

}  // namespace

template <int D>
void QueryEngine<D>::offerFree(const double* v, const uint32_t* base, double size, FreeSearch& s) const {
  double lo[D], hi[D], at[D];
  if (!cubeInExtent(base, size, lo, hi)) return;
  const double d = nearestInBox(v, lo, hi, s.metric, at);
  if (d < s.best) {
    s.best = d;
    for (int a = 0; a < D; ++a) s.point[a] = at[a];
  }
}

template <int D>
void QueryEngine<D>::searchFreeInBrick(const double* v, const fmt::Brick& brick, uint64_t code, int height,
                                       FreeSearch& s) const {
  const uint32_t span = 1u << (D * height);
  const uint32_t first = brickVoxel(code) & ~(span - 1);
  uint64_t bits = ~brick.black & ((span == 64 ? ~uint64_t{0} : (uint64_t{1} << span) - 1) << first);
  while (bits) {
    const uint32_t voxel = static_cast<uint32_t>(__builtin_ctzll(bits));
    bits &= bits - 1;
    uint32_t base[D];
    morton::decode<D>((code & ~uint64_t{63}) | voxel, base);
    offerFree(v, base, 1.0, s);
  }
}

template <int D>
void QueryEngine<D>::searchFreeInList(const double* v, ListView l, uint64_t code, int height, FreeSearch& s) const {
  uint32_t base[D];
  morton::decode<D>(code, base);
  const int64_t size = int64_t{1} << height;
  double lo[D], hi[D], at[D];
  if (!cubeInExtent(base, static_cast<double>(size), lo, hi) || nearestInBox(v, lo, hi, s.metric, at) >= s.best) return;
  int64_t corner[D];
  for (int a = 0; a < D; ++a) corner[a] = base[a];
  const uint64_t covered = coveredVolume(l, corner, size);
  if (covered >= uint64_t{1} << (D * height)) return;  // all black (a unit voxel is never partly covered)
  if (covered == 0 || height == 0) return offerFree(v, base, static_cast<double>(size), s);
  if (s.splits == 0) return;
  --s.splits;
  const uint64_t childSpan = uint64_t{1} << (D * (height - 1));
  for (int c = 0; c < (1 << D); ++c) searchFreeInList(v, l, code + uint64_t(c) * childSpan, height - 1, s);
}

template <int D>
void QueryEngine<D>::searchFree(const double* v, uint64_t code, int height, FreeSearch& s) const {
  uint32_t base[D];
  morton::decode<D>(code, base);
  const double size = static_cast<double>(uint64_t{1} << height);
  double lo[D], hi[D], at[D];
  if (!cubeInExtent(base, size, lo, hi) || nearestInBox(v, lo, hi, s.metric, at) >= s.best) return;
  // The top grid holds the extent: a cube reaching past the grid is larger than a top cell and
  // is split.
  bool inGrid = true;
  for (int a = 0; a < D; ++a) inGrid &= base[a] >= m.gridLo[a] && base[a] + size <= m.gridHi[a];
  if (inGrid) {
    const Node n = nodeOf(code, base);
    if (uint64_t{n.size} >= (uint64_t{1} << height) || height == 0) {  // the cube lies in one node
      const fmt::NodeRecord& r = record(n);
      switch (r.kind()) {
        case NodeKind::Black: return;
        case NodeKind::Brick:
          if (const fmt::Brick* brick = brickOf(r)) searchFreeInBrick(v, *brick, code, std::min(height, kBrickLevels), s);
          return;
        case NodeKind::List: return searchFreeInList(v, listAt(r.item()), code, height, s);
        case NodeKind::Box: {
          const uint32_t one = r.item();
          return searchFreeInList(v, {&one, 1}, code, height, s);
        }
        default: return offerFree(v, n.base, n.size, s);  // a white leaf, all of it
      }
    }
  }
  if (s.splits == 0) return;
  --s.splits;
  const uint64_t childSpan = uint64_t{1} << (D * (height - 1));
  double distanceOf[kChildren];
  int order[kChildren];
  const uint32_t half = uint32_t{1} << (height - 1);
  childrenNearestFirst(
      base, half,
      [&](const uint32_t* child) { return cubeInExtent(child, half, lo, hi) ? nearestInBox(v, lo, hi, s.metric, at) : kInf; },
      distanceOf, order);
  for (int k = 0; k < kChildren && distanceOf[order[k]] < s.best; ++k)
    searchFree(v, code + uint64_t(order[k]) * childSpan, height - 1, s);
}

template <int D>
uint64_t QueryEngine<D>::cubeCode(const uint32_t* cell, int height) {
  uint32_t base[D];
  const uint32_t mask = ~((uint32_t{1} << height) - 1);
  for (int a = 0; a < D; ++a) base[a] = height >= 32 ? 0 : cell[a] & mask;
  return morton::encode<D>(base);
}

template <int D>
double QueryEngine<D>::freeDistanceInVoxels(const double* v, Metric metric, double* nearest, double bound) const {
  FreeSearch s;
  s.metric = metric;
  s.best = bound;  // only free points nearer than this are looked for
  for (int a = 0; a < D; ++a) s.point[a] = v[a];
  // Each split divides a cube holding more than one node (fewer than the nodes), or a part of
  // a mixed cell that its boxes cover partly (at most a few per listed box and level): far
  // fewer than this in a well-formed file, and linear in the file's size in any.
  s.splits = 4 * t.nodeCount + 8 * t.listCount + 64;
  // Near v first: the cube four times the node holding v usually holds free space, and what it
  // finds bounds the answer by `best`. Every nearer free point then lies in the box v +- best,
  // which the at most 2^D aligned cubes of the next edge at least 2 best cover: searching them
  // is exact. Only when the first cube is all obstacle does the search start at the root. (v
  // off the extent, as an atlas asks a neighbouring tile: the first cube is the one of the
  // extent's voxel nearest to v.)
  double w[D];
  for (int a = 0; a < D; ++a) w[a] = std::min(std::max(v[a], double(m.extentLo[a])), double(m.extentHi[a]));
  uint32_t cell[D];
  const uint64_t code = voxelOf(w, cell);
  const int local = std::min<int>(m.levels, __builtin_ctz(nodeOf(code, cell).size) + 2);
  searchFree(v, cubeCode(cell, local), local, s);
  if (std::isfinite(s.best)) {
    int height = 0;
    while (height < m.levels && double(uint64_t{1} << height) < 2 * s.best) ++height;
    const double worldEdge = static_cast<double>(uint64_t{1} << m.levels);
    const double reach = s.best;
    for (int c = 0; c < kChildren; ++c) {
      uint32_t corner[D];
      bool distinct = true;  // the corner's cube differs from those of the corners before it
      for (int a = 0; a < D; ++a) {
        const double at = std::min(std::max((c >> a) & 1 ? v[a] + reach : v[a] - reach, 0.0), worldEdge - 1);
        corner[a] = static_cast<uint32_t>(at);
        const uint32_t low = static_cast<uint32_t>(std::min(std::max(v[a] - reach, 0.0), worldEdge - 1));
        if (((c >> a) & 1) && (corner[a] >> height) == (low >> height)) distinct = false;
      }
      if (distinct) searchFree(v, cubeCode(corner, height), height, s);
    }
  } else {
    searchFree(v, 0, m.levels, s);
  }
  const bool found = s.best < bound;
  for (int a = 0; a < D; ++a) nearest[a] = found ? s.point[a] : v[a];
  return found ? s.best : kInf;
}

template <int D>
double QueryEngine<D>::signedDistance(const double* p, Metric metric) const {
  const double d = distance(p, metric);
  if (!(d == 0.0)) return d;  // outside obstacles, or NaN outside the map
  double v[D], nearest[D];
  toVoxels(p, v);
  return negated(freeDistanceInVoxels(v, metric, nearest) * m.voxelSize);
}

template <int D>
void QueryEngine<D>::signedDistanceBatch(const double* points, size_t n, double* out, Metric metric) const {
  if (metric == Metric::L1) distanceBatch(points, n, out);
  for (size_t i = 0; i < n; ++i) {
    if (metric != Metric::L1) out[i] = distance(points + i * D, metric);
    if (out[i] == 0.0) {
      double v[D], nearest[D];
      toVoxels(points + i * D, v);
      out[i] = negated(freeDistanceInVoxels(v, metric, nearest) * m.voxelSize);
    }
  }
}

template <int D>
bool QueryEngine<D>::surfaceDirection(const double* v, double* dir) const {
  return detail::surfaceDirection<D>(v, m.extentLo, m.extentHi, [&](const double* centre) { return distanceInHalfVoxels(centre) != 0.0; }, dir);
}

template <int D>
void QueryEngine<D>::completeInside(const double* v, Metric metric, Hit& hit) const {
  double nearest[D];
  const double free = freeDistanceInVoxels(v, metric, nearest);
  hit.signedDistance = negated(free * m.voxelSize);
  if (!std::isfinite(free)) return;
  for (int a = 0; a < D; ++a) hit.point[a] = m.origin[a] + nearest[a] * m.voxelSize;
}

// Used by closest_query.cpp and euclidean_query.cpp.
template void QueryEngine<2>::completeInside(const double*, Metric, Hit&) const;
template void QueryEngine<3>::completeInside(const double*, Metric, Hit&) const;
template bool QueryEngine<2>::surfaceDirection(const double*, double*) const;
template bool QueryEngine<3>::surfaceDirection(const double*, double*) const;
// Used by atlas_signed.cpp too.
template double QueryEngine<2>::freeDistanceInVoxels(const double*, Metric, double*, double) const;
template double QueryEngine<3>::freeDistanceInVoxels(const double*, Metric, double*, double) const;

double Map::signedDistance(const double* p, Metric metric) const {
  return s_.dimension == 2 ? QueryEngine<2>(*this).signedDistance(p, metric)
                           : QueryEngine<3>(*this).signedDistance(p, metric);
}

void Map::signedDistance(const double* points, size_t n, double* out, Metric metric) const {
  if (s_.dimension == 2) QueryEngine<2>(*this).signedDistanceBatch(points, n, out, metric);
  else QueryEngine<3>(*this).signedDistanceBatch(points, n, out, metric);
}

}  // namespace eodm
