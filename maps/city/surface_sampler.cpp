#include "surface_sampler.hpp"

#include <algorithm>
#include <cmath>

namespace city {

namespace {

constexpr double kPi = 3.14159265358979323846;
// Where in its part of a grid cell a point may lie: off the cell's edges by 5% of the part.
constexpr double kEdge = 0.05, kInner = 0.9;

bool inside(const Rect& r, double a, double b) { return a > r.a.lo && a < r.a.hi && b > r.b.lo && b < r.b.hi; }

}  // namespace

void SurfaceSampler::rect(int normal, double c, const Rect& r, const std::vector<Rect>* holes) {
  if (!(r.a.size() > 0) || !(r.b.size() > 0)) return;
  const int64_t i0 = static_cast<int64_t>(std::floor(r.a.lo / s_)), i1 = static_cast<int64_t>(std::ceil(r.a.hi / s_));
  const int64_t j0 = static_cast<int64_t>(std::floor(r.b.lo / s_)), j1 = static_cast<int64_t>(std::ceil(r.b.hi / s_));
  const bool anyHoles = holes && !holes->empty();
  for (int64_t j = j0; j < j1; ++j) {
    const double blo = std::max(r.b.lo, static_cast<double>(j) * s_);
    const double bhi = std::min(r.b.hi, static_cast<double>(j + 1) * s_);
    if (!(bhi > blo)) continue;
    for (int64_t i = i0; i < i1; ++i) {
      const double alo = std::max(r.a.lo, static_cast<double>(i) * s_);
      const double ahi = std::min(r.a.hi, static_cast<double>(i + 1) * s_);
      if (!(ahi > alo)) continue;
      double u, v;
      jitter(u, v);
      const double a = alo + (kEdge + kInner * u) * (ahi - alo);
      const double b = blo + (kEdge + kInner * v) * (bhi - blo);
      if (anyHoles) {
        bool hidden = false;
        for (const Rect& h : *holes)
          if (inside(h, a, b)) {
            hidden = true;
            break;
          }
        if (hidden) continue;
      }
      emit(normal, c, a, b);
    }
  }
}

void SurfaceSampler::box(const double lo[3], const double hi[3], unsigned faces) {
  for (int n = 0; n < 3; ++n) {
    const int a = n == 0 ? 1 : 0, b = n == 2 ? 1 : 2;  // the in-plane axes, as emit() orders them
    const Rect r{{lo[a], hi[a]}, {lo[b], hi[b]}};
    if (faces & (1u << (2 * n))) rect(n, lo[n], r);
    if (faces & (1u << (2 * n + 1))) rect(n, hi[n], r);
  }
}

void SurfaceSampler::wall(const Wall& w) {
  const int across = 1 - w.along;
  // The big faces: the wall minus its openings, cut into rectangles between the openings' edges
  // along the wall (in each such strip, the heights no opening covers).
  std::vector<double> cuts = {w.u.lo, w.u.hi};
  for (const Opening& o : w.openings) cuts.push_back(o.u.lo), cuts.push_back(o.u.hi);
  std::sort(cuts.begin(), cuts.end());
  cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
  std::vector<Span> gaps;
  for (size_t k = 0; k + 1 < cuts.size(); ++k) {
    const Span strip{cuts[k], cuts[k + 1]};
    const double mid = 0.5 * (strip.lo + strip.hi);
    gaps.clear();
    for (const Opening& o : w.openings)
      if (o.u.lo < mid && mid < o.u.hi) gaps.push_back(o.z);
    std::sort(gaps.begin(), gaps.end(), [](const Span& p, const Span& q) { return p.lo < q.lo; });
    double z = w.z.lo;
    auto solid = [&](double z0, double z1) {
      for (int f = 0; f < 2; ++f) {
        const Span u{std::max(strip.lo, w.face[f].lo), std::min(strip.hi, w.face[f].hi)};
        rect(across, f == 0 ? w.w.lo : w.w.hi, Rect{u, {z0, z1}});
      }
    };
    for (const Span& g : gaps) {
      if (g.lo > z) solid(z, g.lo);
      z = std::max(z, g.hi);
    }
    if (w.z.hi > z) solid(z, w.z.hi);
  }
  // The reveals: an opening's sill (not a door's: the floor is there), its head and its jambs.
  for (const Opening& o : w.openings) {
    const Rect flat = w.along == 0 ? Rect{o.u, w.w} : Rect{w.w, o.u};
    if (o.z.lo > w.z.lo) rect(2, o.z.lo, flat);
    if (o.z.hi < w.z.hi) rect(2, o.z.hi, flat);
    rect(w.along, o.u.lo, Rect{w.w, o.z});
    rect(w.along, o.u.hi, Rect{w.w, o.z});
  }
  if (w.ends) {
    rect(w.along, w.u.lo, Rect{w.w, w.z});
    rect(w.along, w.u.hi, Rect{w.w, w.z});
  }
}

void SurfaceSampler::cylinder(double x, double y, double r, double z0, double z1) {
  if (!(z1 > z0) || !(r > 0)) return;
  const double s = 0.5 * s_;  // curved: twice as dense, as no grid lines it up with the voxels
  const int64_t na = std::max<int64_t>(6, static_cast<int64_t>(std::ceil(2 * kPi * r / s)));
  const int64_t nz = std::max<int64_t>(1, static_cast<int64_t>(std::ceil((z1 - z0) / s)));
  const double da = 2 * kPi / static_cast<double>(na), dz = (z1 - z0) / static_cast<double>(nz);
  for (int64_t j = 0; j < nz; ++j)
    for (int64_t i = 0; i < na; ++i) {
      double u, v;
      jitter(u, v);
      const double t = (static_cast<double>(i) + u) * da;
      out_.add(x + r * std::cos(t), y + r * std::sin(t), z0 + (static_cast<double>(j) + v) * dz);
    }
}

void SurfaceSampler::disc(double x, double y, double z, double r) {
  const Rect square{{x - r, x + r}, {y - r, y + r}};
  const double s = 0.5 * s_;  // a round edge: twice as dense, as for the curved surfaces
  // The grid's cells over the square, points outside the circle left out (as holes would be).
  const int64_t i0 = static_cast<int64_t>(std::floor(square.a.lo / s)), i1 = static_cast<int64_t>(std::ceil(square.a.hi / s));
  const int64_t j0 = static_cast<int64_t>(std::floor(square.b.lo / s)), j1 = static_cast<int64_t>(std::ceil(square.b.hi / s));
  for (int64_t j = j0; j < j1; ++j)
    for (int64_t i = i0; i < i1; ++i) {
      const double alo = std::max(square.a.lo, static_cast<double>(i) * s), ahi = std::min(square.a.hi, static_cast<double>(i + 1) * s);
      const double blo = std::max(square.b.lo, static_cast<double>(j) * s), bhi = std::min(square.b.hi, static_cast<double>(j + 1) * s);
      double u, v;
      jitter(u, v);
      const double a = alo + (kEdge + kInner * u) * (ahi - alo), b = blo + (kEdge + kInner * v) * (bhi - blo);
      if ((a - x) * (a - x) + (b - y) * (b - y) <= r * r) out_.add(a, b, z);
    }
}

void SurfaceSampler::sphere(double x, double y, double z, double r) {
  // Archimedes: z uniform over [-r, r] and the angle uniform give points uniform in area, so
  // cells of equal height and angle have equal areas, about spacing² each.
  const double s = 0.5 * s_;  // curved: twice as dense, as for the cylinder
  const int64_t nz = std::max<int64_t>(2, static_cast<int64_t>(std::ceil(2 * r / s)));
  const int64_t na = std::max<int64_t>(6, static_cast<int64_t>(std::ceil(2 * kPi * r / s)));
  const double dz = 2 * r / static_cast<double>(nz), da = 2 * kPi / static_cast<double>(na);
  for (int64_t j = 0; j < nz; ++j)
    for (int64_t i = 0; i < na; ++i) {
      double u, v;
      jitter(u, v);
      const double h = -r + (static_cast<double>(j) + v) * dz;
      const double t = (static_cast<double>(i) + u) * da;
      const double rho = std::sqrt(std::max(0.0, r * r - h * h));
      out_.add(x + rho * std::cos(t), y + rho * std::sin(t), z + h);
    }
}

}  // namespace city
