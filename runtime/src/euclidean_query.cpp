// The Euclidean calls (docs/math.md §8) from the same file as L1's: the L1 distance bounds the
// Euclidean one, and the box tree settles what the bounds leave; closest() and gradient() in
// either metric.
#include "query_engine.hpp"

namespace eodm {

template <int D>
double QueryEngine<D>::euclideanInVoxels(const double* v, int64_t& box) const {
  box = -1;
  uint32_t cell[D];
  const uint64_t code = voxelOf(v, cell);
  const Node n = nodeOf(code, cell);
  const double d1 = 0.5 * distanceInHalfVoxels(n, code, v);
  if (d1 == 0.0 || !std::isfinite(d1)) return d1;
  // Widened by a rounding error: a box exactly at d1 (a nearest point straight along an axis)
  // must be found although its square root may round up. The node's own candidates usually
  // hold the nearest box in L2 too: starting from the best of them, the walk only has to
  // confirm it.
  double best = d1 * (1 + 1e-12);
  box = nearestListed(record(n), v, best);
  const int64_t nearer = searchBoxTree(v, best, Metric::Euclidean, false);
  if (nearer >= 0) box = nearer;
  return box >= 0 ? std::min(best, d1) : d1;
}

template <int D>
int64_t QueryEngine<D>::nearestListed(const fmt::NodeRecord& r, const double* v, double& best) const {
  ListView view;
  uint32_t one = 0;
  switch (r.kind()) {
    case NodeKind::List: view = listAt(r.item()); break;
    case NodeKind::Brick:
      if (const fmt::Brick* brick = brickOf(r)) view = listAt(brick->list);
      break;
    case NodeKind::Box:
      one = r.item();
      view = {&one, 1};
      break;
    default: break;
  }
  int64_t found = -1;
  for (uint64_t i = 0; i < view.count; ++i) {
    const uint64_t b = view.boxes[i];
    if (b >= t.boxCount) continue;
    const int32_t* lo = t.boxes + 2 * D * b;
    const double d = boxDistance(lo, lo + D, v, Metric::Euclidean);
    if (d <= best) best = d, found = static_cast<int64_t>(b);
  }
  return found;
}

template <int D>
Status QueryEngine<D>::checkEuclidean(const double* p, double r) const {
  Pending q;
  if (!locate(p, r * std::sqrt(double{D}) * (1 + 1e-12), q)) return Status::Outside;
  if (decide(q) == Status::Free) return Status::Free;  // d1 > sqrt(D) r, so d2 >= d1 / sqrt(D) > r
  const double rv = failClosed(r) * m.invVoxelSize;
  const Node n = nodeOf(q.code, q.cell);  // not free: decide() got past the TopLower byte and set q.code
  if (0.5 * distanceInHalfVoxels(n, q.code, q.v) <= rv) return Status::Collision;  // d2 <= d1 <= r
  // A listed box within r is a witness; only a free answer needs the whole tree.
  double best = rv;
  if (nearestListed(record(n), q.v, best) >= 0) return Status::Collision;
  return searchBoxTree(q.v, best, Metric::Euclidean, true) >= 0 ? Status::Collision : Status::Free;
}

template <int D>
Hit QueryEngine<D>::closest(const double* p, Metric metric) const {
  if (metric == Metric::L1) return closest(p);
  Hit hit;
  double v[D];
  if (!toVoxels(p, v)) {
    hit.distance = hit.signedDistance = std::numeric_limits<double>::quiet_NaN();
    return hit;
  }
  int64_t box;
  const double dist = euclideanInVoxels(v, box);
  hit.distance = hit.signedDistance = dist * m.voxelSize;
  hit.status = dist == 0.0 ? Status::Collision : Status::Free;
  if (box < 0 && dist == 0.0) {  // inside an obstacle: the black node holding p, in either metric
    const Hit inside = closest(p);
    hit.morton = inside.morton;
    hit.depth = inside.depth;
    for (int a = 0; a < 3; ++a) hit.point[a] = inside.point[a];
    completeInside(v, Metric::Euclidean, hit);
    return hit;
  }
  if (box < 0) return hit;
  const BlackNode found = blackNodeInBox(static_cast<uint64_t>(box), v);
  if (found.height >= 0) {
    hit.morton = found.code;
    hit.depth = m.levels - found.height;
    nearestPointOf(found.code, found.height, v, hit.point);
  }
  return hit;
}

template <int D>
bool QueryEngine<D>::gradient(const double* p, Metric metric, double* g) const {
  for (int a = 0; a < D; ++a) g[a] = 0.0;
  const Hit h = closest(p, metric);
  if (!h.found() || !std::isfinite(h.signedDistance)) return false;
  // The signed distance grows away from the nearest obstacle point outside, toward the nearest
  // free point inside, and on a surface out through the free voxels there (docs/math.md §10).
  const double sign = h.signedDistance > 0 ? 1.0 : -1.0;
  auto normOf = [&](const double* u) {
    double l1 = 0, squares = 0;
    for (int a = 0; a < D; ++a) l1 += std::fabs(u[a]), squares += u[a] * u[a];
    return metric == Metric::L1 ? l1 : std::sqrt(squares);
  };
  double dir[D];
  for (int a = 0; a < D; ++a) dir[a] = sign * (p[a] - h.point[a]);
  if (h.signedDistance == 0.0 || !(normOf(dir) > 0)) {
    double v[D];
    toVoxels(p, v);
    if (!surfaceDirection(v, dir)) return false;
  }
  const double norm = normOf(dir);
  if (!(norm > 0)) return false;
  for (int a = 0; a < D; ++a) g[a] = dir[a] / norm;
  return true;
}
// Used by signed_query.cpp (through distance(p, metric)).
template double QueryEngine<2>::euclideanInVoxels(const double*, int64_t&) const;
template double QueryEngine<3>::euclideanInVoxels(const double*, int64_t&) const;

double Map::distance(const double* p, Metric metric) const {
  return s_.dimension == 2 ? QueryEngine<2>(*this).distance(p, metric) : QueryEngine<3>(*this).distance(p, metric);
}

Status Map::check(const double* p, double r, Metric metric) const {
  if (metric == Metric::L1) return check(p, r);
  return s_.dimension == 2 ? QueryEngine<2>(*this).checkEuclidean(p, r) : QueryEngine<3>(*this).checkEuclidean(p, r);
}

bool Map::collides(const double* p, double r, Metric metric) const { return check(p, r, metric) != Status::Free; }

Hit Map::closest(const double* p, Metric metric) const {
  return s_.dimension == 2 ? QueryEngine<2>(*this).closest(p, metric) : QueryEngine<3>(*this).closest(p, metric);
}

bool Map::gradient(const double* p, Metric metric, double* g) const {
  return s_.dimension == 2 ? QueryEngine<2>(*this).gradient(p, metric, g) : QueryEngine<3>(*this).gradient(p, metric, g);
}

// The Euclidean batches answer one point at a time: their band queries walk the box tree, whose
// reads do not follow the four steps the L1 batches overlap.
void Map::check(const double* points, const double* radii, size_t n, Status* out, Metric metric) const {
  if (metric == Metric::L1) return check(points, radii, n, out);
  for (size_t i = 0; i < n; ++i) out[i] = check(points + i * s_.dimension, radii[i], metric);
}

void Map::collides(const double* points, const double* radii, size_t n, bool* out, Metric metric) const {
  if (metric == Metric::L1) return collides(points, radii, n, out);
  for (size_t i = 0; i < n; ++i) out[i] = check(points + i * s_.dimension, radii[i], metric) != Status::Free;
}

void Map::distance(const double* points, size_t n, double* out, Metric metric) const {
  for (size_t i = 0; i < n; ++i) out[i] = distance(points + i * s_.dimension, metric);
}

}  // namespace eodm
