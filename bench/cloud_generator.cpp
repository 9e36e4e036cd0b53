// A point cloud as large as asked, for measuring what an atlas build of it holds (docs/atlas.md,
// "Planned builds"): a PCD v0.7 binary file of float x, y, z points on the surfaces of a block
// of streets, the ground and box-shaped buildings' walls and roofs, `per` points jittered inside
// each surface voxel of `resolution` metres, from a seed. Streams the file: holds one row.
//
//   eodm_cloud_generator OUT.pcd --side METRES [--resolution 0.1] [--per 20] [--seed 1]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <array>
#include <random>
#include <string>
#include <vector>

namespace {

struct Building {
  double x0, y0, x1, y1, height;
};

int usage() {
  std::fprintf(stderr, "usage: eodm_cloud_generator OUT.pcd --side METRES [--resolution R] [--per N] [--seed S]\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) return usage();
  const std::string out = argv[1];
  double side = 0, r = 0.1;
  int per = 20;
  unsigned seed = 1;
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    if (k == "--side") side = std::atof(argv[i + 1]);
    else if (k == "--resolution") r = std::atof(argv[i + 1]);
    else if (k == "--per") per = std::atoi(argv[i + 1]);
    else if (k == "--seed") seed = static_cast<unsigned>(std::atoi(argv[i + 1]));
    else return usage();
  }
  if (!(side > 0) || !(r > 0) || per < 1) return usage();
  std::mt19937 rng(seed);
  // Blocks of 40 m with 10 m streets; one building per block, 5 to 30 m high.
  std::vector<Building> buildings;
  for (double bx = 0; bx + 40 <= side; bx += 50)
    for (double by = 0; by + 40 <= side; by += 50) {
      std::uniform_real_distribution<double> inset(1, 8), h(5, 30);
      buildings.push_back({bx + inset(rng), by + inset(rng), bx + 40 - inset(rng), by + 40 - inset(rng), h(rng)});
    }
  const long n = static_cast<long>(std::floor(side / r));
  // The surface voxels: the ground, each building's four walls and roof.
  std::vector<std::array<long, 3>> row;
  auto countSurface = [&](auto&& emit) {
    for (long i = 0; i < n; ++i)
      for (long j = 0; j < n; ++j) emit(i, j, 0L);
    for (const Building& b : buildings) {
      const long x0 = std::lround(b.x0 / r), x1 = std::lround(b.x1 / r), y0 = std::lround(b.y0 / r), y1 = std::lround(b.y1 / r);
      const long top = std::lround(b.height / r);
      for (long z = 1; z <= top; ++z) {
        for (long x = x0; x <= x1; ++x) emit(x, y0, z), emit(x, y1, z);
        for (long y = y0 + 1; y < y1; ++y) emit(x0, y, z), emit(x1, y, z);
      }
      for (long x = x0 + 1; x < x1; ++x)
        for (long y = y0 + 1; y < y1; ++y) emit(x, y, top);
    }
  };
  unsigned long long voxels = 0;
  countSurface([&](long, long, long) { ++voxels; });
  const unsigned long long points = voxels * static_cast<unsigned long long>(per);
  FILE* f = std::fopen(out.c_str(), "wb");
  if (!f) {
    std::perror(out.c_str());
    return 1;
  }
  std::fprintf(f,
               "# .PCD v0.7 - eodm_cloud_generator\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
               "WIDTH %llu\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS %llu\nDATA binary\n",
               points, points);
  std::uniform_real_distribution<double> inside(0.05, 0.95);
  std::vector<float> buffer;
  buffer.reserve(3 * 65536);
  countSurface([&](long x, long y, long z) {
    for (int k = 0; k < per; ++k) {
      buffer.push_back(static_cast<float>((x + inside(rng)) * r));
      buffer.push_back(static_cast<float>((y + inside(rng)) * r));
      buffer.push_back(static_cast<float>((z + inside(rng)) * r));
    }
    if (buffer.size() >= 3 * 60000) std::fwrite(buffer.data(), sizeof(float), buffer.size(), f), buffer.clear();
  });
  std::fwrite(buffer.data(), sizeof(float), buffer.size(), f);
  if (std::fclose(f) != 0) {
    std::perror(out.c_str());
    return 1;
  }
  std::printf("%s: %llu points in %llu surface voxels of %g m, %zu buildings, %.0f m a side\n", out.c_str(), points, voxels, r,
              buildings.size(), side);
  return 0;
}
