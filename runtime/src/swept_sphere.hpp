// The motion check's walk along a segment (docs/math.md §11), shared by eodm::Map
// (motion_query.cpp) and eodm::Atlas (atlas_motion.cpp), so that both clip, refuse bad input
// and split a segment the same way and differ only in how they ask their obstacles. Private to
// runtime/src.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "eodm/eodm.hpp"

namespace eodm::detail {

// A sphere of radius r (voxels) at a + t dir (voxels), t in [0, 1].
template <int D>
struct SweptSphere {
  double a[D];
  double dir[D];
  double r;
  Metric metric;
  // Distances within this of r count as contact: the rounding error of a + t dir, so that a
  // touching motion is never missed (voxels, 1e-12 of the coordinates' scale).
  double slack;
};

// Pieces of a segment at most twice this long (voxels) are solved exactly; longer ones that a
// check does not prove free are halved.
inline constexpr double kLeafHalfLength = 1.0;

// The frame the segment's end points are given in: world = origin + voxels * voxel size, and
// the extent (voxels) the motion must stay in.
struct SweepFrame {
  const double* origin;
  double invVoxelSize;
  const uint32_t* extentLo;
  const uint32_t* extentHi;
};

// The least t in [0, exit] at which the sphere touches (the pieces' walk of §11), or +inf;
// `length` is the segment's in its metric, voxels. The Space answers, in voxels:
//   Status checkL1(const double* v, double R): an L1 check of radius R at v (v a rounding
//     error off the extent at most, which it clamps);
//   Status checkL2(const double* v, double R): the same with a round sphere;
//   double exact(s, from, to, mid, reach): the least t in [from, to] at which the sphere
//     touches, or +inf, for a span whose every reachable obstacle lies within `reach` (in the
//     metric) of its middle `mid`.
template <int D, class Space>
double contactAlong(const Space& space, const SweptSphere<D>& s, double exit, double length, bool anyContact) {
  const bool l2 = s.metric == Metric::Euclidean;
  // A piece lies in the L1 ball of radius half its L1 length around its middle, and a sphere of
  // radius r in L1's ball of radius r (sqrt(D) r for L2's, §8): its swept sphere is free where
  // an L1 check of the sum is. In L2 the check of the ball itself, radius r plus half the
  // piece's length (§8: it proves far more pieces free than L1's ball, which holds it).
  const double widen = s.metric == Metric::L1 ? 1.0 : std::sqrt(double{D}) * (1 + 1e-12);
  double l1Length = 0;
  for (int a = 0; a < D; ++a) l1Length += std::fabs(s.dir[a]);
  // The sphere at v (voxels) touches, exactly: dist <= r.
  auto touches = [&](const double* v) {
    return (l2 ? space.checkL2(v, s.r) : space.checkL1(v, s.r)) == Status::Collision;
  };
  // The piece of half length `half` (in the metric) and half L1 length `halfL1` around v is
  // proven free.
  auto pieceFree = [&](const double* v, double half, double halfL1) {
    return l2 ? space.checkL2(v, s.r + half + s.slack) == Status::Free
              : space.checkL1(v, widen * s.r + halfL1 + s.slack) == Status::Free;
  };
  // The start first: a planner's motions begin at valid states, and one that does not is
  // answered by one sphere check.
  if (!pieceFree(s.a, 0.0, 0.0)) {
    if (touches(s.a)) return 0.0;  // dist_L2 <= dist_L1 <= r
    if (space.exact(s, 0.0, 0.0, s.a, s.r + s.slack) <= 0.0) return 0.0;
  }
  struct Piece {
    double t0, t1;
  };
  Piece stack[128];
  int top = 0;
  stack[top++] = {0.0, exit};
  while (top > 0) {
    const Piece p = stack[--top];
    const double half = 0.5 * (p.t1 - p.t0) * length;  // voxels, in the metric
    double mid[D];
    for (int a = 0; a < D; ++a) mid[a] = s.a[a] + 0.5 * (p.t0 + p.t1) * s.dir[a];
    if (pieceFree(mid, half, 0.5 * (p.t1 - p.t0) * l1Length)) continue;
    // Asked only whether the motion touches: a sphere in contact at the middle says so.
    const double t = 0.5 * (p.t0 + p.t1);
    if (anyContact && touches(mid)) return t;
    if (half <= kLeafHalfLength || top + 2 > static_cast<int>(sizeof stack / sizeof stack[0])) {
      const double c = space.exact(s, p.t0, p.t1, mid, half + s.r + s.slack);
      if (c <= p.t1) return c;
      continue;
    }
    // The first half is taken first, so that the first contact found is the least.
    stack[top++] = {t, p.t1};
    stack[top++] = {p.t0, t};
  }
  return std::numeric_limits<double>::infinity();
}

// The motion check of eodm.hpp (Map::firstContact): the segment clipped to the closed extent,
// bad end points and radii answered as documented there, then the walk above.
template <int D, class Space>
Motion sweepSphere(const Space& space, const SweepFrame& f, const double* from, const double* to, double r, Metric metric,
                   bool anyContact) {
  // As QueryEngine::toVoxels: a start within this of the extent is on it.
  constexpr double kBoundarySlack = 1e-9;
  Motion out;
  SweptSphere<D> s;
  s.metric = metric;
  double exit = 1.0;  // the segment is in the closed extent for t in [0, exit]
  for (int a = 0; a < D; ++a) {
    s.a[a] = (from[a] - f.origin[a]) * f.invVoxelSize;
    const double b = (to[a] - f.origin[a]) * f.invVoxelSize;
    s.dir[a] = b - s.a[a];
    if (!std::isfinite(s.a[a]) || !std::isfinite(b) || !std::isfinite(s.dir[a])) return out;  // Outside at 0
    const double lo = f.extentLo[a], hi = f.extentHi[a];
    if (!(s.a[a] >= lo - kBoundarySlack && s.a[a] <= hi + kBoundarySlack)) return out;
    if (s.dir[a] > 0) exit = std::min(exit, (hi - s.a[a]) / s.dir[a]);
    if (s.dir[a] < 0) exit = std::min(exit, (lo - s.a[a]) / s.dir[a]);
  }
  exit = std::max(exit, 0.0);
  if (anyContact && exit < 1.0 && r >= 0) return Motion{Status::Outside, exit};  // leaving the map is not free
  out.t = 0.0;
  out.status = Status::Collision;
  if (!(r >= 0)) return out;  // a NaN or negative radius fails closed
  s.r = r * f.invVoxelSize;
  double scale = s.r;
  for (int a = 0; a < D; ++a) scale = std::max(scale, std::fabs(s.a[a]) + std::fabs(s.dir[a]));
  s.slack = 1e-12 * (1 + scale);
  // The whole segment's length, voxels, in the metric. In L2 scaled by the largest component
  // first: the squares of a segment 1e200 voxels long overflow, and an infinite length would
  // keep every piece from ever being short enough to solve.
  double largest = 0, length = 0;
  for (int a = 0; a < D; ++a) largest = std::max(largest, std::fabs(s.dir[a]));
  for (int a = 0; a < D; ++a) {
    const double u = largest > 0 ? s.dir[a] / largest : 0.0;
    length += metric == Metric::L1 ? std::fabs(s.dir[a]) : u * u;
  }
  if (metric == Metric::Euclidean) length = largest * std::sqrt(length);
  const double contact = contactAlong<D>(space, s, exit, length, anyContact);
  if (contact <= exit) {
    out.t = std::max(contact, 0.0);
    return out;
  }
  if (exit < 1.0) {
    out.status = Status::Outside;
    out.t = exit;
    return out;
  }
  out.status = Status::Free;
  out.t = std::numeric_limits<double>::quiet_NaN();
  return out;
}

}  // namespace eodm::detail
