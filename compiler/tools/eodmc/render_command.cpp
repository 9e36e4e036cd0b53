// eodmc render: a picture of a map's extent — obstacles black, the exact distance field (L1 or
// Euclidean) as a colour map, the stored nodes outlined (octree leaves, and 64-voxel bricks near
// obstacles), and optionally query spheres in green when free and red when in collision, with
// the obstacle point they hit. 3D maps are drawn as a slice across x, y or z.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "command.hpp"
#include "query_input.hpp"
#include "eodm/atlas.hpp"
#include "eodm/atlas_format.hpp"
#include "eodm/eodm.hpp"
#include "eodm/format.hpp"
#include "compiled_map.hpp"
#include "eodm/picture.hpp"
#include "map_file_io.hpp"
#include "png_image.hpp"

namespace eodmc::cli {

namespace {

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

// What render asks of a map, and the same of an atlas directory, whose outlines are its tiles'
// leaves (the tile holding the point, then that tile's leaf there), so tile borders show too.
struct MapSource {
  const eodm::Map& map;
  int dimension() const { return map.dimension(); }
  double voxelSize() const { return map.voxelSize(); }
  void extent(double* lo, double* hi) const { map.extent(lo, hi); }
  double distance(const double* p, eodm::Metric m) const { return map.distance(p, m); }
  eodm::Status check(const double* p, double r, eodm::Metric m) const { return map.check(p, r, m); }
  eodm::Hit closest(const double* p, eodm::Metric m) const { return map.closest(p, m); }
  uint64_t nodeAt(const double* p) const { return map.nodeAt(p); }
  bool rowsDown() const { return eodm::format::pictureRowsDown(map.header()); }
};

struct AtlasSource {
  const eodm::Atlas& atlas;
  int dimension() const { return atlas.dimension(); }
  double voxelSize() const { return atlas.voxelSize(); }
  void extent(double* lo, double* hi) const { atlas.extent(lo, hi); }
  double distance(const double* p, eodm::Metric m) const { return atlas.distance(p, m); }
  eodm::Status check(const double* p, double r, eodm::Metric m) const { return atlas.check(p, r, m); }
  eodm::Hit closest(const double* p, eodm::Metric m) const { return atlas.closest(p, m); }
  uint64_t nodeAt(const double* p) const {
    const eodm::format::AtlasHeader& h = atlas.header();
    uint64_t tile = 0;
    for (int a = atlas.dimension() - 1; a >= 0; --a) {
      const double v = (p[a] - atlas.origin()[a]) / atlas.voxelSize();
      if (!(v >= 0)) return ~uint64_t{0};
      const int64_t cell = (static_cast<int64_t>(v) >> h.tileLevels) - int64_t{h.tileLo[a]};
      if (cell < 0 || cell >= int64_t{h.tileDims[a]}) return ~uint64_t{0};
      tile = tile * h.tileDims[a] + static_cast<uint64_t>(cell);
    }
    return tile << 40 ^ atlas.tileMap(tile).nodeAt(p);
  }
  // A grid's picture rows as its tiles' maps keep them (every tile has the source's flags).
  bool rowsDown() const { return atlas.tileCount() > 0 && eodm::format::pictureRowsDown(atlas.tileMap(0).header()); }
};

class RenderCommand : public Command {
 public:
  void addOptions(CLI::App& cmd) override {
    addInputFile(cmd, "map", path_, ".eodm map (or zstd-packed), or an atlas directory", FileKind::MapOrAtlas)
        ->required();
    addOutputFile(cmd, "-o,--output", output_, "the PNG to write")->required();
    cmd.add_option("--slice", slice_,
                   "3D maps: the slice, as x=VALUE, y=VALUE or z=VALUE (world units; default z through the middle of "
                   "the extent)");
    addInputFile(cmd, "--queries", queries_,
                 "spheres to draw: lines 'x y r' (2D) or 'x y z r' (3D), read as eodmc query --in reads them",
                 FileKind::File);
    cmd.add_option("--size", size_,
                   "pixels along the picture's longer side; the other follows from the extent (square pixels)")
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
    if (isAtlasDirectory(path_)) {
      const eodm::Atlas atlas = eodm::Atlas::open(path_);
      return render(AtlasSource{atlas});
    }
    const AlignedBytes bytes = readMapFile(path_);
    const eodm::Map map = eodm::Map::view(bytes.data(), bytes.size(), {eodm::Verify::Header, path_.c_str()});
    return render(MapSource{map});
  }

 private:
  template <class Source>
  int render(const Source& map) const {
    const Frame f = frameOf(map);
    // The spheres are read, as `eodmc query` reads them, before anything is drawn: a malformed
    // line is an error and no picture.
    const std::vector<Sphere> spheres = queries_.empty() ? std::vector<Sphere>{} : readSphereFile(queries_, map.dimension());

    // The distance at every pixel centre of the extent's rectangle in the slice plane.
    std::vector<double> dist(static_cast<size_t>(f.width) * f.height);
    std::vector<uint64_t> leaf(dist.size());
    double maxDist = 0;
    for (int row = 0; row < f.height; ++row)
      for (int col = 0; col < f.width; ++col) {
        double p[3];
        f.point(col, row, p);
        const size_t i = static_cast<size_t>(row) * f.width + col;
        dist[i] = map.distance(p, metric_);  // NaN past the extent (the last partial pixels)
        if (std::isfinite(dist[i])) maxDist = std::max(maxDist, dist[i]);
        leaf[i] = map.nodeAt(p);
      }
    RgbImage img(f.width, f.height);
    for (int row = 0; row < f.height; ++row)
      for (int col = 0; col < f.width; ++col) {
        const size_t i = static_cast<size_t>(row) * f.width + col;
        uint8_t* c = img.at(col, row);
        if (std::isnan(dist[i])) {
          c[0] = c[1] = c[2] = 128;
          continue;
        }
        if (dist[i] == 0) {
          c[0] = c[1] = c[2] = 0;
          continue;
        }
        const auto rgb = std::isfinite(dist[i]) ? ramp(maxDist > 0 ? dist[i] / maxDist : 0) : ramp(1);
        std::copy(rgb.begin(), rgb.end(), c);
        const bool edge = !noOutlines_ && ((col + 1 < f.width && leaf[i + 1] != leaf[i]) ||
                                           (row + 1 < f.height && leaf[i + f.width] != leaf[i]));
        if (edge)
          for (int k = 0; k < 3; ++k) c[k] = static_cast<uint8_t>(c[k] / 2 + 100);
      }
    const int drawn = drawSpheres(map, spheres, img, f);
    writePng(output_, img);
    const std::string slice =
        map.dimension() == 3 ? std::string(", slice ") + "xyz"[f.normal] + "=" + std::to_string(f.at) : "";
    std::printf("rendered %s: %d x %d pixels (%.3g voxels a pixel)%s, distances 0 .. %.6g, %d spheres; wrote %s\n",
                path_.c_str(), f.width, f.height, f.pixel / map.voxelSize(), slice.c_str(), maxDist, drawn,
                output_.c_str());
    return 0;
  }

  // The picture's plane: the extent's rectangle across axes u (columns) and v (rows) at
  // coordinate `at` along `normal`, with square pixels of `pixel` world units. Row 0 is the
  // largest v, except where format::pictureRowsDown says otherwise (the viewer's rule too).
  struct Frame {
    int normal = 2, u = 0, v = 1;
    double at = 0, lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0}, pixel = 1;
    int width = 1, height = 1;
    bool rowsDown = false;

    void point(int col, int row, double* p) const {
      p[normal] = at;
      p[u] = lo[u] + (col + 0.5) * pixel;
      p[v] = rowsDown ? lo[v] + (row + 0.5) * pixel : lo[v] + (height - row - 0.5) * pixel;
    }
    bool pixelOf(double wu, double wv, int& col, int& row) const {
      col = static_cast<int>(std::floor((wu - lo[u]) / pixel));
      const int fromLow = static_cast<int>(std::floor((wv - lo[v]) / pixel));
      row = rowsDown ? fromLow : height - 1 - fromLow;
      return col >= 0 && col < width && row >= 0 && row < height;
    }
  };

  template <class Source>
  Frame frameOf(const Source& map) const {
    Frame f;
    const int d = map.dimension();
    map.extent(f.lo, f.hi);
    if (d == 3) f.at = 0.5 * (f.lo[2] + f.hi[2]);  // the middle of the extent: of the scan's data
    if (!slice_.empty()) {
      if (d == 2) throw std::runtime_error("--slice applies to 3D maps only");
      const std::string axes = "xyz";
      if (slice_.size() < 3 || slice_[1] != '=' || axes.find(slice_[0]) == std::string::npos)
        throw std::runtime_error("--slice must be x=VALUE, y=VALUE or z=VALUE, got " + slice_);
      f.normal = static_cast<int>(axes.find(slice_[0]));
      f.at = std::stod(slice_.substr(2));
      if (!(f.at >= f.lo[f.normal] && f.at <= f.hi[f.normal]))
        throw std::runtime_error("--slice " + slice_ + " is outside the map's extent [" + std::to_string(f.lo[f.normal]) +
                                 ", " + std::to_string(f.hi[f.normal]) + "]");
    }
    f.u = f.normal == 0 ? 1 : 0;
    f.v = f.normal == 2 ? 1 : 2;
    const double spanU = f.hi[f.u] - f.lo[f.u], spanV = f.hi[f.v] - f.lo[f.v];
    f.pixel = std::max(spanU, spanV) / size_;
    f.width = std::max(1, static_cast<int>(std::ceil(spanU / f.pixel - 1e-9)));
    f.height = std::max(1, static_cast<int>(std::ceil(spanV / f.pixel - 1e-9)));
    f.rowsDown = map.rowsDown();
    return f;
  }

  // Each sphere where it cuts the image plane (an L1 diamond, or a Euclidean circle), green when
  // free, red in collision; a colliding sphere also marks the obstacle point it is nearest to
  // (closest()), projected onto the plane, with a white cross.
  template <class Source>
  int drawSpheres(const Source& map, const std::vector<Sphere>& spheres, RgbImage& img, const Frame& frame) const {
    const int d = map.dimension();
    int drawn = 0;
    auto plot = [&](double wu, double wv, const uint8_t* colour) {
      int col, row;
      if (frame.pixelOf(wu, wv, col, row)) std::copy(colour, colour + 3, img.at(col, row));
    };
    for (const Sphere& s : spheres) {
      const bool hit = map.check(s.p, s.r, metric_) != eodm::Status::Free;
      if (hit) {
        const eodm::Hit h = map.closest(s.p, metric_);
        const uint8_t white[3] = {255, 255, 255};
        for (int k = -3; k <= 3 && h.found(); ++k) {
          plot(h.point[frame.u] + k * frame.pixel, h.point[frame.v], white);
          plot(h.point[frame.u], h.point[frame.v] + k * frame.pixel, white);
        }
      }
      const double dn = d == 3 ? std::fabs(s.p[frame.normal] - frame.at) : 0.0;  // the cut in the plane
      const bool euclidean = metric_ == eodm::Metric::Euclidean;
      const double r = euclidean ? (s.r >= dn ? std::sqrt(s.r * s.r - dn * dn) : -1.0) : s.r - dn;
      if (r < 0) continue;
      const uint8_t colour[3] = {static_cast<uint8_t>(hit ? 230 : 40), static_cast<uint8_t>(hit ? 40 : 220), 40};
      const int steps = std::max(8, static_cast<int>(8 * r / frame.pixel));
      for (int k = 0; k < steps; ++k) {
        const double t = 4.0 * k / steps;  // around the diamond's four edges, or the circle
        const int side = static_cast<int>(t);
        const double w = t - side;
        const double du[4] = {1 - w, -w, w - 1, w}, dv[4] = {w, 1 - w, -w, w - 1};
        const double angle = 2 * M_PI * k / steps;
        plot(s.p[frame.u] + r * (euclidean ? std::cos(angle) : du[side]),
             s.p[frame.v] + r * (euclidean ? std::sin(angle) : dv[side]), colour);
      }
      ++drawn;
    }
    return drawn;
  }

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
