// 2D occupancy grids: MovingAI .map and ROS map_server maps, every shared file
// against an exact oracle in world units, the map_server rules, and bad input.
#include <gtest/gtest.h>
#include <png.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "eodm/eodm.hpp"
#include "eodm_builder.hpp"
#include "compiled_map.hpp"
#include "map_input.hpp"
#include "grid_input.hpp"
#include "eodmc/input_error.hpp"

namespace fs = std::filesystem;

namespace {

// Exact oracle: per row, the sorted blocked columns; the distance is the minimum over rows of
// the row's nearest blocked cell. O(height log width) a query, exact by construction.
class GridOracle {
 public:
  explicit GridOracle(const eodmc::OccupancyGrid& g) : g_(g), rows_(g.height) {
    for (int y = 0; y < g.height; ++y)
      for (int x = 0; x < g.width; ++x)
        if (g.blocked[static_cast<size_t>(y) * g.width + x]) rows_[y].push_back(x);
  }

  // World-unit L1 distance from (wx, wy) to the nearest blocked cell.
  double distance(double wx, double wy) const {
    const double px = (wx - g_.origin[0]) / g_.resolution, py = (wy - g_.origin[1]) / g_.resolution;
    double best = std::numeric_limits<double>::infinity();
    for (int y = 0; y < g_.height; ++y) {
      const double dy = std::max({0.0, y - py, py - (y + 1)});
      if (dy >= best || rows_[y].empty()) continue;
      const auto& r = rows_[y];
      auto it = std::lower_bound(r.begin(), r.end(), static_cast<int>(std::floor(px)));
      for (auto c : {it, it == r.begin() ? it : it - 1}) {
        if (c == r.end()) continue;
        const double dx = std::max({0.0, *c - px, px - (*c + 1)});
        best = std::min(best, dx + dy);
      }
    }
    return best * g_.resolution;
  }

 private:
  const eodmc::OccupancyGrid& g_;
  std::vector<std::vector<int>> rows_;
};

void checkGrid(const eodmc::OccupancyGrid& grid, const std::string& what, int queries) {
  const GridOracle oracle(grid);
  const eodmc::AlignedBytes bytes = eodmc::serialize(eodmc::buildEodm(eodmc::gridToNodeList(grid)));
  const eodm::Map map = eodm::Map::view(bytes.data(), bytes.size());
  std::mt19937 rng(11);
  const double w = grid.width * grid.resolution, h = grid.height * grid.resolution;
  std::uniform_real_distribution<double> ux(0, w), uy(0, h);
  int failures = 0;
  for (int i = 0; i < queries; ++i) {
    double p[2] = {grid.origin[0] + ux(rng), grid.origin[1] + uy(rng)};
    if (i % 3 == 1) {  // on cell corners and edges
      p[0] = grid.origin[0] + std::floor((p[0] - grid.origin[0]) / grid.resolution) * grid.resolution;
      if (i % 2) p[1] = grid.origin[1] + std::floor((p[1] - grid.origin[1]) / grid.resolution) * grid.resolution;
    }
    const double expect = oracle.distance(p[0], p[1]), got = map.distance(p);
    const bool ok = std::isinf(expect) ? got == expect : std::fabs(got - expect) <= 1e-9 * std::max(1.0, expect);
    if (!ok && ++failures <= 5)
      ADD_FAILURE() << what << ": distance at (" << p[0] << ", " << p[1] << ") = " << got << ", oracle " << expect;
  }
  EXPECT_EQ(failures, 0) << what;
}

std::string sharedDir() { return EODM_SHARED_DIR; }

TEST(Grids, EverySharedMovingAiMapMatchesTheOracle) {
  const fs::path dir = sharedDir() + "/maps/movingai";
  if (!fs::exists(dir)) GTEST_SKIP() << dir << " is absent: shared maps not available";
  int maps = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".map") continue;
    const eodmc::OccupancyGrid g = eodmc::readMovingAiMap(e.path().string());
    checkGrid(g, e.path().filename().string(), 2000);
    ++maps;
  }
  EXPECT_GT(maps, 10);
}

TEST(Grids, EverySharedRosMapMatchesTheOracle) {
  const fs::path dir = sharedDir() + "/maps/ros";
  if (!fs::exists(dir)) GTEST_SKIP() << dir << " is absent: shared maps not available";
  int maps = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".yaml") continue;
    for (bool unknownBlocked : {false, true}) {
      const eodmc::OccupancyGrid g = eodmc::readRosMap(e.path().string(), unknownBlocked);
      checkGrid(g, e.path().filename().string() + (unknownBlocked ? " (unknown occupied)" : ""), 2000);
    }
    ++maps;
  }
  EXPECT_GT(maps, 3);
}

class GridFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("eodm_grid_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name, std::ios::binary) << text;
    return (dir_ / name).string();
  }
  static std::string errorOf(const std::function<void()>& f) {
    try {
      f();
    } catch (const eodmc::InputError& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
};

TEST_F(GridFiles, MovingAiRulesCrlfAndMissingFinalNewline) {
  const std::string path = write("m.map", "type octile\r\nheight 3\r\nwidth 4\r\nmap\r\n.@..\r\nT.GS\r\n..OW");
  const eodmc::OccupancyGrid g = eodmc::readMovingAiMap(path);
  ASSERT_EQ(g.width, 4);
  ASSERT_EQ(g.height, 3);
  const std::vector<uint8_t> expect = {0, 1, 0, 0, 1, 0, 0, 0, 0, 0, 1, 1};
  EXPECT_EQ(g.blocked, expect);
  checkGrid(g, "tiny", 500);
}

TEST_F(GridFiles, MovingAiErrorsNameFileAndLine) {
  EXPECT_NE(errorOf([&] { eodmc::readMovingAiMap(write("short.map", "type octile\nheight 2\nwidth 4\nmap\n....\n..\n")); })
                .find("short.map:6: row has 2 cells"),
            std::string::npos);
  // A row wider than the header says is an error too, not silently cut.
  EXPECT_NE(errorOf([&] { eodmc::readMovingAiMap(write("wide.map", "type octile\nheight 2\nwidth 2\nmap\n..\n...\n")); })
                .find("wide.map:6: row has 3 cells, the header says 2"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { eodmc::readMovingAiMap(write("few.map", "type octile\nheight 3\nwidth 2\nmap\n..\n")); })
                .find("the map has 1 rows"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { eodmc::readMovingAiMap(write("bad.map", "type octile\nheight 1\nwidth 2\nmap\n.x\n")); })
                .find("bad.map:5: unknown terrain 'x'"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { eodmc::readMovingAiMap(write("none.map", "hello\n")); }).find("none.map:1"),
            std::string::npos);
}

TEST_F(GridFiles, RosTrinaryRuleNegateOriginAndUnknown) {
  // 3x2 PGM, top row first: 0 (black: occupied), 254 (free), 205 (unknown) / 255, 100, 0.
  std::string pgm = "P5\n# a comment\n3 2\n255\n";
  for (int v : {0, 254, 205, 255, 100, 0}) pgm.push_back(static_cast<char>(v));
  write("m.pgm", pgm);
  const std::string yaml =
      write("m.yaml", "image: m.pgm\nresolution: 0.5\norigin: [-1.0, 2.0, 0.0]\nnegate: 0\n"
                      "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  const eodmc::OccupancyGrid g = eodmc::readRosMap(yaml, false);
  // Row 0 of the image is the world's top row (y = 1). p = (255 - v) / 255: 0 -> 1.0 occupied,
  // 254 -> free, 205 -> 0.196 unknown, 100 -> 0.61 unknown, 0 -> occupied.
  const std::vector<uint8_t> expect = {0, 0, 1, /* y = 0 */ 1, 0, 0 /* y = 1 */};
  EXPECT_EQ(g.blocked, expect);
  EXPECT_EQ(g.unknownCells, 2u);
  EXPECT_EQ(g.origin[0], -1.0);
  EXPECT_EQ(g.resolution, 0.5);
  const eodmc::OccupancyGrid u = eodmc::readRosMap(yaml, true);
  EXPECT_EQ(u.blocked, (std::vector<uint8_t>{0, 1, 1, 1, 0, 1}));
  checkGrid(g, "ros tiny", 500);
  const std::string negated = write("n.yaml", "image: m.pgm\nresolution: 1\norigin: [0, 0, 0]\nnegate: 1\n");
  EXPECT_EQ(eodmc::readRosMap(negated, false).blocked, (std::vector<uint8_t>{1, 0, 0, 0, 1, 1}));
}

// With unknown space occupied, what lies beyond a ROS map's image is unknown too: the padding is
// black, and inside the image the border counts as an obstacle. With unknown space free it does
// not. Points beyond the image are outside either way.
TEST_F(GridFiles, RosUnknownOccupiedBlackensThePadding) {
  // 5x3, all free but one occupied cell (top row first).
  std::string pgm = "P5\n5 3\n255\n";
  for (int i = 0; i < 15; ++i) pgm.push_back(static_cast<char>(i == 6 ? 0 : 254));
  write("pad.pgm", pgm);
  const std::string yaml = write("pad.yaml", "image: pad.pgm\nresolution: 0.5\norigin: [-1.0, 2.0, 0.0]\n");
  for (const bool unknownBlocked : {false, true}) {
    SCOPED_TRACE(unknownBlocked ? "unknown occupied" : "unknown free");
    eodmc::CompileOptions options;
    if (unknownBlocked) options.occupancy.unknown = eodmc::UnknownSpace::Occupied;
    const eodmc::MapInput in = eodmc::readMapInput(yaml, eodmc::InputFormat::RosMap, options);
    const eodmc::AlignedBytes bytes = eodmc::serialize(eodmc::buildEodm(in.list));
    const eodm::Map map = eodm::Map::view(bytes.data(), bytes.size());
    // The oracle's grid: the whole 8x8 world, the image in its corner, the rest blocked or not.
    const eodmc::OccupancyGrid image = eodmc::readRosMap(yaml, unknownBlocked);
    eodmc::OccupancyGrid world = image;
    world.width = world.height = 8;
    world.blocked.assign(64, unknownBlocked ? 1 : 0);
    for (int y = 0; y < image.height; ++y)
      for (int x = 0; x < image.width; ++x) world.blocked[y * 8 + x] = image.blocked[y * image.width + x];
    const GridOracle oracle(world);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> ux(-1.0, 1.5), uy(2.0, 3.5);
    for (int i = 0; i < 400; ++i) {
      const double p[2] = {i % 5 == 0 ? 1.5 : ux(rng), i % 7 == 0 ? 3.5 : uy(rng)};  // the border too
      ASSERT_NEAR(map.distance(p), oracle.distance(p[0], p[1]), 1e-12) << p[0] << " " << p[1];
    }
    const double beyond[2] = {1.75, 2.25};
    EXPECT_EQ(map.check(beyond, 0.1), eodm::Status::Outside);
  }
}

TEST_F(GridFiles, RosPngImages) {
  // A 2x2 gray PNG written with libpng: black, white / white, black.
  const std::string path = (dir_ / "m.png").string();
  FILE* f = std::fopen(path.c_str(), "wb");
  ASSERT_NE(f, nullptr);
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  png_init_io(png, f);
  png_set_IHDR(png, info, 2, 2, 8, PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  png_byte rows[2][2] = {{0, 255}, {255, 0}};
  for (auto& r : rows) png_write_row(png, r);
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  std::fclose(f);
  const std::string yaml = write("p.yaml", "image: m.png\nresolution: 1\norigin: [0, 0, 0]\n");
  EXPECT_EQ(eodmc::readRosMap(yaml, false).blocked, (std::vector<uint8_t>{0, 1, 1, 0}));
}

TEST_F(GridFiles, RosErrors) {
  EXPECT_NE(errorOf([&] { eodmc::readRosMap(write("a.yaml", "image: nothere.pgm\nresolution: 1\norigin: [0,0,0]\n"), false); })
                .find("does not exist"),
            std::string::npos);
  write("text.pgm", "hello, not an image");
  EXPECT_NE(errorOf([&] { eodmc::readRosMap(write("b.yaml", "image: text.pgm\nresolution: 1\norigin: [0,0,0]\n"), false); })
                .find("neither PGM nor PNG"),
            std::string::npos);
  write("cut.pgm", "P5\n4 4\n255\nab");
  EXPECT_NE(errorOf([&] { eodmc::readRosMap(write("c.yaml", "image: cut.pgm\nresolution: 1\norigin: [0,0,0]\n"), false); })
                .find("truncated"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { eodmc::readRosMap(write("d.yaml", "image: cut.pgm\norigin: [0,0,0]\n"), false); })
                .find("resolution"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { eodmc::readRosMap(write("e.yaml", "image: cut.pgm\nresolution: x\n"), false); })
                .find("e.yaml:2: resolution 'x' is not a decimal number"),
            std::string::npos);
}

}  // namespace
