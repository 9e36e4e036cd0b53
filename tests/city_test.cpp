// The synthetic city of maps/city/ (maps/README.md, "A synthetic city"): the same seed gives the
// same bytes and another seed other bytes; the header is one eodmc's PCD reader accepts and says
// what the data holds; and a 60 m x 60 m city built by `eodmc build --resolution 0.2` has its
// buildings' walls and roofs as obstacles, in every voxel they cross, and free streets.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "eodm/eodm.hpp"
#include "eodmc_runner.hpp"
#include "pcd_header.hpp"

#ifndef EODM_CITY_PATH
#error "EODM_CITY_PATH must name the eodm_city binary"
#endif

namespace {

using eodm::test::quote;
using eodm::test::RunResult;
using eodm::test::ScratchDir;
using eodm::test::slurpFile;

struct Box {
  double lo[3], hi[3];
  int floors = 0;
};

struct Layout {
  std::vector<Box> roads, buildings;
};

Layout readLayout(const std::string& path) {
  Layout l;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::string kind;
    s >> kind;
    Box b;
    if (kind == "road") {
      s >> b.lo[0] >> b.lo[1] >> b.hi[0] >> b.hi[1];
      l.roads.push_back(b);
    } else if (kind == "building") {
      s >> b.lo[0] >> b.lo[1] >> b.lo[2] >> b.hi[0] >> b.hi[1] >> b.hi[2] >> b.floors;
      l.buildings.push_back(b);
    }
    EXPECT_FALSE(s.fail()) << path << ": " << line;
  }
  return l;
}

RunResult city(const ScratchDir& dir, const std::string& args) {
  return dir.shell(quote(EODM_CITY_PATH) + " -q " + args);
}

TEST(City, SameSeedSameBytesOtherSeedOtherBytes) {
  ScratchDir dir;
  const std::string a = (dir / "a.pcd").string(), b = (dir / "b.pcd").string(), c = (dir / "c.pcd").string();
  ASSERT_EQ(city(dir, "--size 60 60 --seed 7 --spacing 0.2 -o " + quote(a) + " --layout " + quote(a + ".txt")).status, 0);
  ASSERT_EQ(city(dir, "--size 60 60 --seed 7 --spacing 0.2 -o " + quote(b) + " --layout " + quote(b + ".txt")).status, 0);
  ASSERT_EQ(city(dir, "--size 60 60 --seed 8 --spacing 0.2 -o " + quote(c)).status, 0);
  const std::string bytesA = slurpFile(a);
  EXPECT_GT(bytesA.size(), 100000u);
  EXPECT_TRUE(bytesA == slurpFile(b)) << "seed 7 twice gave different clouds";
  EXPECT_TRUE(slurpFile(a + ".txt") == slurpFile(b + ".txt")) << "seed 7 twice gave different layouts";
  EXPECT_FALSE(bytesA == slurpFile(c)) << "seeds 7 and 8 gave the same cloud";
}

TEST(City, HeaderIsAPcdTheReaderAccepts) {
  ScratchDir dir;
  const std::string path = (dir / "city.pcd").string();
  ASSERT_EQ(city(dir, "--size 50 70 --seed 3 --spacing 0.25 -o " + quote(path)).status, 0);
  std::ifstream in(path, std::ios::binary);
  const eodmc::PcdHeader h = eodmc::readPcdHeader(in, path);
  ASSERT_EQ(h.fields.size(), 3u);
  for (int a = 0; a < 3; ++a) {
    EXPECT_EQ(h.xyz[a], a);
    EXPECT_EQ(h.fields[a].type, 'F');
    EXPECT_EQ(h.fields[a].size, 4u);
    EXPECT_EQ(h.fields[a].count, 1u);
  }
  EXPECT_EQ(h.data, eodmc::PcdData::Binary);
  EXPECT_EQ(h.height, 1u);
  EXPECT_EQ(h.width, h.points);
  EXPECT_GT(h.points, 0u);
  EXPECT_EQ(h.dataOffset + 12 * h.points, std::filesystem::file_size(path)) << "POINTS does not match the data";
  const std::string text = slurpFile(path).substr(0, h.dataOffset);
  EXPECT_NE(text.find("\nVIEWPOINT 0 0 0 1 0 0 0\n"), std::string::npos) << text;
  // Every point inside the city's extent and under 40 m.
  in.seekg(static_cast<std::streamoff>(h.dataOffset));
  std::vector<float> xyz(3 * h.points);
  in.read(reinterpret_cast<char*>(xyz.data()), static_cast<std::streamsize>(xyz.size() * sizeof(float)));
  ASSERT_TRUE(in);
  for (size_t i = 0; i < h.points; ++i) {
    const float* p = &xyz[3 * i];
    ASSERT_TRUE(p[0] >= 0 && p[0] <= 50 && p[1] >= 0 && p[1] <= 70 && p[2] >= 0 && p[2] < 40)
        << "point " << i << ": " << p[0] << " " << p[1] << " " << p[2];
  }
}

TEST(City, BadArgumentsWriteNothing) {
  ScratchDir dir;
  const std::string out = (dir / "bad.pcd").string();
  for (const char* args : {"--size 10 60", "--size 60", "--spacing 0", "--seed -1", "--seed x", "--nope"}) {
    const RunResult r = city(dir, std::string(args) + " -o " + quote(out));
    EXPECT_NE(r.status, 0) << args;
    EXPECT_NE(r.err.find("eodm_city: error:"), std::string::npos) << args << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << args;
  }
  EXPECT_NE(city(dir, "--size 60 60").status, 0) << "no -o";
  size_t entries = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) entries += e.path().filename().string()[0] != '.';
  EXPECT_EQ(entries, 0u) << "a temporary was left behind";
}

TEST(City, BuildsAMapWithSolidBuildingsAndFreeStreets) {
  ScratchDir dir;
  const std::string cloud = (dir / "city.pcd").string(), layout = (dir / "city.txt").string();
  const std::string map = (dir / "city.eodm").string();
  ASSERT_EQ(city(dir, "--size 60 60 --seed 1 --spacing 0.1 -o " + quote(cloud) + " --layout " + quote(layout)).status, 0);
  const RunResult built = dir.eodmc("build " + quote(cloud) + " --resolution 0.2 -q -o " + quote(map));
  ASSERT_EQ(built.status, 0) << built.err;
  const Layout l = readLayout(layout);
  ASSERT_EQ(l.roads.size(), 4u);  // a road at each edge: one block
  ASSERT_FALSE(l.buildings.empty());
  const eodm::Map m = eodm::Map::open(map);
  const auto E = eodm::Metric::Euclidean;

  // Streets: along every road's middle line, 1.5 m up, a ball of 0.5 m is free (cars keep to
  // their lanes, trees and poles to the sidewalks).
  size_t street = 0;
  for (const Box& r : l.roads) {
    const bool alongX = r.hi[0] - r.lo[0] > r.hi[1] - r.lo[1];
    for (double t = 0.5; t < (alongX ? r.hi[0] : r.hi[1]); t += 0.5, ++street) {
      const double mid = alongX ? 0.5 * (r.lo[1] + r.hi[1]) : 0.5 * (r.lo[0] + r.hi[0]);
      const double p[3] = {alongX ? t : mid, alongX ? mid : t, 1.5};
      ASSERT_EQ(m.check(p, 0.5, E), eodm::Status::Free) << p[0] << " " << p[1] << " " << p[2];
      ASSERT_GE(m.distance(p, E), 0.5);
    }
  }
  EXPECT_GT(street, 400u);

  // Walls: in the solid metre at each end of every outer wall (windows and doors keep 1 m off a
  // wall's ends), a ball of 0.16 m around the wall's middle plane touches an obstacle at every
  // point from the ground to the roof: the 0.3 m wall's faces are sampled into every voxel they
  // cross, since 0.2 m is a multiple of the 0.1 m spacing.
  constexpr double kHalf = 0.15;
  size_t wall = 0;
  for (const Box& b : l.buildings) {
    for (int axis = 0; axis < 2; ++axis)      // the wall's normal: x (west, east), y (south, north)
      for (int side = 0; side < 2; ++side)    // low or high face of the footprint
        for (int end = 0; end < 2; ++end) {   // which end of the wall
          const int along = 1 - axis;
          const double across = side ? b.hi[axis] - kHalf : b.lo[axis] + kHalf;
          for (double s = 0.05; s < 0.95; s += 0.1)
            for (double z = b.lo[2] + 0.05; z < b.hi[2]; z += 0.1, ++wall) {
              double p[3];
              p[axis] = across;
              p[along] = end ? b.hi[along] - 2 * kHalf - s : b.lo[along] + 2 * kHalf + s;
              p[2] = z;
              ASSERT_EQ(m.check(p, kHalf + 0.01, E), eodm::Status::Collision)
                  << "in a wall of the building at " << b.lo[0] << " " << b.lo[1] << ": " << p[0] << " " << p[1]
                  << " " << p[2];
            }
        }
    // The roof: its top and the roof slab's underside, 0.2 m apart, leave no free voxel between.
    for (double x = b.lo[0] + 0.05; x < b.hi[0]; x += 0.5)
      for (double y = b.lo[1] + 0.05; y < b.hi[1]; y += 0.5) {
        const double p[3] = {x, y, b.hi[2] - 0.1};
        ASSERT_EQ(m.check(p, 0.11, E), eodm::Status::Collision) << "in the roof: " << x << " " << y;
      }
  }
  EXPECT_GT(wall, 1000u);
}

}  // namespace
