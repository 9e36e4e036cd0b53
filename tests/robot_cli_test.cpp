// `eodmc query --robot` end to end: the rows are eodm::robot's answers on the bundled rooms-64
// map, --first-hit stops where the library says, and every mistake fails cleanly (a message
// naming the file or option, a non-zero status, no output). The sphere checks of an atlas of
// rooms-64 (`eodmc atlas build`) are the single map's.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <stdexcept>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "eodm/atlas.hpp"
#include "eodm/eodm.hpp"
#include "eodm/robot/robot_model.hpp"
#include "eodm/robot/sphere_check.hpp"
#include "eodmc_runner.hpp"

#ifndef EODM_MAPS_DIR
#error "EODM_MAPS_DIR must name the bundled maps/ directory"
#endif

namespace {

namespace fs = std::filesystem;
using eodm::test::contains;
using eodm::test::quote;
using eodm::test::RunResult;

const fs::path kPanda = fs::path(EODM_MAPS_DIR) / "samples" / "vamp_panda_spherized.urdf";  // bundled

std::vector<std::string> split(const std::string& text, char sep) {
  std::vector<std::string> parts;
  std::istringstream in(text);
  for (std::string part; std::getline(in, part, sep);) parts.push_back(part);
  return parts;
}

// The Panda in rooms-64 (5 cm voxels: 20 per metre) on a 10 cm pedestal (z 4; the floor's top is
// at 2) in the south-west room by the table, turned to face it, its arm down over the table top.
const char* const kJoints = "0.2,0.9,0,-1.2,0,2.0,0.785";
const char* const kBase = "14,20,4,0,0,-1.5707963267948966";

class RobotCli : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kPanda)) GTEST_SKIP() << "the bundled robot model " << kPanda.string() << " is not found";
    map_ = scratch_ / "rooms-64.eodm";
    const RunResult r = scratch_.eodmc("build " + quote((fs::path(EODM_MAPS_DIR) / "rooms-64.lin").string()) + " -o " +
                                       quote(map_.string()));
    ASSERT_EQ(r.status, 0) << r.err;
  }

  RunResult query(const std::string& args) const { return scratch_.eodmc("query " + quote(map_.string()) + " " + args); }

  std::string robotArgs() const {
    return "--robot " + quote(kPanda.string()) + " --joints " + kJoints + " --base " + kBase + " --units-per-metre 20";
  }

  eodm::test::ScratchDir scratch_;
  fs::path map_;
};

TEST_F(RobotCli, RowsAreTheLibrarysAnswers) {
  for (const bool conservative : {false, true}) {
    SCOPED_TRACE(conservative ? "--conservative" : "exact");
    const eodm::robot::SphereRule rule = conservative ? eodm::robot::SphereRule::Conservative : eodm::robot::SphereRule::Exact;
    const RunResult r = query(robotArgs() + (conservative ? " --conservative" : ""));
    ASSERT_EQ(r.status, 0) << r.err;
    const std::vector<std::string> lines = split(r.out, '\n');
    ASSERT_EQ(lines.size(), 60u) << r.out;
    EXPECT_EQ(lines[0], "link,index,x,y,z,r,distance,status");

    const eodm::Map map = eodm::Map::open(map_.string());
    const eodm::robot::RobotModel model = eodm::robot::RobotModel::load(kPanda.string());
    eodm::robot::RobotPlacement placement;
    placement.base = Eigen::Translation3d(14, 20, 4) * Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitZ());
    placement.unitsPerMetre = 20;
    const eodm::robot::RobotPose pose = model.pose({0.2, 0.9, 0, -1.2, 0, 2.0, 0.785}, placement);
    size_t count[4] = {0, 0, 0, 0};
    for (size_t i = 0; i < model.sphereCount(); ++i) {
      SCOPED_TRACE(lines[i + 1]);
      const std::vector<std::string> f = split(lines[i + 1], ',');
      ASSERT_EQ(f.size(), 8u);
      EXPECT_EQ(f[0], model.spheres()[i].link);
      EXPECT_EQ(f[1], std::to_string(model.spheres()[i].indexInLink));
      const double c[3] = {std::stod(f[2]), std::stod(f[3]), std::stod(f[4])};
      for (int a = 0; a < 3; ++a) EXPECT_NEAR(c[a], pose.centres[i][a], 1e-9);
      EXPECT_NEAR(std::stod(f[5]), pose.radii[i], 1e-12);
      // The printed distance is the map's at the printed centre, and the status the rule's.
      const eodm::robot::SphereCheck check = eodm::robot::checkSphere(map, c, std::stod(f[5]), rule);
      EXPECT_EQ(std::strtod(f[6].c_str(), nullptr), check.distance);
      EXPECT_EQ(f[7], eodm::robot::toString(check.status));
      ++count[static_cast<int>(check.status)];
    }
    // The arm over the table: spheres of every class but outside (not a vacuous row check); near
    // only by the conservative rule.
    EXPECT_GT(count[0], 0u);
    if (conservative) EXPECT_GT(count[1], 0u);
    else EXPECT_EQ(count[1], 0u);
    EXPECT_GT(count[2], 0u);
    const std::string summary = "59 spheres, " + std::to_string(count[0]) + " free, " + std::to_string(count[1]) +
                                " near, " + std::to_string(count[2]) + " collision, " + std::to_string(count[3]) +
                                " outside; robot collides";
    EXPECT_TRUE(contains(r.err, summary)) << r.err << "\nwanted: " << summary;
  }
}

TEST_F(RobotCli, FirstHitStopsAtTheFirstSphereNotFree) {
  const RunResult all = query(robotArgs());
  ASSERT_EQ(all.status, 0) << all.err;
  const std::vector<std::string> rows = split(all.out, '\n');
  size_t firstHit = 0;
  while (firstHit + 1 < rows.size() && split(rows[firstHit + 1], ',').back() == "free") ++firstHit;
  ASSERT_LT(firstHit + 1, rows.size()) << "this pose should collide";

  const fs::path csv = scratch_ / "hits.csv";
  const RunResult r = query(robotArgs() + " --first-hit --out " + quote(csv.string()));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(r.out.empty());
  const std::vector<std::string> hits = split(eodm::test::slurpFile(csv), '\n');
  ASSERT_EQ(hits.size(), firstHit + 2);  // header, the free spheres, the hit
  for (size_t i = 0; i < hits.size(); ++i) EXPECT_EQ(hits[i], rows[i]);
  EXPECT_TRUE(contains(r.err, "first hit: sphere " + std::to_string(firstHit + 1) + " (")) << r.err;
}

TEST_F(RobotCli, AFreePoseIsFree) {
  // At 10 cm voxels, on a 20 cm pedestal in the south-east room, clear of the pillar.
  const RunResult r =
      query("--robot " + quote(kPanda.string()) + " --joints 0,0,0,-1.5,0,1.5,0 --base 48,30,4 --units-per-metre 10");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(contains(r.err, "59 spheres, 59 free, 0 near, 0 collision, 0 outside; robot free")) << r.err;
}

TEST_F(RobotCli, MistakesFailCleanly) {
  const fs::path noSpheres = scratch_ / "bare.urdf";
  std::ofstream(noSpheres) << "<?xml version=\"1.0\"?>\n<robot name=\"bare\"><link name=\"only\"/></robot>\n";
  const fs::path missing = scratch_ / "missing.urdf";
  const fs::path flatMap = scratch_ / "maze-128.eodm";
  ASSERT_EQ(scratch_.eodmc("build " + quote((fs::path(EODM_MAPS_DIR) / "maze-128.lin").string()) + " -o " +
                           quote(flatMap.string()))
                .status,
            0);
  const std::string panda = "--robot " + quote(kPanda.string());
  const fs::path csv = scratch_ / "never.csv";
  struct Case {
    std::string args;
    std::string message;  // part of stderr
  };
  const Case cases[] = {
      {panda + " --joints 0,0,0,0,0,0", kPanda.string() + ": robot 'panda' has 7 joints (panda_joint1, "},
      {panda + " --joints 0,0,0,0,0,0,0,0", "--joints gives 8 values"},
      {panda + " --joints 0,0,x,0,0,0,0", "--joints 0,0,x,0,0,0,0: 'x' is not a number"},
      {panda + " --joints 0,,0,0,0,0,0", "empty field"},
      {"--robot " + quote(missing.string()) + " --joints 0", missing.string() + ": cannot open for reading"},
      {"--robot " + quote(noSpheres.string()) + " --joints 0", noSpheres.string() + ": no sphere collision geometry"},
      {panda + " --joints 0,0,0,0,0,0,0 --base 1,2", "--base 1,2: expected x,y,z or x,y,z,roll,pitch,yaw"},
      {panda + " --joints 0,0,0,0,0,0,0 --units-per-metre 0", "--units-per-metre 0: must be positive"},
      {panda + " --joints 0,0,0,0,0,0,0 --units-per-metre inf", "--units-per-metre 'inf' is not finite"},
      {panda + " --joints 0,0,0,0,0,0,0 --in -", "Exactly 1 option from [--in,--random,--robot,--segments]"},
      {panda, "--joints"},                                     // --robot needs --joints
      {"--joints 0 --random 3 --radius 1", "--robot"},         // --joints needs --robot
      {"--random 3 --radius 1 --base 1,2,3", "--robot"},       // so does --base
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args);
    const RunResult r = query(c.args + " --out " + quote(csv.string()));
    EXPECT_NE(r.status, 0);
    EXPECT_TRUE(contains(r.err, c.message)) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_FALSE(fs::exists(csv));
  }
  const RunResult flat = scratch_.eodmc("query " + quote(flatMap.string()) + " " + panda + " --joints 0,0,0,0,0,0,0");
  EXPECT_EQ(flat.status, 1);
  EXPECT_TRUE(contains(flat.err, flatMap.string() + ": --robot needs a 3D map; this one is 2D")) << flat.err;
  EXPECT_TRUE(flat.out.empty());
}

// checkSpheres of an atlas (what the viewer's arm asks of one, docs/viewer.md) gives the single
// map's answers: the Panda at random joint values within its limits, standing at random places,
// against rooms-64 as tiles of 16 voxels with a halo of 2 and as tiles of 8 with none; every
// status equal, every distance within 1e-12 relative (bit for bit where the arithmetic is exact).
// A 2D atlas is refused as a 2D map is.
TEST_F(RobotCli, AnAtlasChecksSpheresAsTheSingleMap) {
  const eodm::Map map = eodm::Map::open(map_.string());
  const eodm::robot::RobotModel model = eodm::robot::RobotModel::load(kPanda.string());
  std::mt19937_64 rng(5);
  int n = 0;
  for (const char* tiling : {"--tile-size 16 --halo 2", "--tile-size 8 --halo 0"}) {
    SCOPED_TRACE(tiling);
    const fs::path dir = scratch_ / ("rooms-" + std::to_string(++n) + ".atlas");
    const RunResult built = scratch_.eodmc("atlas build " + quote((fs::path(EODM_MAPS_DIR) / "rooms-64.lin").string()) +
                                           " -o " + quote(dir.string()) + " " + tiling + " -q");
    ASSERT_EQ(built.status, 0) << built.err;
    const eodm::Atlas atlas = eodm::Atlas::open(dir.string());
    size_t spheres = 0, exact = 0, notFree = 0;
    for (int k = 0; k < 40; ++k) {
      std::vector<double> q(model.dof());
      for (size_t j = 0; j < q.size(); ++j)
        q[j] = std::uniform_real_distribution<double>(model.joints()[j].lower, model.joints()[j].upper)(rng);
      const double xyzRpy[6] = {std::uniform_real_distribution<double>(4, 60)(rng),
                                std::uniform_real_distribution<double>(4, 60)(rng), 2.0, 0, 0,
                                std::uniform_real_distribution<double>(-M_PI, M_PI)(rng)};
      eodm::robot::RobotPlacement placement;
      placement.base = eodm::robot::baseFromXyzRpy(xyzRpy);
      placement.unitsPerMetre = 20;
      const eodm::robot::RobotPose pose = model.pose(q, placement);
      std::vector<eodm::robot::SphereCheck> single(pose.size()), tiled(pose.size());
      const size_t a = eodm::robot::checkSpheres(map, pose, single.data());
      const size_t b = eodm::robot::checkSpheres(atlas, pose, tiled.data());
      EXPECT_EQ(a, b);
      notFree += a;
      for (size_t i = 0; i < pose.size(); ++i) {
        EXPECT_EQ(tiled[i].status, single[i].status) << "pose " << k << " sphere " << i;
        const double want = single[i].distance, got = tiled[i].distance;
        const bool same = got == want || (std::isnan(got) && std::isnan(want));  // NaN: both outside
        EXPECT_TRUE(same || std::fabs(got - want) <= 1e-12 * std::fabs(want)) << got << " vs " << want;
        exact += same;
        ++spheres;
      }
    }
    EXPECT_GT(notFree, 0u);
    EXPECT_LT(notFree, spheres);
    std::printf("%s: %zu spheres, %zu not free, %zu distances bit for bit\n", tiling, spheres, notFree, exact);
    // eodmc query DIR --robot writes the single map's rows, with --first-hit too.
    for (const char* extra : {"", " --first-hit", " --conservative"}) {
      const fs::path want = scratch_ / "want.csv", got = scratch_ / "got.csv";
      const RunResult a = query(robotArgs() + extra + " --out " + quote(want.string()));
      const RunResult b = scratch_.eodmc("query " + quote(dir.string()) + " " + robotArgs() + extra + " --out " +
                                         quote(got.string()));
      ASSERT_EQ(a.status, 0) << a.err;
      ASSERT_EQ(b.status, 0) << b.err;
      EXPECT_EQ(eodm::test::slurpFile(got), eodm::test::slurpFile(want)) << extra;
    }
  }
  std::ofstream(scratch_ / "flat.lin") << "4\n16 16 0\n2301 4\n";
  const fs::path flat = scratch_ / "flat.atlas";
  ASSERT_EQ(scratch_.eodmc("atlas build " + quote((scratch_ / "flat.lin").string()) + " -o " + quote(flat.string()) +
                           " --tile-size 4 -q").status, 0);
  const eodm::robot::RobotPose pose = model.pose(std::vector<double>(model.dof(), 0.0), eodm::robot::RobotPlacement{});
  std::vector<eodm::robot::SphereCheck> out(pose.size());
  EXPECT_THROW(eodm::robot::checkSpheres(eodm::Atlas::open(flat.string()), pose, out.data()), std::invalid_argument);
}

}  // namespace
