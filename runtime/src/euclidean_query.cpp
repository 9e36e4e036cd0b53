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
  const fmt::NodeRecord& r = record(n);
  if (r.black()) return 0.0;
  // Where the lists carry their Euclidean part, the distance is their minimum, as the L1 one is
  // (§8): no bound, no walk.
  EuclideanCandidates c;
  if (euclideanCandidates(r, c)) {
    if (r.kind() == NodeKind::Brick && brickOf(r)->isBlack(brickVoxel(code))) return 0.0;
    prefetchBoxes(c.listed);
    prefetchBoxes(c.extra);
    double squared = kInf;
    box = nearestSquared(c.listed, v, squared);
    if (const int64_t nearer = nearestSquared(c.extra, v, squared); nearer >= 0) box = nearer;
    if (squared == 0.0) box = -1;  // in or on an obstacle, as the L1 distance says there
    if (box >= 0 || squared == 0.0) return std::sqrt(squared);
    // A damaged file's lists name no box: the walk below answers.
  }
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
  double v[D];
  if (!toVoxels(p, v)) return Status::Outside;
  return checkEuclideanAt(v, failClosed(r) * m.invVoxelSize);
}

template <int D>
Status QueryEngine<D>::checkEuclideanAt(const double* v, double rv) const {
  Pending q;
  for (int a = 0; a < D; ++a) q.v[a] = v[a];
  q.rInHalfVoxels = 2.0 * rv * std::sqrt(double{D}) * (1 + 1e-12);
  cellOf(q.v, q.cell);
  // The L1 steps with the radius sqrt(D) r: where they prove that ball free, d2 >= d1 / sqrt(D) > r.
  Status status;
  Node n;
  if (decideByTopLower(q, status)) return status;  // free
  if (decideAtTop(q, status, n)) return status;  // free, or inside a black top cell
  const fmt::NodeRecord& nr = record(n);
  if (nr.black()) return Status::Collision;
  const Bounds b = bounds(nr, n, q.v);
  if (q.rInHalfVoxels < b.lower || (nr.kind() == NodeKind::Bounded && q.rInHalfVoxels < b.upper))
    return Status::Free;
  EuclideanCandidates c;
  if (euclideanCandidates(nr, c)) {
    if (nr.kind() == NodeKind::Brick && brickOf(nr)->isBlack(brickVoxel(q.code))) return Status::Collision;
    prefetchBoxes(c.extra);
    return anyWithin(c.listed, q.v, rv) || anyWithin(c.extra, q.v, rv) ? Status::Collision : Status::Free;
  }
  if (0.5 * distanceInHalfVoxels(n, q.code, q.v) <= rv) return Status::Collision;  // d2 <= d1 <= r
  // A listed box within r is a witness; only a free answer needs the whole tree.
  double best = rv;
  if (nearestListed(nr, q.v, best) >= 0) return Status::Collision;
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
bool QueryEngine<D>::gradientFromLists(const double* v, Metric metric, double* g) const {
  uint32_t cell[D];
  const uint64_t code = voxelOf(v, cell);
  const fmt::NodeRecord& r = record(nodeOf(code, cell));
  if (r.black() || (r.kind() == NodeKind::Brick && (brickOf(r) == nullptr || brickOf(r)->isBlack(brickVoxel(code)))))
    return false;
  // The boxes that hold a nearest one in the metric: the node's list in L1 (§6), with its
  // Euclidean part in L2 (§8).
  EuclideanCandidates c;
  if (!candidatesIn(r, metric, c)) return false;
  // Compared by L1 distance, or by the squared L2 one (no square root per box).
  double best = kInf;
  int64_t box = -1;
  for (const ListView& l : {c.listed, c.extra})
    for (uint64_t i = 0; i < l.count; ++i) {
      if (l.boxes[i] >= t.boxCount) continue;
      const double d = metric == Metric::L1 ? boxDistanceInHalfVoxels(l.boxes[i], v) : boxSquaredDistance(l.boxes[i], v);
      if (d < best) best = d, box = l.boxes[i];
    }
  if (box < 0 || !(best > 0) || !std::isfinite(best)) return false;  // on a surface: the tie rule
  // The nearest point of a box is v clamped to it, in either metric (§8).
  const int32_t* lo = t.boxes + 2 * D * static_cast<uint64_t>(box);
  double dir[D], l1 = 0, squares = 0;
  for (int a = 0; a < D; ++a) {
    dir[a] = v[a] - std::min<double>(std::max<double>(v[a], lo[a]), lo[D + a]);
    l1 += std::fabs(dir[a]), squares += dir[a] * dir[a];
  }
  const double norm = metric == Metric::L1 ? l1 : std::sqrt(squares);
  if (!(norm > 0)) return false;
  for (int a = 0; a < D; ++a) g[a] = dir[a] / norm;
  return true;
}

template <int D>
bool QueryEngine<D>::gradientInside(const double* v, Metric metric, double* g) const {
  // Inside an obstacle (not on its surface) the signed distance rises toward the nearest free
  // point q at rate 1 (§10): the gradient is (q - v) / |q - v|, from the search signedDistance()
  // makes, without closest()'s search for the black node that holds v.
  if (distanceInHalfVoxels(v) != 0.0) return false;
  double nearest[D];
  const double free = freeDistanceInVoxels(v, metric, nearest);
  if (!(free > 0) || !std::isfinite(free)) return false;  // on a surface (the tie rule), or no free space
  double dir[D], l1 = 0, squares = 0;
  for (int a = 0; a < D; ++a) dir[a] = nearest[a] - v[a], l1 += std::fabs(dir[a]), squares += dir[a] * dir[a];
  const double norm = metric == Metric::L1 ? l1 : std::sqrt(squares);
  if (!(norm > 0)) return false;
  for (int a = 0; a < D; ++a) g[a] = dir[a] / norm;
  return true;
}

template <int D>
bool QueryEngine<D>::gradient(const double* p, Metric metric, double* g) const {
  for (int a = 0; a < D; ++a) g[a] = 0.0;
  // Outside obstacles, in a node whose lists name a nearest box, the gradient is the vector
  // from that box's nearest point: no closest() search for the black node that holds it.
  double v[D];
  if (toVoxels(p, v) && (gradientFromLists(v, metric, g) || gradientInside(v, metric, g))) return true;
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
// Called by the atlas (atlas_queries.hpp) on a tile's engine.
template Status QueryEngine<2>::checkEuclidean(const double*, double) const;
template Status QueryEngine<3>::checkEuclidean(const double*, double) const;

double Map::distance(const double* p, Metric metric) const {
  return s_.dimension == 2 ? QueryEngine<2>(*this).distance(p, metric) : QueryEngine<3>(*this).distance(p, metric);
}

double Map::distanceLowerBound(const double* p, Metric metric) const {
  return s_.dimension == 2 ? QueryEngine<2>(*this).distanceLowerBound(p, metric)
                           : QueryEngine<3>(*this).distanceLowerBound(p, metric);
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
