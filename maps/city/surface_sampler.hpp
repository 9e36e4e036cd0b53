// Points on the surfaces the city is made of: axis-aligned rectangles (walls with openings,
// slabs, boxes), vertical cylinders, spheres and discs. Flat surfaces are sampled on a grid of
// `spacing` aligned to the world's origin, one jittered point in each cell's part of the
// rectangle (kept 5% off the cell's edges, so float rounding never moves it to the next cell):
// a map built at a resolution that is a multiple of the spacing then has a point in every voxel
// a flat face crosses, and a cell is never emptied by chance. Curved surfaces (and a disc's
// round edge), which no grid lines up with the voxels, get one jittered point per cell of about
// (spacing / 2)² of area. The jitter comes from the caller's generator, so the
// points are a function of the seed alone.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "point_sink.hpp"

namespace city {

// A half-open range [lo, hi] on one axis.
struct Span {
  double lo, hi;
  double size() const { return hi - lo; }
};

// A rectangle in a plane's two in-plane axes (a, b): x,y for a horizontal plane, the other
// horizontal axis and z for a vertical one.
struct Rect {
  Span a, b;
};

// An opening in a wall: along-wall range and heights.
struct Opening {
  Span u, z;
};

// A wall: a slab of `thickness` across axis 1 - along (along = 0: the wall runs along x), with
// rectangular openings (windows, doors) through it. Its two big faces, the openings' reveals and,
// when `ends`, its two end faces are sampled; its top and bottom are not (slabs cover them).
// `face[k]` clips the big face at w.lo (k = 0) and w.hi (k = 1) along the wall: an outer wall's
// inner face stops at the walls across it.
struct Wall {
  int along = 0;
  Span u{0, 0}, w{0, 0}, z{0, 0};
  Span face[2] = {{0, 0}, {0, 0}};
  bool ends = false;
  std::vector<Opening> openings;  // disjoint, inside the wall
};

class SurfaceSampler {
 public:
  SurfaceSampler(PointSink& out, double spacing, uint64_t seed) : out_(out), s_(spacing), rng_(seed) {}

  // The plane `normal` = c, over r (in the plane's axes, see Rect), minus the `holes`.
  void rect(int normal, double c, const Rect& r, const std::vector<Rect>* holes = nullptr);
  // Faces of a box, those whose bit is set in `faces` (bit 2k: the low face across axis k, bit
  // 2k + 1: the high one); 63 for all six.
  void box(const double lo[3], const double hi[3], unsigned faces = 63);
  void wall(const Wall& w);
  // The side of a vertical cylinder of radius r around (x, y) from z0 to z1.
  void cylinder(double x, double y, double r, double z0, double z1);
  // A horizontal disc of radius r at height z.
  void disc(double x, double y, double z, double r);
  void sphere(double x, double y, double z, double r);

 private:
  // Two jitters in [0, 1) from one draw.
  void jitter(double& u, double& v) {
    const uint64_t b = rng_();
    u = static_cast<double>(b >> 32) * 0x1p-32;
    v = static_cast<double>(b & 0xffffffffu) * 0x1p-32;
  }
  void emit(int normal, double c, double a, double b) {
    double p[3];
    p[normal] = c;
    p[normal == 0 ? 1 : 0] = a;
    p[normal == 2 ? 1 : 2] = b;
    out_.add(p[0], p[1], p[2]);
  }

  PointSink& out_;
  double s_;
  std::mt19937_64 rng_;  // its sequence is fixed by the standard: same seed, same points
};

}  // namespace city
