// Motion checks (docs/math.md §11): a sphere of radius r swept along a segment. A piece whose
// bounding ball one collision check proves free is free; other pieces are halved, down to
// pieces of at most 2 voxels, which are solved exactly against every box within reach, found in
// the box tree. The work is bounded by the segment's length inside the extent. The walk itself
// is swept_sphere.hpp's, which eodm::Atlas shares; this file solves against one map's boxes.
#include "query_engine.hpp"
#include "swept_sphere.hpp"

namespace eodm {

namespace {

// The smallest root in [from, to] of c2 t^2 + c1 t + c0 = 0, or +inf.
double smallestRootIn(double c2, double c1, double c0, double from, double to) {
  double roots[2];
  int count = 0;
  if (c2 == 0.0) {
    if (c1 != 0.0) roots[count++] = -c0 / c1;
  } else {
    const double disc = c1 * c1 - 4 * c2 * c0;
    if (disc < 0) return kInf;
    // The stable pair of roots: q / c2 and c0 / q.
    const double q = -0.5 * (c1 + std::copysign(std::sqrt(disc), c1));
    roots[count++] = q / c2;
    if (q != 0.0) roots[count++] = c0 / q;
  }
  double best = kInf;
  for (int i = 0; i < count; ++i)
    if (roots[i] >= from && roots[i] <= to) best = std::min(best, roots[i]);
  return best;
}

}  // namespace

template <int D>
double QueryEngine<D>::firstContactWithBox(const double* lo, const double* hi, const Segment& s, double from,
                                           double to) {
  // The distance to a box along a line is convex and, between the (at most 2D) parameters where
  // the line crosses a face plane of the box, each axis' gap is affine in t: L1's distance is
  // linear there, L2's square quadratic. The first piece where it reaches r holds the contact.
  double cuts[2 * D + 2];
  int n = 0;
  cuts[n++] = from;
  for (int a = 0; a < D; ++a) {
    if (s.dir[a] == 0.0) continue;
    for (const double plane : {lo[a], hi[a]}) {
      const double t = (plane - s.a[a]) / s.dir[a];
      if (!(t > from && t < to)) continue;
      int j = n++;  // insertion: at most 2D cuts
      while (j > 1 && cuts[j - 1] > t) cuts[j] = cuts[j - 1], --j;
      cuts[j] = t;
    }
  }
  cuts[n++] = to;
  const bool l1 = s.metric == Metric::L1;
  for (int k = 0; k + 1 < n; ++k) {
    const double start = cuts[k], end = cuts[k + 1];
    const double mid = 0.5 * (start + end);
    // On this piece the gap on axis a is alpha + beta t (or 0).
    double value = 0, c0 = 0, c1 = 0, c2 = 0, linear = 0;
    int active = 0;  // axes with a gap on this piece
    for (int a = 0; a < D; ++a) {
      // Classified at the piece's middle, so that the value at its start follows the same
      // affine form (at a cut itself, a + t dir is a rounding error off the face plane).
      const double pm = s.a[a] + mid * s.dir[a];
      double alpha = 0, beta = 0;
      if (pm < lo[a]) alpha = lo[a] - s.a[a], beta = -s.dir[a];
      else if (pm > hi[a]) alpha = s.a[a] - hi[a], beta = s.dir[a];
      const double gap = std::max(0.0, alpha + beta * start);
      value += l1 ? gap : gap * gap;
      c0 += alpha * alpha, c1 += 2 * alpha * beta, c2 += beta * beta;
      linear += beta;
      active += pm < lo[a] || pm > hi[a];
    }
    if ((l1 ? value : std::sqrt(value)) <= s.r + s.slack) return start;
    if (l1 || active == 1) {
      // value + linear (t - start) = r, where it falls: L1's distance is linear on the piece, and
      // so is L2's with one gap (solved so, not squared: a squared root there would be a double
      // one, found only to the square root of the rounding error).
      // Decided by the value at the piece's end, so that a root rounded past it is not lost.
      const double f = l1 ? value : std::sqrt(value);
      if (linear < 0 && f + linear * (end - start) <= s.r + s.slack)
        return std::min(std::max(start + (s.r - f) / linear, start), end);
    } else if (s.r > 0) {  // with no radius, a contact of several gaps at once is at a cut
      // The square is convex: its least value on the piece is at the vertex, clamped. Where that
      // is within r (up to rounding, so that a grazing contact is never missed), the first
      // crossing lies before it; a discriminant rounded below zero means the vertex itself.
      const double vertex = c2 > 0 ? std::min(std::max(-c1 / (2 * c2), start), end) : (c1 > 0 ? start : end);
      double least = 0;
      for (int a = 0; a < D; ++a) {
        const double at = s.a[a] + vertex * s.dir[a];
        const double gap = std::max({0.0, lo[a] - at, at - hi[a]});
        least += gap * gap;
      }
      if (std::sqrt(least) > s.r + s.slack) continue;
      const double t = smallestRootIn(c2, c1, c0 - s.r * s.r, start, vertex);
      return std::isfinite(t) ? t : vertex;
    }
  }
  // The piece's end, which no piece starts: several gaps may vanish there at once.
  double value = 0;
  for (int a = 0; a < D; ++a) {
    const double at = s.a[a] + to * s.dir[a];
    const double gap = std::max({0.0, lo[a] - at, at - hi[a]});
    value += l1 ? gap : gap * gap;
  }
  if ((l1 ? value : std::sqrt(value)) <= s.r + s.slack) return to;
  return kInf;
}

template <int D>
double QueryEngine<D>::reachOfBox(const int32_t* b, const Segment& s, double from, double to) {
  double enter = from, leave = to;
  for (int a = 0; a < D; ++a) {
    const double lo = b[a] - s.r - s.slack, hi = b[D + a] + s.r + s.slack;
    if (s.dir[a] == 0.0) {
      if (!(s.a[a] >= lo && s.a[a] <= hi)) return kInf;
      continue;
    }
    double t0 = (lo - s.a[a]) / s.dir[a], t1 = (hi - s.a[a]) / s.dir[a];
    if (t0 > t1) std::swap(t0, t1);
    enter = std::max(enter, t0), leave = std::min(leave, t1);
  }
  // Widened by a rounding error of the divisions: never a reach wrongly refused.
  return enter <= leave + 1e-12 ? enter : kInf;
}

template <int D>
double QueryEngine<D>::firstContactInNode(const Node& n, uint64_t code, const Segment& s, double from,
                                          double to) const {
  const fmt::NodeRecord& r = record(n);
  // An obstacle voxel entered at `from`: the sphere touches there (the pieces before it are free).
  if (r.black()) return from;
  if (r.kind() == NodeKind::Brick && (brickOf(r) == nullptr || brickOf(r)->isBlack(brickVoxel(code)))) return from;
  // The boxes that hold, at every point of the node where the first contact can be (off the
  // obstacles, when r > 0), a nearest one: there the distance along the span is their minimum,
  // and so is the first contact (§11).
  EuclideanCandidates c;
  if (candidatesIn(r, s.metric, c)) {
    double best = kInf;
    for (const ListView& l : {c.listed, c.extra})
      for (uint64_t i = 0; i < l.count; ++i) {
        if (l.boxes[i] >= t.boxCount) continue;
        const int32_t* b = t.boxes + 2 * D * uint64_t{l.boxes[i]};
        const double end = std::min(to, best);
        if (!(reachOfBox(b, s, from, end) <= end)) continue;
        double lo[D], hi[D];
        for (int a = 0; a < D; ++a) lo[a] = b[a], hi[a] = b[D + a];
        best = std::min(best, firstContactWithBox(lo, hi, s, from, end));
      }
    return best;
  }
  // A face or bounded leaf: its lower bound (L1, over its white points) may prove the span free.
  if (r.lower == fmt::kUnbounded) return kInf;
  const double lower = 0.5 * static_cast<double>(uint32_t{r.lower} << m.boundShift);
  const double reach = s.metric == Metric::L1 ? lower : lower / std::sqrt(double{D});
  if (reach > s.r + s.slack) return kInf;
  return firstContactInTree(s, from, to);
}

template <int D>
double QueryEngine<D>::firstContactThroughNodes(const Segment& s, double from, double to) const {
  // The voxels a span of length L crosses are at most D (L + 1) per axis and so are the nodes;
  // past that (a damaged file, rounding at a corner) the tree answers the rest.
  double l1 = 0;
  for (int a = 0; a < D; ++a) l1 += std::fabs(s.dir[a]);
  const int maxNodes = static_cast<int>(std::min(4096.0, 2 * D * (l1 * (to - from) + 2)));
  double at = from;
  for (int visited = 0;; ++visited) {
    if (visited > maxNodes) return firstContactInTree(s, at, to);
    // The voxel the segment enters at `at`: on an axis where it lies on a voxel boundary and
    // moves down, the one below.
    uint32_t cell[D];
    for (int a = 0; a < D; ++a) {
      const double x = s.a[a] + at * s.dir[a];
      double v = std::floor(x);
      if (s.dir[a] < 0 && v == x) v -= 1;
      v = std::min(std::max(v, double(m.extentLo[a])), double(m.extentHi[a]) - 1);
      cell[a] = static_cast<uint32_t>(v);
    }
    const uint64_t code = morton::encode<D>(cell);
    const Node n = nodeOf(code, cell);
    double leave = to;  // where the segment leaves the node's cube
    for (int a = 0; a < D; ++a) {
      if (s.dir[a] > 0) leave = std::min(leave, (double(n.base[a]) + n.size - s.a[a]) / s.dir[a]);
      if (s.dir[a] < 0) leave = std::min(leave, (double(n.base[a]) - s.a[a]) / s.dir[a]);
    }
    if (!(leave > at)) return firstContactInTree(s, at, to);  // no progress by rounding
    const double contact = firstContactInNode(n, code, s, at, leave);
    if (contact <= leave) return contact;
    if (leave >= to) return kInf;
    at = leave;
  }
}

template <int D>
double QueryEngine<D>::firstContactInTree(const Segment& s, double from, double to) const {
  if (t.boxCount == 0 || t.boxTree == nullptr) return kInf;
  struct Pending {
    BoxTreeNode node;
    double contact;  // a lower bound of the first contact with the node's boxes
  };
  // A node's bounds are tested by the slab test against them grown by r on every side (the
  // sphere of either metric lies in that cube): a few divisions, and a lower bound of the first
  // contact. Only a box itself gets the exact solve.
  auto reachOf = [&](const int32_t* b) { return reachOfBox(b, s, from, to); };
  auto contactOf = [&](const int32_t* b) {
    if (!(reachOf(b) <= to)) return kInf;
    double lo[D], hi[D];
    for (int a = 0; a < D; ++a) lo[a] = b[a], hi[a] = b[D + a];
    return firstContactWithBox(lo, hi, s, from, to);
  };
  Pending stack[2 * 64];
  int top = 0;
  double best = kInf;
  stack[top++] = {{0, 0, t.boxCount, 0}, reachOf(t.boxTree)};
  while (top > 0) {
    const Pending p = stack[--top];
    const BoxTreeNode& n = p.node;
    if (!(p.contact < best)) continue;
    if (n.count <= fmt::kBoxTreeLeafBoxes) {
      for (uint64_t i = n.first; i < n.first + n.count; ++i) best = std::min(best, contactOf(t.boxes + 2 * D * i));
      continue;
    }
    BoxTreeNode l, r;
    if (top + 2 > static_cast<int>(sizeof stack / sizeof stack[0]) || !boxTreeChildren(n, l, r)) break;
    const Pending left{l, reachOf(boundsOf(l))}, right{r, reachOf(boundsOf(r))};
    // The child met first is popped first.
    if (left.contact <= right.contact) stack[top++] = right, stack[top++] = left;
    else stack[top++] = left, stack[top++] = right;
  }
  return best;
}

namespace {

// What the walk of swept_sphere.hpp asks of one map, in voxels.
template <int D>
struct MapSweep {
  const QueryEngine<D>& e;

  // An L1 check of radius R at v: Free proves dist_L1(v) > R, Collision dist_L1(v) <= R.
  Status checkL1(const double* v, double R) const {
    typename QueryEngine<D>::Pending q;
    for (int a = 0; a < D; ++a) q.v[a] = std::min(std::max(v[a], double(e.m.extentLo[a])), double(e.m.extentHi[a]));
    e.cellOf(q.v, q.cell);
    q.rInHalfVoxels = 2.0 * R;
    return e.decide(q);
  }
  // The round sphere's check (§8: the lists answer it about as fast as L1's check).
  Status checkL2(const double* v, double R) const {
    double w[D];
    for (int a = 0; a < D; ++a) w[a] = std::min(std::max(v[a], double(e.m.extentLo[a])), double(e.m.extentHi[a]));
    return e.checkEuclideanAt(w, R);
  }
  // Every box of the map is in it: the nodes along the span name the nearest ones.
  double exact(const detail::SweptSphere<D>& s, double from, double to, const double*, double) const {
    return from == to ? e.firstContactInTree(s, from, to) : e.firstContactThroughNodes(s, from, to);
  }
};

}  // namespace

template <int D>
Motion QueryEngine<D>::firstContact(const double* from, const double* to, double r, Metric metric,
                                    bool anyContact) const {
  const detail::SweepFrame frame{m.origin, m.invVoxelSize, m.extentLo, m.extentHi};
  return detail::sweepSphere<D>(MapSweep<D>{*this}, frame, from, to, r, metric, anyContact);
}

// Used by atlas_motion.cpp, which solves a span against each tile's boxes.
template double QueryEngine<2>::firstContactInTree(const Segment&, double, double) const;
template double QueryEngine<3>::firstContactInTree(const Segment&, double, double) const;
template double QueryEngine<2>::firstContactThroughNodes(const Segment&, double, double) const;
template double QueryEngine<3>::firstContactThroughNodes(const Segment&, double, double) const;

Motion Map::firstContact(const double* from, const double* to, double r, Metric metric) const {
  return s_.dimension == 2 ? QueryEngine<2>(*this).firstContact(from, to, r, metric)
                           : QueryEngine<3>(*this).firstContact(from, to, r, metric);
}

bool Map::collides(const double* from, const double* to, double r, Metric metric) const {
  const bool any = true;  // any contact will do: the first need not be found
  const Motion m = s_.dimension == 2 ? QueryEngine<2>(*this).firstContact(from, to, r, metric, any)
                                     : QueryEngine<3>(*this).firstContact(from, to, r, metric, any);
  return m.status != Status::Free;
}

void Map::firstContact(const double* from, const double* to, const double* radii, size_t n, Motion* out,
                       Metric metric) const {
  const size_t d = static_cast<size_t>(s_.dimension);
  for (size_t i = 0; i < n; ++i) out[i] = firstContact(from + i * d, to + i * d, radii[i], metric);
}

void Map::collides(const double* from, const double* to, const double* radii, size_t n, bool* out,
                   Metric metric) const {
  const size_t d = static_cast<size_t>(s_.dimension);
  for (size_t i = 0; i < n; ++i) out[i] = collides(from + i * d, to + i * d, radii[i], metric);
}

}  // namespace eodm
