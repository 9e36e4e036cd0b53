// The files of spheres and segments that eodmc query reads, strictly: a malformed line is an
// InputError naming the file and line, and nothing is answered.
#pragma once

#include <string>
#include <vector>

namespace eodmc::cli {

struct Sphere {
  double p[3] = {0, 0, 0};
  double r = 0;
  long line = 0;  // input line, 0 for generated spheres
};

// A sphere of radius r swept from `from` to `to`.
struct Segment {
  double from[3] = {0, 0, 0};
  double to[3] = {0, 0, 0};
  double r = 0;
  long line = 0;
};

// 'x y r' (2D) or 'x y z r' (3D) per line; "-" reads stdin.
std::vector<Sphere> readSphereFile(const std::string& path, int d);
// 'x0 y0 x1 y1 r' (2D) or 'x0 y0 z0 x1 y1 z1 r' (3D) per line; "-" reads stdin.
std::vector<Segment> readSegmentFile(const std::string& path, int d);

}  // namespace eodmc::cli
