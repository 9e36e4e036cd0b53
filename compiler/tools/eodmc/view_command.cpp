// eodmc view: the thesis' interactive program (appendix C) in the browser (docs/viewer.md). It
// serves, on 127.0.0.1 only, the viewer page, the runtime compiled to WebAssembly (web/build.sh)
// and the map's bytes, or an atlas's manifest and tiles (view_atlas.hpp), with the native
// runtime's query time on a fixed set of points, which the page times again in the browser.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include <unistd.h>

#include "command.hpp"
#include "local_http_server.hpp"
#include "eodm/atlas.hpp"
#include "eodm/eodm.hpp"
#include "compiled_map.hpp"
#include "eodm/regular_file.hpp"
#include "map_file_io.hpp"
#include "map_proof.hpp"
#include "memory_budget.hpp"
#include "view_atlas.hpp"
#ifdef EODMC_WITH_ROBOT
#include "eodm/robot/robot_model.hpp"
#endif

// The build tree's web/ (web/build.sh), and the installed page's folder relative to the
// installed binary's (web/CMakeLists.txt installs it): compile definitions of
// compiler/CMakeLists.txt.
#ifndef EODM_WEB_DIR
#define EODM_WEB_DIR ""
#endif
#ifndef EODM_WEB_DIR_FROM_BINARY
#define EODM_WEB_DIR_FROM_BINARY ""
#endif

namespace eodmc::cli {

namespace {

// What the viewer is made of, and how each file is served.
struct WebFile {
  const char* name;
  const char* type;
};
constexpr WebFile kWebFiles[] = {
    {"index.html", "text/html; charset=utf-8"}, {"viewer.js", "text/javascript"},
    {"viewer.css", "text/css"},                 {"orbit_view.js", "text/javascript"},
    {"eodm_wasm.js", "text/javascript"},
    {"eodm_wasm.wasm", "application/wasm"},
};

// The page's files, read as every file is (a regular file only: a FIFO put in --web-dir is
// refused, never waited on).
std::string slurp(const std::string& path) {
  const AlignedBytes bytes = readWholeFile(path);
  return std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size());
}

bool readable(const std::string& path) {
  const eodm::RegularFile file = eodm::openRegularFile(path);
  if (file.fd >= 0) ::close(file.fd);
  return file.fd >= 0;
}

// The folder of the running binary ("" when the system does not say): an installed eodmc finds
// its page from there, wherever the prefix was put or moved to, and without the build tree.
std::string binaryDir() {
  std::vector<char> buf(4096);
  const ssize_t n = readlink("/proc/self/exe", buf.data(), buf.size());
  if (n <= 0 || static_cast<size_t>(n) >= buf.size()) return "";
  const std::string exe(buf.data(), static_cast<size_t>(n));
  return exe.substr(0, exe.find_last_of('/'));
}

// Where the page may be, in order: the installed copy beside this binary, then the build tree's.
std::vector<std::string> defaultWebDirs() {
  std::vector<std::string> dirs;
  const std::string bin = binaryDir();
  if (!bin.empty() && *EODM_WEB_DIR_FROM_BINARY) dirs.push_back(bin + "/" + EODM_WEB_DIR_FROM_BINARY);
  if (*EODM_WEB_DIR) dirs.push_back(EODM_WEB_DIR);
  return dirs;
}

class ViewCommand : public Command {
 public:
  void addOptions(CLI::App& cmd) override {
    addInputFile(cmd, "map", path_, ".eodm map (or zstd-packed), or an atlas directory (the page loads the tiles its view needs)",
                 FileKind::MapOrAtlas)
        ->required();
    cmd.add_option("--port", port_, "the port on 127.0.0.1 (0: any free one)")->capture_default_str();
    cmd.add_option("--web-dir", webDir_,
                   "where the page and the WebAssembly module are (default: the installed share/eodm/web beside this "
                   "binary, else the build's web/, made by web/build.sh)");
    cmd.add_option("--points", pointCount_, "uniform points in the extent on which the query time is measured")
        ->check(CLI::Range(1000, 10000000))
        ->capture_default_str();
    addInputFile(cmd, "--robot", urdf_, "a spherized URDF to place in a 3D map and pose with joint sliders", FileKind::File);
    cmd.add_option("--base", base_,
                   "with --robot: the robot's base in the map, x,y,z[,roll,pitch,yaw] (map units, radians; default "
                   "the centre of the extent's floor, unrotated)")
        ->delimiter(',')
        ->expected(3, 6);
    cmd.add_option("--units-per-metre", unitsPerMetre_, "with --robot: map units per URDF metre (50 for 2 cm voxels)")
        ->capture_default_str();
    cmd.add_option("--max-page-memory", maxPageMemory_,
                   "with an atlas: the most of the page's WebAssembly memory its tiles may take at once (it loads "
                   "the tiles its view needs and unloads the least recently used), bytes or K/M/G, at most 1.5G")
        ->capture_default_str();
    proof_.addToCommand(cmd, "eodmc view");
  }

  int run() override {
    // The map or the atlas, checked before anything else is looked at; either lives as long as
    // the server, which serves views into it.
    std::unique_ptr<ViewedAtlas> atlas;
    AlignedBytes bytes;
    std::unique_ptr<MapProof::Proven> proven;
    if (isAtlasDirectory(path_)) {
      atlas = std::make_unique<ViewedAtlas>(path_, pageMemoryCap(), proof_);
    } else {
      bytes = proof_.read(path_);
      proven = std::make_unique<MapProof::Proven>(proof_.prove(bytes.data(), bytes.size(), path_));
    }
    const std::vector<std::string> dirs = webDir_.empty() ? defaultWebDirs() : std::vector<std::string>{webDir_};
    std::string dir, looked;
    for (const std::string& candidate : dirs) {
      if (readable(candidate + "/eodm_wasm.wasm")) {
        dir = candidate;
        break;
      }
      looked += (looked.empty() ? "'" : ", '") + candidate + "'";
    }
    if (dir.empty())
      throw std::runtime_error("the viewer's WebAssembly module is not built (looked in " +
                               (looked.empty() ? std::string("no folder") : looked) +
                               "): run `bash web/build.sh` (needs emscripten; Debian: emscripten)");
    for (const WebFile& f : kWebFiles) files_.push_back({f.name, f.type, slurp(dir + "/" + f.name), {}});
    if (atlas) {
      for (const AtlasFile& f : atlas->files()) files_.push_back({f.name, "application/octet-stream", {}, f.bytes});
      timeNatively(atlas->atlas(), atlas->firstView(), atlas->maxPageMemory());
      if (!urdf_.empty()) serveRobot(atlas->atlas());
    } else {
      files_.push_back({"map.eodm", "application/octet-stream",
                        std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size()), {}});
      double lo[3], hi[3];
      proven->map.extent(lo, hi);
      std::vector<double> extent(lo, lo + proven->map.dimension());
      extent.insert(extent.end(), hi, hi + proven->map.dimension());
      timeNatively(proven->map, extent, 0);
      if (!urdf_.empty()) serveRobot(proven->map);
    }

    LocalHttpServer server(port_);
    // The address first: scripts read the port from the first line.
    std::printf("eodmc view: %s at http://127.0.0.1:%u/ (Ctrl-C to stop)\n", path_.c_str(), unsigned{server.port()});
    std::printf("%s\n", atlas ? atlas->checked().c_str() : proven->checked.c_str());
    std::fflush(stdout);
    // files_ stays as it is from here on: the responses point into it. A path is only ever
    // compared with these names; none reaches the filesystem.
    server.serve([this](const std::string& path) -> std::optional<HttpResponse> {
      if (path.empty() || path[0] != '/') return std::nullopt;
      const std::string name = path == "/" ? "index.html" : path.substr(1);
      for (const Served& f : files_)
        if (f.name == name) return HttpResponse{f.type, f.view.data() ? f.view : std::string_view(f.body)};
      return std::nullopt;
    });
  }

 private:
  // A file's bytes: its own copy, or a view into the atlas's mappings.
  struct Served {
    std::string name, type, body;
    std::string_view view;
  };

  uint64_t pageMemoryCap() const {
    uint64_t cap = 0;
    try {
      cap = parseByteSize(maxPageMemory_);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error("--max-page-memory " + std::string(e.what()));
    }
    if (cap == 0 || cap > ViewedAtlas::kMaxPageMemory)
      throw std::runtime_error("--max-page-memory " + maxPageMemory_ + ": must be more than 0 and at most " +
                               formatBytes(ViewedAtlas::kMaxPageMemory) +
                               " (the page's WebAssembly memory grows to 2 GiB at most)");
    return cap;
  }

  // The points the page times (points.bin, little-endian doubles), uniform in the box the page
  // shows first (`view`: lo[d], hi[d]), and the native time of a batch distance() over them in
  // each metric, median of 5 (native.json), of a map or an atlas; an atlas's box and the cap on
  // its tiles' bytes in the page (`pageMemory`) too.
  template <class Source>
  void timeNatively(const Source& map, const std::vector<double>& view, uint64_t pageMemory) {
    const int d = map.dimension();
    std::mt19937_64 rng(1);
    std::vector<double> pts(static_cast<size_t>(pointCount_) * d), out(static_cast<size_t>(pointCount_));
    for (size_t i = 0; i < pts.size(); ++i)
      pts[i] = std::uniform_real_distribution<double>(view[i % d], view[d + i % d])(rng);
    auto nsPerPoint = [&](eodm::Metric metric) {
      std::vector<double> t;
      for (int k = 0; k < 5; ++k) {
        const auto start = std::chrono::steady_clock::now();
        map.distance(pts.data(), out.size(), out.data(), metric);
        t.push_back(std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - start).count() / out.size());
      }
      std::sort(t.begin(), t.end());
      return t[2];
    };
    std::string name;  // the file's or directory's name (city.atlas/ too), as a JSON string's contents
    const std::string path = path_.substr(0, std::max<size_t>(1, path_.find_last_not_of('/') + 1));
    for (const char c : path.substr(path.find_last_of('/') + 1))
      if (static_cast<unsigned char>(c) >= 0x20) name += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
    const bool atlas = std::is_same_v<Source, eodm::Atlas>;
    char figures[192];
    std::snprintf(figures, sizeof figures, "\"atlas\": %s, \"points\": %d, \"l1_ns\": %.3f, \"euclidean_ns\": %.3f",
                  atlas ? "true" : "false", pointCount_, nsPerPoint(eodm::Metric::L1), nsPerPoint(eodm::Metric::Euclidean));
    std::string json = "{\"map\": \"" + name + "\", " + figures;
    if (atlas) {
      json += ", \"page_memory\": " + std::to_string(pageMemory) + ", \"view\": [";
      for (size_t k = 0; k < view.size(); ++k) {
        char number[32];
        std::snprintf(number, sizeof number, "%.17g", view[k]);
        json += (k ? ", " : "") + std::string(number);
      }
      json += "]";
    }
    files_.push_back({"native.json", "application/json", json + "}\n", {}});
    files_.push_back({"points.bin", "application/octet-stream",
                      std::string(reinterpret_cast<const char*>(pts.data()), pts.size() * sizeof(double)), {}});
  }

  // robot.bin (RobotModel::toBytes, which the page's module poses) and robot.json (where it stands).
  template <class Source>
  void serveRobot(const Source& map) {
#ifdef EODMC_WITH_ROBOT
    if (map.dimension() != 3) throw std::runtime_error("--robot needs a 3D map; " + path_ + " is 2D");
    if (!(unitsPerMetre_ > 0)) throw std::runtime_error("--units-per-metre must be positive");
    const eodm::robot::RobotModel model = eodm::robot::RobotModel::load(urdf_);
    double lo[3], hi[3];
    map.extent(lo, hi);
    if (base_.empty()) base_ = {(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, lo[2]};
    if (base_.size() != 3 && base_.size() != 6)
      throw std::runtime_error("--base: expected x,y,z or x,y,z,roll,pitch,yaw, got " + std::to_string(base_.size()) +
                               " numbers");
    base_.resize(6, 0.0);  // unrotated unless roll, pitch and yaw are given
    char json[384];
    std::snprintf(json, sizeof json, "{\"base\": [%.17g, %.17g, %.17g, %.17g, %.17g, %.17g], \"units_per_metre\": %.17g}\n",
                  base_[0], base_[1], base_[2], base_[3], base_[4], base_[5], unitsPerMetre_);
    files_.push_back({"robot.json", "application/json", json, {}});
    files_.push_back({"robot.bin", "application/octet-stream", model.toBytes(), {}});
#else
    (void)map;
    throw std::runtime_error("--robot needs eodmc built with eodm::robot (urdfdom and Eigen)");
#endif
  }

  std::string path_;
  std::string urdf_;
  std::vector<double> base_;
  double unitsPerMetre_ = 1.0;
  uint16_t port_ = 8765;
  std::string webDir_;
  int pointCount_ = 100000;
  std::string maxPageMemory_ = "1G";  // ViewedAtlas::kDefaultPageMemory
  std::vector<Served> files_;
  MapProof proof_;
};

const Registration kView{"view", "Serve the interactive viewer of a map or an atlas on 127.0.0.1 (the runtime in WebAssembly)",
                         [] { return std::make_unique<ViewCommand>(); }};

}  // namespace

}  // namespace eodmc::cli
