// Point clouds in (docs/cli.md, "Point cloud input"): PCD v0.7 clouds written here in each
// encoding build byte-identical maps; the maps answer exactly as a brute-force oracle over the
// voxels the test bins the points into itself (and, with --free-space rays, over the voxels no
// ray crosses, by an exact segment-box test); and the real FAST-LIO map of
// ../shared/maps/pointclouds/ does the same, in all three encodings.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "eodm/atlas.hpp"
#include "eodm/eodm.hpp"
#include "eodmc/atlas_builder.hpp"
#include "eodmc/eodmc.hpp"
#include "option_table.hpp"
#include "oracle.hpp"
#include "pcd_writer.hpp"

#ifndef EODM_SHARED_DIR
#error "EODM_SHARED_DIR must name the shared data directory (it may be absent)"
#endif

namespace {

namespace fs = std::filesystem;
using eodm::test::Oracle;
using eodm::test::OracleBox;
using eodm::test::PcdCloud;
using Voxel = std::array<int64_t, 3>;

constexpr double kTolerance = 1e-9;

class PcdInput : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("eodm_pcd_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& bytes) const {
    const std::string path = (dir_ / name).string();
    std::ofstream(path, std::ios::binary) << bytes;
    return path;
  }

  // The cloud in each encoding, compiled: the three maps' bytes.
  std::array<std::string, 3> compileEach(const PcdCloud& cloud, const eodmc::CompileOptions& options,
                                         const std::string& name = "cloud") const {
    const std::string files[3] = {write(name + "-ascii.pcd", eodm::test::pcdAscii(cloud)),
                                  write(name + "-binary.pcd", eodm::test::pcdBinary(cloud)),
                                  write(name + "-compressed.pcd", eodm::test::pcdCompressed(cloud))};
    std::array<std::string, 3> maps;
    for (int i = 0; i < 3; ++i) {
      const eodmc::AlignedBytes b = eodmc::compile(files[i], options);
      maps[i] = std::string(reinterpret_cast<const char*>(b.data()), b.size());
    }
    return maps;
  }

  fs::path dir_;
};

// A cloud's x, y, z as the file holds them (floats widened, or doubles).
std::vector<std::array<double, 3>> coordinatesOf(const PcdCloud& c) {
  std::vector<std::array<double, 3>> out;
  const int record = c.recordBytes();
  int offset[3] = {0, 0, 0}, size[3] = {4, 4, 4};
  for (int a = 0; a < 3; ++a) {
    int at = 0;
    for (const eodm::test::PcdFieldSpec& f : c.fields) {
      if (f.name == std::string(1, "xyz"[a])) offset[a] = at, size[a] = f.size;
      at += f.bytes();
    }
  }
  for (uint64_t i = 0; i < c.points(); ++i) {
    std::array<double, 3> p{};
    for (int a = 0; a < 3; ++a) {
      const unsigned char* b = c.records.data() + i * record + offset[a];
      if (size[a] == 4) {
        float f;
        std::memcpy(&f, b, 4);
        p[a] = f;
      } else {
        std::memcpy(&p[a], b, 8);
      }
    }
    out.push_back(p);
  }
  return out;
}

// The test's own binning: voxel k along an axis is [k r, (k+1) r); points with a NaN skipped.
std::map<Voxel, uint64_t> binned(const std::vector<std::array<double, 3>>& points, double r) {
  std::map<Voxel, uint64_t> counts;
  for (const std::array<double, 3>& p : points) {
    if (std::isnan(p[0]) || std::isnan(p[1]) || std::isnan(p[2])) continue;
    Voxel v;
    for (int a = 0; a < 3; ++a) v[a] = static_cast<int64_t>(std::floor(p[a] / r));
    ++counts[v];
  }
  return counts;
}

struct Crop {
  Voxel lo, hi;  // [lo, hi)
};

Crop cropOf(const std::vector<Voxel>& voxels, int64_t margin) {
  Crop c{voxels.front(), voxels.front()};
  for (const Voxel& v : voxels)
    for (int a = 0; a < 3; ++a) c.lo[a] = std::min(c.lo[a], v[a]), c.hi[a] = std::max(c.hi[a], v[a]);
  for (int a = 0; a < 3; ++a) c.lo[a] -= margin, c.hi[a] += 1 + margin;
  return c;
}

OracleBox voxelBox(const Voxel& v, const double* origin, const Voxel& corner, double r) {
  OracleBox b{};
  for (int a = 0; a < 3; ++a) {
    b.lo[a] = origin[a] + static_cast<double>(v[a] - corner[a]) * r;
    b.hi[a] = b.lo[a] + r;
  }
  return b;
}

// Random points in the crop, in world units, half of them within a voxel or two of an obstacle.
std::vector<std::array<double, 3>> queryPoints(const Crop& crop, double r, const std::vector<Voxel>& near, size_t n,
                                               std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<std::array<double, 3>> q;
  for (size_t i = 0; i < n; ++i) {
    std::array<double, 3> p{};
    if (i % 2 == 0 || near.empty()) {
      for (int a = 0; a < 3; ++a) p[a] = (crop.lo[a] + u(rng) * static_cast<double>(crop.hi[a] - crop.lo[a])) * r;
    } else {
      const Voxel& v = near[rng() % near.size()];
      for (int a = 0; a < 3; ++a)
        p[a] = std::clamp((static_cast<double>(v[a]) + 0.5 + (u(rng) - 0.5) * 4) * r, crop.lo[a] * r,
                          crop.hi[a] * r - 1e-9);
    }
    q.push_back(p);
  }
  return q;
}

void expectAnswersAsTheOracle(const eodm::Map& map, const Oracle& oracle, const std::vector<std::array<double, 3>>& q) {
  for (const std::array<double, 3>& p : q) {
    const double l1 = oracle.distance(p.data()), l2 = oracle.euclidean(p.data());
    ASSERT_NEAR(map.distance(p.data()), l1, kTolerance * (1 + l1)) << p[0] << " " << p[1] << " " << p[2];
    ASSERT_NEAR(map.distance(p.data(), eodm::Metric::Euclidean), l2, kTolerance * (1 + l2))
        << p[0] << " " << p[1] << " " << p[2];
    // Contact counts as a collision; at exactly the distance, world units round either way (as
    // in exactness_test.cpp), so the radii are a hair either side of it.
    const double d = map.distance(p.data());
    ASSERT_TRUE(map.collides(p.data(), d * (1 + kTolerance) + 1e-300));
    if (d > 0) {
      ASSERT_FALSE(map.collides(p.data(), d * (1 - kTolerance)));
    }
  }
}

// Clusters and scattered points in a 3 m box around (1, -2, 0.5), a NaN point now and then.
std::vector<std::array<double, 3>> randomCloud(size_t n, std::mt19937& rng) {
  std::normal_distribution<double> spread(0, 0.15);
  std::uniform_real_distribution<double> box(-1.5, 1.5);
  std::vector<std::array<double, 3>> centres;
  for (int i = 0; i < 6; ++i) centres.push_back({1 + box(rng), -2 + box(rng), 0.5 + box(rng)});
  std::vector<std::array<double, 3>> points;
  for (size_t i = 0; i < n; ++i) {
    if (i % 97 == 13) {
      points.push_back({NAN, 0.0, 1.0});
      continue;
    }
    std::array<double, 3> p;
    if (i % 5 == 0) {
      p = {1 + box(rng), -2 + box(rng), 0.5 + box(rng)};
    } else {
      const std::array<double, 3>& c = centres[i % centres.size()];
      p = {c[0] + spread(rng), c[1] + spread(rng), c[2] + spread(rng)};
    }
    points.push_back(p);
  }
  return points;
}

eodmc::CompileOptions at(double resolution) {
  eodmc::CompileOptions o;
  o.resolution = resolution;
  o.build.threads = 1;
  return o;
}

TEST_F(PcdInput, TheThreeEncodingsBuildTheSameMap) {
  std::mt19937 rng(7);
  const std::vector<std::array<double, 3>> points = randomCloud(1600, rng);
  eodmc::CompileOptions minPoints = at(0.1);
  eodmc::findOption("min-points")->set(minPoints, uint64_t{3});  // as eodmc build and eodm.build set it
  eodmc::CompileOptions rays = at(0.1);
  rays.pointCloud.freeSpace = eodmc::FreeSpace::Rays;
  rays.pointCloud.sensorOrigin = std::array<double, 3>{1.03, -1.97, 0.52};
  rays.occupancy.unknown = eodmc::UnknownSpace::Occupied;
  eodmc::CompileOptions cropped = rays;
  cropped.occupancy.bbox = std::array<double, 6>{0, -3, 0, 2, -1, 1.5};
  for (const int size : {4, 8})
    for (const uint64_t height : {uint64_t{1}, uint64_t{8}}) {  // unorganized and organized
      const PcdCloud cloud = eodm::test::xyzCloud(points, size, height);
      for (const eodmc::CompileOptions& options : {at(0.1), minPoints, rays, cropped}) {
        SCOPED_TRACE("F" + std::to_string(size) + ", HEIGHT " + std::to_string(height));
        const std::array<std::string, 3> maps = compileEach(cloud, options);
        EXPECT_GT(maps[0].size(), 512u);
        EXPECT_EQ(maps[0], maps[1]) << "ascii and binary differ";
        EXPECT_EQ(maps[1], maps[2]) << "binary and binary_compressed differ";
      }
    }
}

TEST_F(PcdInput, AnswersAsTheOracleOverItsVoxels) {
  std::mt19937 rng(11);
  const std::vector<std::array<double, 3>> points = randomCloud(3000, rng);
  for (const uint32_t minPoints : {1u, 4u}) {
    SCOPED_TRACE("--min-points " + std::to_string(minPoints));
    eodmc::CompileOptions options = at(0.05);
    options.pointCloud.minPoints = minPoints;
    const PcdCloud cloud = eodm::test::xyzCloud(points);
    const std::string path = write("oracle.pcd", eodm::test::pcdBinary(cloud));
    const eodmc::AlignedBytes bytes = eodmc::compile(path, options);
    const eodm::Map map = eodm::Map::view(bytes.data(), bytes.size());

    std::vector<Voxel> occupied;
    for (const auto& [v, n] : binned(coordinatesOf(cloud), 0.05))
      if (n >= minPoints) occupied.push_back(v);
    const Crop crop = cropOf(occupied, 1);
    Oracle oracle;
    oracle.d = 3;
    for (const Voxel& v : occupied) oracle.boxes.push_back(voxelBox(v, map.origin(), crop.lo, 0.05));
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(map.origin()[a], crop.lo[a] * 0.05, 1e-12);
    expectAnswersAsTheOracle(map, oracle, queryPoints(crop, 0.05, occupied, 400, rng));
    // Beyond the crop the map answers outside.
    const double beyond[3] = {(crop.hi[0] + 0.5) * 0.05, (crop.lo[1] + 1) * 0.05, (crop.lo[2] + 1) * 0.05};
    EXPECT_TRUE(std::isnan(map.distance(beyond)));
  }
}

// Whether the segment from a to b meets the open unit cube at `v` (voxel coordinates): the
// exact slab test.
bool segmentCrosses(const double* a, const double* b, const Voxel& v) {
  double t0 = 0, t1 = 1;
  for (int k = 0; k < 3; ++k) {
    const double d = b[k] - a[k], lo = static_cast<double>(v[k]), hi = lo + 1;
    if (d == 0) {
      if (!(a[k] > lo && a[k] < hi)) return false;
      continue;
    }
    double s0 = (lo - a[k]) / d, s1 = (hi - a[k]) / d;
    if (s0 > s1) std::swap(s0, s1);
    t0 = std::max(t0, s0), t1 = std::min(t1, s1);
  }
  return t0 < t1;
}

TEST_F(PcdInput, RaysFreeTheVoxelsTheyCross) {
  // Points on the walls, floor and ceiling of a 2 m room, a few in the middle; the sensor inside.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0, 1.6);
  std::vector<std::array<double, 3>> points;
  for (int i = 0; i < 240; ++i) {
    const double s = u(rng), t = u(rng);
    switch (i % 6) {
      case 0: points.push_back({0.01, s, t}); break;
      case 1: points.push_back({1.59, s, t}); break;
      case 2: points.push_back({s, 0.01, t}); break;
      case 3: points.push_back({s, t, 1.59}); break;
      case 4: points.push_back({s, t, 0.01}); break;
      default: points.push_back({0.4 + s / 4, 0.9 + t / 4, 0.3 + s / 5}); break;
    }
  }
  const double r = 0.1;
  const double sensor[3] = {0.8137, 0.7529, 0.6871};
  PcdCloud cloud = eodm::test::xyzCloud(points);
  cloud.viewpoint = "0.8137 0.7529 0.6871 1 0 0 0";  // the rays start at the VIEWPOINT
  eodmc::CompileOptions options = at(r);
  options.pointCloud.freeSpace = eodmc::FreeSpace::Rays;
  options.occupancy.unknown = eodmc::UnknownSpace::Occupied;
  const std::string path = write("room.pcd", eodm::test::pcdCompressed(cloud));
  const eodmc::AlignedBytes bytes = eodmc::compile(path, options);
  const eodm::Map map = eodm::Map::view(bytes.data(), bytes.size());

  const std::map<Voxel, uint64_t> counts = binned(coordinatesOf(cloud), r);
  std::vector<Voxel> occupied;
  for (const auto& entry : counts) occupied.push_back(entry.first);
  std::vector<Voxel> withSensor = occupied;
  withSensor.push_back({static_cast<int64_t>(std::floor(sensor[0] / r)), static_cast<int64_t>(std::floor(sensor[1] / r)),
                        static_cast<int64_t>(std::floor(sensor[2] / r))});
  const Crop crop = cropOf(withSensor, 1);
  int64_t edge = 2;
  while (edge < std::max({crop.hi[0] - crop.lo[0], crop.hi[1] - crop.lo[1], crop.hi[2] - crop.lo[2]})) edge *= 2;
  ASSERT_EQ(map.levels(), static_cast<int>(std::log2(edge)));

  // Free: crossed by a ray to another voxel's centre, and not occupied; every other voxel of the
  // cube is black.
  std::set<Voxel> free;
  double from[3];
  for (int a = 0; a < 3; ++a) from[a] = sensor[a] / r - static_cast<double>(crop.lo[a]);
  for (const Voxel& end : occupied) {
    double to[3];
    for (int a = 0; a < 3; ++a) to[a] = static_cast<double>(end[a] - crop.lo[a]) + 0.5;
    for (int64_t x = 0; x < edge; ++x)
      for (int64_t y = 0; y < edge; ++y)
        for (int64_t z = 0; z < edge; ++z) {
          const Voxel v = {x, y, z};
          const Voxel absolute = {x + crop.lo[0], y + crop.lo[1], z + crop.lo[2]};
          if (absolute != end && !counts.count(absolute) && segmentCrosses(from, to, v)) free.insert(v);
        }
  }
  ASSERT_GT(free.size(), 500u);
  Oracle oracle;
  oracle.d = 3;
  const Voxel zero = {0, 0, 0};
  for (int64_t x = 0; x < edge; ++x)
    for (int64_t y = 0; y < edge; ++y)
      for (int64_t z = 0; z < edge; ++z)
        if (!free.count({x, y, z})) oracle.boxes.push_back(voxelBox({x, y, z}, map.origin(), zero, r));
  expectAnswersAsTheOracle(map, oracle, queryPoints(crop, r, occupied, 300, rng));
}

// An atlas of a cloud (what `eodmc atlas build cloud.pcd` makes, reading it through the same
// front door) answers as the cloud's single map, with rays and unknown space occupied too.
TEST_F(PcdInput, AnAtlasOfACloudAnswersAsItsMap) {
  std::mt19937 rng(21);
  const std::vector<std::array<double, 3>> points = randomCloud(1200, rng);
  const std::string path = write("atlas.pcd", eodm::test::pcdCompressed(eodm::test::xyzCloud(points)));
  eodmc::CompileOptions rays = at(0.1);
  rays.pointCloud.freeSpace = eodmc::FreeSpace::Rays;
  rays.occupancy.unknown = eodmc::UnknownSpace::Occupied;
  int run = 0;
  for (const eodmc::CompileOptions& options : {at(0.1), rays}) {
    SCOPED_TRACE(run);
    const eodmc::AlignedBytes bytes = eodmc::compile(path, options);
    const eodm::Map map = eodm::Map::view(bytes.data(), bytes.size());
    eodmc::AtlasBuildOptions cut;
    cut.tileLevels = 3;
    cut.halo = 2;
    cut.build.threads = 1;
    const std::string dir = (dir_ / ("atlas" + std::to_string(run++))).string();
    eodmc::buildAtlas(eodmc::readSource(path, options), dir, cut);
    const eodm::Atlas atlas = eodm::Atlas::open(dir);
    double lo[3], hi[3];
    map.extent(lo, hi);
    std::uniform_real_distribution<double> u(0, 1);
    for (int i = 0; i < 300; ++i) {
      double p[3];
      for (int a = 0; a < 3; ++a) p[a] = lo[a] + u(rng) * (hi[a] - lo[a]);
      const double d = map.distance(p);
      ASSERT_NEAR(atlas.distance(p), d, kTolerance * (1 + d)) << p[0] << " " << p[1] << " " << p[2];
    }
  }
}

// Found by pcd_fuzzer (a VIEWPOINT of 4.2e+73 in a cloud built without rays, converted to a
// voxel index: undefined, UBSan's float-cast-overflow): the VIEWPOINT is only the rays' origin,
// so a far one matters only to rays, which refuse it. Under scripts/sanitize.sh the first build
// would report the conversion.
TEST_F(PcdInput, AFarViewpointMattersOnlyToRays) {
  PcdCloud cloud = eodm::test::xyzCloud({{0, 0, 0}, {1, 1, 1}});
  cloud.viewpoint = "4.2e+73 0 0 1 0 0 0";
  const std::string path = write("far-viewpoint.pcd", eodm::test::pcdAscii(cloud));
  EXPECT_GT(eodmc::compile(path, at(0.5)).size(), 512u);
  eodmc::CompileOptions rays = at(0.5);
  rays.pointCloud.freeSpace = eodmc::FreeSpace::Rays;
  rays.occupancy.unknown = eodmc::UnknownSpace::Occupied;
  try {
    eodmc::compile(path, rays);
    ADD_FAILURE() << "built";
  } catch (const eodmc::InputError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": the VIEWPOINT lies beyond 2^40 voxels of the resolution from 0");
  }
}

// The reader's own bounds, below the measured cap that eodmc build adds: the distinct voxels are
// counted against --max-memory as they are binned (and, with rays, the voxels crossed), and a
// binary_compressed block is refused before its buffers are allocated.
TEST_F(PcdInput, MemoryStaysWithinMaxMemory) {
  std::vector<std::array<double, 3>> points;
  for (int i = 0; i < 20000; ++i) points.push_back({0.5 * (i % 100), 0.5 * (i / 100), 0});
  const PcdCloud cloud = eodm::test::xyzCloud(points);
  auto refusal = [&](const std::string& path, eodmc::CompileOptions options, uint64_t maxMemory) {
    options.maxMemory = maxMemory;
    try {
      eodmc::compile(path, options);
    } catch (const eodmc::InputError& e) {
      return std::string(e.what());
    }
    return std::string("built");
  };
  const std::string binary = write("many.pcd", eodm::test::pcdBinary(cloud));
  EXPECT_EQ(refusal(binary, at(0.5), 256 << 10),
            binary + ": the cloud fills more than 4096 voxels, which at ~64 bytes each need more than --max-memory "
                     "256.0 KiB; give --bbox, a coarser --resolution or a larger --max-memory");
  const std::string compressed = write("many-compressed.pcd", eodm::test::pcdCompressed(cloud));
  EXPECT_NE(refusal(compressed, at(0.5), 64 << 10).find("needs both at once"), std::string::npos);
  eodmc::CompileOptions rays = at(0.5);
  rays.pointCloud.freeSpace = eodmc::FreeSpace::Rays;
  rays.pointCloud.sensorOrigin = std::array<double, 3>{25.2, 50.3, 300.1};
  rays.occupancy.unknown = eodmc::UnknownSpace::Occupied;
  EXPECT_NE(refusal(binary, rays, 32 << 20).find("the rays cross more than"), std::string::npos) << refusal(binary, rays, 32 << 20);
  EXPECT_EQ(refusal(binary, at(0.5), 64 << 20), "built");
}

// The real FAST-LIO map (a Livox Mid-360 scan, binary, with intensity and normals), as the
// SLAM system saved it; converted here to ascii and binary_compressed.
TEST_F(PcdInput, TheFastLioCloudInEveryEncoding) {
  const fs::path source = fs::path(EODM_SHARED_DIR) / "maps/pointclouds/fastlio_mid360_scans.pcd";
  if (!fs::exists(source)) GTEST_SKIP() << source << " is absent (the shared maps are not here)";
  std::ifstream in(source, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  // Its header, as SOURCES.md gives it: eight float fields, 57,075 points, DATA binary.
  const size_t data = bytes.find("DATA binary\n");
  ASSERT_NE(data, std::string::npos);
  PcdCloud cloud;
  for (const char* name : {"x", "y", "z", "intensity", "normal_x", "normal_y", "normal_z", "curvature"})
    cloud.fields.push_back({name, 'F', 4});
  cloud.width = 57075;
  cloud.records.assign(bytes.begin() + static_cast<std::ptrdiff_t>(data + 12), bytes.end());
  ASSERT_EQ(cloud.records.size(), cloud.points() * 32);
  EXPECT_EQ(bytes.substr(0, data + 12), eodm::test::pcdHeader(cloud, "binary", true));

  const double r = 0.1;
  const eodmc::CompileOptions options = at(r);
  const eodmc::AlignedBytes built = eodmc::compile(source.string(), options);
  const std::string map = std::string(reinterpret_cast<const char*>(built.data()), built.size());
  const std::array<std::string, 3> converted = compileEach(cloud, options, "fastlio");
  EXPECT_EQ(converted[0], map) << "ascii";
  EXPECT_EQ(converted[1], map) << "binary (written again)";
  EXPECT_EQ(converted[2], map) << "binary_compressed";

  const eodm::Map m = eodm::Map::view(built.data(), built.size());
  std::vector<Voxel> occupied;
  for (const auto& entry : binned(coordinatesOf(cloud), r)) occupied.push_back(entry.first);
  EXPECT_EQ(occupied.size(), 43294u);
  const Crop crop = cropOf(occupied, 1);
  Oracle oracle;
  oracle.d = 3;
  for (const Voxel& v : occupied) oracle.boxes.push_back(voxelBox(v, m.origin(), crop.lo, r));
  std::mt19937 rng(3);
  expectAnswersAsTheOracle(m, oracle, queryPoints(crop, r, occupied, 300, rng));
}

}  // namespace
