// The synthetic city of maps/city/ (maps/README.md, "A synthetic city"): the same seed gives the
// same bytes and another seed other bytes; the header is one eodmc's PCD reader accepts and says
// what the data holds; and a 60 m x 60 m city built by `eodmc build --resolution 0.2` has its
// buildings' walls and roofs as obstacles, in every voxel they cross, and free streets. Its
// OctoMap tree (--octomap) holds the cloud's voxels, no others, and builds the map the cloud
// builds.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>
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
  // The tree: a resolution is required, only with it; one the .bt header would round (it keeps
  // 6 digits); keys past OctoMap's 16 bits; a tree past --max-memory. Nothing written, the PCD
  // beside it neither.
  const std::string tree = (dir / "bad.bt").string();
  for (const char* args : {"--size 60 60 --octomap TREE", "--size 60 60 --resolution 0.1 -o OUT",
                           "--size 60 60 --max-memory 1G -o OUT", "--size 60 60 --octomap TREE --resolution 0",
                           "--size 60 60 --octomap TREE --resolution 0.1234567 -o OUT",
                           "--size 3300 60 --octomap TREE --resolution 0.1 -o OUT",
                           "--size 60 60 --octomap TREE --resolution 0.1 --max-memory 2X",
                           "--size 60 60 --octomap TREE --resolution 0.1 --max-memory 16M -o OUT --layout OUT.txt"}) {
    std::string a = args;
    for (size_t at; (at = a.find("TREE")) != std::string::npos;) a.replace(at, 4, quote(tree));
    for (size_t at; (at = a.find("OUT")) != std::string::npos;) a.replace(at, 3, quote(out));
    const RunResult r = city(dir, a);
    EXPECT_NE(r.status, 0) << args;
    EXPECT_NE(r.err.find("eodm_city: error:"), std::string::npos) << args << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(out) || std::filesystem::exists(tree)) << args;
  }
  EXPECT_NE(city(dir, "--size 60 60 --octomap " + quote(tree) + " --resolution 0.1 --max-memory 16M").err.find(
                "more than --max-memory"),
            std::string::npos);
  size_t entries = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) entries += e.path().filename().string()[0] != '.';
  EXPECT_EQ(entries, 0u) << "a temporary was left behind";
}

// OctoMap's 16-bit keys hold 32768 voxels each way from 0, and a point may lie on the city's
// reach itself, so the reach's voxel, floor(reach / resolution), must be under 32768: a city
// reaching 16384 m at 0.5 m (voxel 32768) is refused before anything is generated, along x or y;
// one reaching 16383.5 m (voxel 32767) is generated, and stopped here by a 1 MiB cap on its tree.
TEST(City, ACityWhoseReachIsVoxel32768IsRefusedForTheTree) {
  ScratchDir dir;
  const std::string tree = quote((dir / "city.bt").string());
  for (const char* size : {"16384 60", "60 16384"}) {
    const RunResult r = city(dir, std::string("--size ") + size + " --octomap " + tree + " --resolution 0.5 --max-memory 1M");
    EXPECT_NE(r.status, 0) << size;
    EXPECT_NE(r.err.find(std::string("the city reaches 16384 m from 0 along ") + (size[0] == '1' ? "x" : "y") +
                         ", past the 32768 voxels of 0.5 m"),
              std::string::npos)
        << size << ": " << r.err;
  }
  const RunResult r = city(dir, "--size 16383.5 60 --octomap " + tree + " --resolution 0.5 --max-memory 1M");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("more than --max-memory 1 MiB"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "city.bt"));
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

// The voxels, as OctoMap keys (floor(x / r) + 2^15 each, 16 bits an axis), sorted and unique.
using Keys = std::vector<uint64_t>;

uint64_t packKey(uint64_t x, uint64_t y, uint64_t z) { return x | y << 16 | z << 32; }

Keys cloudVoxels(const std::vector<float>& xyz, double r) {
  Keys keys;
  keys.reserve(xyz.size() / 3);
  for (size_t i = 0; i < xyz.size(); i += 3) {
    uint64_t k[3];
    for (int a = 0; a < 3; ++a) k[a] = static_cast<uint64_t>(std::floor(double{xyz[i + a]} / r) + 32768);
    keys.push_back(packKey(k[0], k[1], k[2]));
  }
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  return keys;
}

// Every voxel of the tree's occupied leaves (a pruned leaf stands for 2^(16 - depth) a side);
// `notOccupied` counts the leaves that are not.
Keys treeVoxels(const octomap::OcTree& tree, size_t& notOccupied) {
  Keys keys;
  notOccupied = 0;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) {
      ++notOccupied;
      continue;
    }
    const uint32_t size = 1u << (16 - it.getDepth());
    const octomap::OcTreeKey lo = it.getIndexKey();
    for (uint32_t z = 0; z < size; ++z)
      for (uint32_t y = 0; y < size; ++y)
        for (uint32_t x = 0; x < size; ++x) keys.push_back(packKey(lo[0] + x, lo[1] + y, lo[2] + z));
  }
  std::sort(keys.begin(), keys.end());
  return keys;
}

std::vector<float> readCloud(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  const eodmc::PcdHeader h = eodmc::readPcdHeader(in, path);
  in.seekg(static_cast<std::streamoff>(h.dataOffset));
  std::vector<float> xyz(3 * h.points);
  in.read(reinterpret_cast<char*>(xyz.data()), static_cast<std::streamsize>(xyz.size() * sizeof(float)));
  EXPECT_TRUE(in) << path;
  return xyz;
}

TEST(City, OctomapTreeHoldsTheCloudsVoxelsAndBuildsTheSameMap) {
  ScratchDir dir;
  const std::string cloud = (dir / "city.pcd").string();
  const std::vector<double> resolutions = {0.2, 0.1};  // multiples of the spacing
  for (const double r : resolutions) {
    const std::string tree = (dir / ("city-" + std::to_string(r) + ".bt")).string();
    // The cloud with the first tree, the second tree alone: one run is a function of the seed.
    const std::string pcd = r == resolutions.front() ? " -o " + quote(cloud) : std::string();
    const RunResult made = dir.shell(quote(EODM_CITY_PATH) + " --size 50 50 --seed 3 --spacing 0.1" + pcd +
                                     " --octomap " + quote(tree) + " --resolution " + std::to_string(r));
    ASSERT_EQ(made.status, 0) << made.err;
    const std::string summary = "octomap: resolution " + std::string(r == 0.2 ? "0.2" : "0.1") + " m, ";
    EXPECT_NE(made.err.find(summary), std::string::npos) << made.err;
    EXPECT_NE(made.err.find(", file " + std::to_string(std::filesystem::file_size(tree)) + " bytes\n"),
              std::string::npos) << made.err;
  }
  const std::vector<float> xyz = readCloud(cloud);

  for (const double r : resolutions) {
    SCOPED_TRACE("resolution " + std::to_string(r));
    const std::string tree = (dir / ("city-" + std::to_string(r) + ".bt")).string();
    // The tree's occupied voxels are the cloud's, as eodmc bins it; it has no free leaf (no ray
    // was cast) and is pruned (some leaf stands for more than one voxel).
    {
      octomap::OcTree t(0.1);
      ASSERT_TRUE(t.readBinary(tree)) << tree;
      EXPECT_EQ(t.getResolution(), r);
      size_t notOccupied = 0;
      const Keys fromTree = treeVoxels(t, notOccupied);
      const Keys fromCloud = cloudVoxels(xyz, r);
      EXPECT_EQ(notOccupied, 0u);
      EXPECT_GT(fromTree.size(), t.getNumLeafNodes()) << "not pruned";
      ASSERT_EQ(fromTree.size(), fromCloud.size());
      EXPECT_TRUE(fromTree == fromCloud) << "the tree's voxels are not the cloud's";
    }

    // eodmc frames the two alike but for the cube: a cloud's starts at its crop's corner (the
    // occupied voxels' bounding box and the 1-voxel margin), an OctoMap tree's at a multiple of
    // its largest occupied leaf below that corner, here a pruned leaf of 2^3 voxels, so that every
    // leaf is one node of the map (compiler/src/cloud_voxels.cpp, cloudFrame; octomap_reader.cpp,
    // cubeAround). Same extent, same obstacles and unknown space free in both, but an octree
    // shifted by a voxel: other bytes, the same answers.
    const std::string fromTree = (dir / "tree.eodm").string(), fromCloud = (dir / "cloud.eodm").string();
    const std::string rText = r == 0.2 ? "0.2" : "0.1";
    // 1 KiB a tree node is eodmc's estimate, not its use (under 300 MB here): not the machine's
    // memory to decide.
    const RunResult a = dir.eodmc("build " + quote(tree) + " -q --max-memory 4G -o " + quote(fromTree));
    ASSERT_EQ(a.status, 0) << a.err;
    const RunResult b =
        dir.eodmc("build " + quote(cloud) + " --resolution " + rText + " -q --max-memory 4G -o " + quote(fromCloud));
    ASSERT_EQ(b.status, 0) << b.err;
    const eodm::Map mt = eodm::Map::open(fromTree), mc = eodm::Map::open(fromCloud);
    EXPECT_EQ(mt.voxelSize(), mc.voxelSize());
    double lo[3], hi[3], loC[3], hiC[3];
    mt.extent(lo, hi);
    mc.extent(loC, hiC);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(lo[k], loC[k], 1e-9) << "axis " << k;
      EXPECT_NEAR(hi[k], hiC[k], 1e-9) << "axis " << k;
      lo[k] = std::max(lo[k], loC[k]);
      hi[k] = std::min(hi[k], hiC[k]);
    }

    // Uniform points in the extent (mostly open air) and points within 2 voxels of the surfaces.
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> unit(0, 1);
    size_t compared = 0;
    for (int i = 0; i < 40000; ++i) {
      double p[3];
      if (i % 2 == 0) {
        for (int k = 0; k < 3; ++k) p[k] = lo[k] + unit(rng) * (hi[k] - lo[k]);
      } else {
        const size_t at = 3 * static_cast<size_t>(unit(rng) * static_cast<double>(xyz.size() / 3));
        for (int k = 0; k < 3; ++k) p[k] = std::clamp(xyz[at + k] + (2 * unit(rng) - 1) * 2 * r, lo[k], hi[k] - 1e-9);
      }
      for (const eodm::Metric metric : {eodm::Metric::L1, eodm::Metric::Euclidean}) {
        const double dt = mt.distance(p, metric), dc = mc.distance(p, metric);
        ASSERT_LE(std::fabs(dt - dc), 1e-9 * std::max(std::fabs(dt), std::fabs(dc)))
            << (metric == eodm::Metric::L1 ? "L1" : "Euclidean") << " at " << p[0] << " " << p[1] << " " << p[2]
            << ": tree " << dt << ", cloud " << dc;
        ++compared;
      }
    }
    EXPECT_EQ(compared, 80000u);
  }
}

}  // namespace
