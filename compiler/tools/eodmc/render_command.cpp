// eodmc render: a picture of a map — obstacles black, the exact L1 distance field as a colour
// map, the stored nodes outlined (octree leaves, and 64-voxel bricks near obstacles), and
// optionally query spheres (L1 diamonds) in green when free and red when in collision. 3D maps
// are drawn as a slice at a chosen height.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "command.hpp"
#include "eodm/eodm.hpp"
#include "eodmc/map_image.hpp"
#include "eodmc/png_image.hpp"
#include "eodmc/zstd_packing.hpp"

namespace eodmc::cli {

namespace {

struct Sphere {
  double p[3] = {0, 0, 0};
  double r = 0;
};

// A perceptual ramp (anchors of viridis), t in [0, 1].
std::array<uint8_t, 3> ramp(double t) {
  static const double anchors[][3] = {{68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
  t = std::clamp(t, 0.0, 1.0) * 4;
  const int i = std::min(3, static_cast<int>(t));
  const double f = t - i;
  std::array<uint8_t, 3> c{};
  for (int k = 0; k < 3; ++k) c[k] = static_cast<uint8_t>(anchors[i][k] + f * (anchors[i + 1][k] - anchors[i][k]));
  return c;
}

class RenderCommand : public Command {
 public:
  void addOptions(CLI::App& cmd) override {
    cmd.add_option("map", path_, ".eodm map (or zstd-packed)")->required();
    cmd.add_option("-o,--output", output_, "the PNG to write")->required();
    cmd.add_option("--slice", slice_, "3D maps: the height of the slice, as z=VALUE (world units; default mid)");
    cmd.add_option("--queries", queries_, "spheres to draw: lines 'x y r' (2D) or 'x y z r' (3D)");
    cmd.add_option("--size", size_, "image width and height in pixels")
        ->check(CLI::Range(16, 8192))
        ->capture_default_str();
    cmd.add_flag("--no-outlines", noOutlines_, "do not outline the nodes");
    cmd.add_option("--metric", metricName_,
                   "l1 or euclidean: the distance field drawn, and the spheres' shape and check")
        ->check(CLI::IsMember({"l1", "euclidean"}))
        ->capture_default_str();
  }

  int run() override {
    metric_ = metricName_ == "euclidean" ? eodm::Metric::Euclidean : eodm::Metric::L1;
    const AlignedBytes bytes = readMapFile(path_);
    const eodm::Map map = eodm::Map::view(bytes.data(), bytes.size(), {eodm::Verify::Header, path_.c_str()});
    const int d = map.dimension();
    const double n = std::ldexp(1.0, map.levels()), vs = map.voxelSize();
    const double* o = map.origin();
    double z = o[2] + 0.5 * n * vs;
    if (!slice_.empty()) {
      if (d == 2) throw std::runtime_error("--slice applies to 3D maps only");
      if (slice_.rfind("z=", 0) != 0) throw std::runtime_error("--slice must be z=VALUE, got " + slice_);
      z = std::stod(slice_.substr(2));
      if (!(z >= o[2] && z <= o[2] + n * vs)) throw std::runtime_error("--slice " + slice_ + " is outside the map");
    }
    const int px = size_;
    const double step = n / px;  // voxels per pixel (below 1: a voxel spans several pixels)

    // The distance at every pixel centre; image row 0 is the world's highest y.
    std::vector<double> dist(static_cast<size_t>(px) * px);
    std::vector<uint64_t> leaf(dist.size());
    double maxDist = 0;
    for (int row = 0; row < px; ++row)
      for (int col = 0; col < px; ++col) {
        const double vx = (col + 0.5) * step, vy = (px - row - 0.5) * step;
        const double p[3] = {o[0] + vx * vs, o[1] + vy * vs, z};
        const size_t i = static_cast<size_t>(row) * px + col;
        dist[i] = map.distance(p, metric_);
        if (std::isfinite(dist[i])) maxDist = std::max(maxDist, dist[i]);
        leaf[i] = map.nodeAt(p);
      }
    RgbImage img(px, px);
    for (int row = 0; row < px; ++row)
      for (int col = 0; col < px; ++col) {
        const size_t i = static_cast<size_t>(row) * px + col;
        uint8_t* c = img.at(col, row);
        if (dist[i] == 0) {
          c[0] = c[1] = c[2] = 0;
          continue;
        }
        const auto rgb = std::isfinite(dist[i]) ? ramp(maxDist > 0 ? dist[i] / maxDist : 0) : ramp(1);
        std::copy(rgb.begin(), rgb.end(), c);
        const bool edge = !noOutlines_ && ((col + 1 < px && leaf[i + 1] != leaf[i]) ||
                                           (row + 1 < px && leaf[i + px] != leaf[i]));
        if (edge)
          for (int k = 0; k < 3; ++k) c[k] = static_cast<uint8_t>(c[k] / 2 + 100);
      }
    const int drawn = queries_.empty() ? 0 : drawSpheres(map, img, z, step);
    writePng(output_, img);
    std::printf("rendered %s: %d x %d pixels (%.3g voxels a pixel)%s, distances 0 .. %.6g, %d spheres; wrote %s\n",
                path_.c_str(), px, px, step, d == 3 ? (", slice z=" + std::to_string(z)).c_str() : "", maxDist,
                drawn, output_.c_str());
    return 0;
  }

 private:
  // Each sphere where it cuts the image plane (an L1 diamond, or a Euclidean circle), green when
  // free, red in collision.
  int drawSpheres(const eodm::Map& map, RgbImage& img, double z, double step) const {
    std::ifstream in(queries_);
    if (!in) throw std::runtime_error(queries_ + ": cannot open for reading: " + std::strerror(errno));
    const int d = map.dimension();
    const double* o = map.origin();
    const double pixel = step * map.voxelSize();  // world units a pixel
    std::string line;
    long lineNo = 0;
    int drawn = 0;
    while (std::getline(in, line)) {
      ++lineNo;
      line = line.substr(0, line.find('#'));
      for (char& c : line)
        if (c == ',') c = ' ';
      std::istringstream f(line);
      Sphere s;
      bool ok = true;
      for (int a = 0; a < d && ok; ++a) ok = static_cast<bool>(f >> s.p[a]);
      if (f.eof() && !ok && a0(line)) continue;  // blank line
      if (!ok || !(f >> s.r) || s.r < 0)
        throw std::runtime_error(queries_ + ":" + std::to_string(lineNo) + ": expected " +
                                 (d == 2 ? "'x y r'" : "'x y z r'") + " with r >= 0");
      const double dz = d == 3 ? std::fabs(s.p[2] - z) : 0.0;  // the cut in the slice plane
      const bool euclidean = metric_ == eodm::Metric::Euclidean;
      const double r = euclidean ? (s.r >= dz ? std::sqrt(s.r * s.r - dz * dz) : -1.0) : s.r - dz;
      if (r < 0) continue;
      const bool hit = map.check(s.p, s.r, metric_) != eodm::Status::Free;
      const uint8_t colour[3] = {static_cast<uint8_t>(hit ? 230 : 40), static_cast<uint8_t>(hit ? 40 : 220), 40};
      const int steps = std::max(8, static_cast<int>(8 * r / pixel));
      for (int k = 0; k < steps; ++k) {
        const double t = 4.0 * k / steps;  // around the diamond's four edges, or the circle
        const int side = static_cast<int>(t);
        const double u = t - side;
        const double dx[4] = {1 - u, -u, u - 1, u}, dy[4] = {u, 1 - u, -u, u - 1};
        const double angle = 2 * M_PI * k / steps;
        const double wx = s.p[0] + r * (euclidean ? std::cos(angle) : dx[side]);
        const double wy = s.p[1] + r * (euclidean ? std::sin(angle) : dy[side]);
        const int col = static_cast<int>((wx - o[0]) / pixel);
        const int row = img.height - 1 - static_cast<int>((wy - o[1]) / pixel);
        if (col >= 0 && col < img.width && row >= 0 && row < img.height) std::copy(colour, colour + 3, img.at(col, row));
      }
      ++drawn;
    }
    return drawn;
  }

  static bool a0(const std::string& line) { return line.find_first_not_of(" \t\r") == std::string::npos; }

  std::string path_, output_, slice_, queries_;
  std::string metricName_ = "l1";
  eodm::Metric metric_ = eodm::Metric::L1;
  int size_ = 1024;
  bool noOutlines_ = false;
};

const Registration kRender{"render", "Draw a map's obstacles, distance field and leaves as a PNG",
                           [] { return std::make_unique<RenderCommand>(); }};

}  // namespace

}  // namespace eodmc::cli
