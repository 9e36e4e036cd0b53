// eodm::robot: URDF loading, forward kinematics against hand-computed frames, and the sqrt(3)
// classification against exact oracles (Euclidean for soundness, L1 for the distances).
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <new>
#include <random>
#include <string>
#include <vector>

#include "eodm/eodm.hpp"
#include "eodm/robot/motion_check.hpp"
#include "eodm/robot/robot_model.hpp"
#include "eodm/robot/sphere_check.hpp"
#include "eodm_builder.hpp"
#include "compiled_map.hpp"
#include "eodmc_runner.hpp"
#include "fifo_guard.hpp"
#include "oracle.hpp"

#ifndef EODM_SHARED_DIR
#error "EODM_SHARED_DIR must name the shared test data directory"
#endif
#ifndef EODM_MAPS_DIR
#error "EODM_MAPS_DIR must name the bundled maps/ directory"
#endif

// Every allocation of this test program is counted, so that a test can state that a call does
// not allocate. (GCC takes free() of what operator new returned for a mismatch even when both
// are replaced together, as here.)
namespace {
std::atomic<long> gAllocations{0};
}  // namespace

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  ++gAllocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace {

namespace fs = std::filesystem;
using eodm::robot::RobotModel;
using eodm::robot::RobotPlacement;
using eodm::robot::RobotPose;
using eodm::robot::SphereCheck;
using eodm::robot::SphereRule;
using eodm::robot::SphereStatus;

// The Panda is bundled (maps/samples/, with its licence); the UR5 is of the shared test data.
const fs::path kPanda = fs::path(EODM_MAPS_DIR) / "samples" / "vamp_panda_spherized.urdf";
const fs::path kRobots = fs::path(EODM_SHARED_DIR) / "maps" / "robots";
const fs::path kUr5 = kRobots / "vamp_ur5_spherized.urdf";

#define SKIP_WITHOUT_PANDA() \
  if (!fs::exists(kPanda)) GTEST_SKIP() << "the bundled robot model " << kPanda.string() << " is not found"
#define SKIP_WITHOUT_SHARED()                                                                   \
  if (!fs::exists(kPanda) || !fs::exists(kUr5))                                                 \
  GTEST_SKIP() << "shared robot models not found under " << kRobots.string()                    \
               << " (the ../shared test data is absent)"

// The index of a link's n-th sphere in the model's order.
size_t sphereIndex(const RobotModel& m, const std::string& link, int n) {
  for (size_t i = 0; i < m.sphereCount(); ++i)
    if (m.spheres()[i].link == link && m.spheres()[i].indexInLink == n) return i;
  ADD_FAILURE() << "no sphere " << n << " on link " << link;
  return 0;
}

void expectNear(const Eigen::Vector3d& got, const Eigen::Vector3d& want, const std::string& what, double tol = 1e-9) {
  EXPECT_LT((got - want).norm(), tol) << what << ": got (" << got.transpose() << "), want (" << want.transpose()
                                       << ")";
}

Eigen::Matrix3d rotZ(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

// Hand-written URDFs go into the suite's scratch directories (eodmc_runner.hpp).
class UrdfDir : public eodm::test::ScratchDir {
 public:
  std::string write(const std::string& name, const std::string& text) const {
    const fs::path p = *this / name;
    std::ofstream(p, std::ios::binary) << text;
    return p.string();
  }
};

std::string loadError(const std::string& path) {
  try {
    RobotModel::load(path);
  } catch (const eodm::robot::LoadError& e) {
    return e.what();
  }
  return "";
}

// ---------------------------------------------------------------------------------------------
// Loading

TEST(RobotModel, PandaJointsLimitsAndSpheres) {
  SKIP_WITHOUT_PANDA();
  const RobotModel m = RobotModel::load(kPanda.string());
  EXPECT_EQ(m.name(), "panda");
  ASSERT_EQ(m.dof(), 7u);
  const std::vector<std::string> names = m.jointNames();
  for (int j = 0; j < 7; ++j) EXPECT_EQ(names[j], "panda_joint" + std::to_string(j + 1));
  // The <limit> values of the file.
  const std::vector<double> lower = m.lowerLimits(), upper = m.upperLimits();
  const double wantLower[7] = {-2.9671, -1.8326, -2.9671, -3.1416, -2.9671, -0.0873, -2.9671};
  const double wantUpper[7] = {2.9671, 1.8326, 2.9671, 0.0873, 2.9671, 3.8223, 2.9671};
  for (int j = 0; j < 7; ++j) {
    EXPECT_EQ(lower[j], wantLower[j]) << names[j];
    EXPECT_EQ(upper[j], wantUpper[j]) << names[j];
    EXPECT_EQ(m.joints()[j].type, eodm::robot::JointType::Revolute);
  }
  EXPECT_EQ(m.sphereCount(), 59u);
  // File order: link0's one sphere first, the right finger's last.
  EXPECT_EQ(m.spheres().front().link, "panda_link0");
  EXPECT_EQ(m.spheres().front().radius, 0.08);
  EXPECT_EQ(m.spheres().back().link, "panda_rightfinger");
  EXPECT_EQ(m.spheres().back().indexInLink, 1);
  expectNear(m.spheres()[sphereIndex(m, "panda_link5", 4)].centre, {0.01, 0.08, -0.14}, "link5 sphere 4 (link frame)");
}

TEST(RobotModel, Ur5JointsLimitsAndSpheres) {
  SKIP_WITHOUT_SHARED();
  const RobotModel m = RobotModel::load(kUr5.string());
  ASSERT_EQ(m.dof(), 6u);
  const std::vector<std::string> want = {"shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint",
                                         "wrist_1_joint",      "wrist_2_joint",       "wrist_3_joint"};
  EXPECT_EQ(m.jointNames(), want);
  for (size_t j = 0; j < 6; ++j) {
    EXPECT_EQ(m.lowerLimits()[j], -3.14159265);
    EXPECT_EQ(m.upperLimits()[j], 3.14159265);
  }
  EXPECT_EQ(m.sphereCount(), 40u);
}

// ---------------------------------------------------------------------------------------------
// Forward kinematics, against frames worked out by hand from the URDF's joint origins.

TEST(RobotPose, PandaAtZero) {
  SKIP_WITHOUT_PANDA();
  const RobotModel m = RobotModel::load(kPanda.string());
  const RobotPose pose = m.pose(std::vector<double>(7, 0.0));
  ASSERT_EQ(pose.size(), 59u);
  // At q = 0 the joint frames are (URDF origins chained; Rx(+-90) turns y into +-z):
  //   joint1, joint2 at (0, 0, 0.333); joint3 at (0, 0, 0.649) (joint2's -0.316 along y is +z);
  //   joint4 at (0.0825, 0, 0.649), rotation Rx(90); joint5, joint6 at (0, 0, 1.033);
  //   joint7 at (0.088, 0, 1.033), rotation Rx(180); the flange (link8) at (0.088, 0, 0.926).
  expectNear(pose.centres[sphereIndex(m, "panda_link0", 0)], {0, 0, 0.05}, "link0");
  expectNear(pose.centres[sphereIndex(m, "panda_link1", 0)], {0, -0.08, 0.333}, "link1 #0");
  expectNear(pose.centres[sphereIndex(m, "panda_link3", 2)], {0.08, 0.06, 0.649}, "link3 #2");
  expectNear(pose.centres[sphereIndex(m, "panda_link4", 1)], {0.0825, -0.02, 0.649}, "link4 #1");  // Rx(90): z -> -y
  expectNear(pose.centres[sphereIndex(m, "panda_link6", 0)], {0, 0, 1.033}, "link6 #0");
  // link7 rotated Rx(180): (x, y, z) -> (x, -y, -z) about (0.088, 0, 1.033).
  expectNear(pose.centres[sphereIndex(m, "panda_link7", 1)], {0.108, -0.04, 0.953}, "link7 #1");
  // The hand: the flange frame turned by Rz(-45 deg); its sphere (0, 0.075, 0.01) is
  // (0.075 sin 45, 0.075 cos 45, 0.01) in the flange frame, then Rx(180).
  const double h = 0.075 * std::sqrt(0.5);
  expectNear(pose.centres[sphereIndex(m, "panda_hand", 5)], {0.088 + h, -h, 0.926 - 0.01}, "hand #5");
  EXPECT_EQ(pose.radii[sphereIndex(m, "panda_hand", 5)], 0.028);
}

TEST(RobotPose, PandaRotatedJoints) {
  SKIP_WITHOUT_PANDA();
  const RobotModel m = RobotModel::load(kPanda.string());
  // joint1 = 90 deg: link1's sphere (0, -0.08, 0) turns by Rz(90) to (0.08, 0, 0).
  RobotPose pose = m.pose({M_PI / 2, 0, 0, 0, 0, 0, 0});
  expectNear(pose.centres[sphereIndex(m, "panda_link1", 0)], {0.08, 0, 0.333}, "q1 = 90: link1 #0");
  // joint2 = 90 deg: the upper arm lies along +x. Frame 2 is Rx(-90) Rz(90); joint3's origin
  // (0, -0.316, 0) goes to (0.316, 0, 0), so joint3 is at (0.316, 0, 0.333). Frame 3 is
  // Rx(-90) Rz(90) Rx(90): link3's sphere (0, 0, -0.1) -> (0, 0.1, 0) -> (-0.1, 0, 0) -> (-0.1, 0, 0).
  pose = m.pose({0, M_PI / 2, 0, 0, 0, 0, 0});
  expectNear(pose.centres[sphereIndex(m, "panda_link3", 0)], {0.216, 0, 0.333}, "q2 = 90: link3 #0");
  // link2's sphere (0, 0, 0.03): Rz(90) keeps z, Rx(-90) turns z into +y.
  expectNear(pose.centres[sphereIndex(m, "panda_link2", 0)], {0, 0.03, 0.333}, "q2 = 90: link2 #0");
}

TEST(RobotPose, Ur5AtZero) {
  SKIP_WITHOUT_SHARED();
  const RobotModel m = RobotModel::load(kUr5.string());
  const RobotPose pose = m.pose(std::vector<double>(6, 0.0));
  ASSERT_EQ(pose.size(), 40u);
  // The UR5's zero pose in base_link: wrist_3 at (0.425 + 0.39225, 0.13585 - 0.1197 + 0.093,
  // 0.089159 - 0.09465) = (0.81725, 0.10915, -0.005491), rotated Ry(180) (three Ry(90) joint
  // origins); base_link stands on offset_link at z 0.9144, turned by Rz(1.57). The file writes
  // 90 degrees as 1.570796325, 1.8e-9 short of pi/2, hence the tolerance.
  const Eigen::Vector3d offset(0, 0, 0.9144);
  const Eigen::Matrix3d yaw = rotZ(1.57);
  expectNear(pose.centres[sphereIndex(m, "wrist_3_link", 0)], yaw * Eigen::Vector3d(0.81725, 0.10915 + 0.06, -0.005491) + offset,
             "wrist_3 #0", 1e-8);
  expectNear(pose.centres[sphereIndex(m, "base_link", 0)], offset, "base_link");
  // upper_arm_link is Ry(90) at (0, 0.13585, 0.089159): its sphere (0, 0, 0.42) lies along +x.
  expectNear(pose.centres[sphereIndex(m, "upper_arm_link", 3)], yaw * Eigen::Vector3d(0.42, 0.13585, 0.089159) + offset,
             "upper_arm #3", 1e-8);
}

TEST(RobotPose, PlacementMovesAndScales) {
  SKIP_WITHOUT_PANDA();
  const RobotModel m = RobotModel::load(kPanda.string());
  const std::vector<double> q = {0.3, -0.5, 0.2, -2.0, 0.1, 1.5, 0.7};
  const RobotPose inMetres = m.pose(q);
  RobotPlacement placement;
  placement.base = Eigen::Translation3d(32, 20, 4) * Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized());
  placement.unitsPerMetre = 50;
  const RobotPose placed = m.pose(q, placement);
  for (size_t i = 0; i < m.sphereCount(); ++i) {
    expectNear(placed.centres[i], placement.base * (50.0 * inMetres.centres[i]), "sphere " + std::to_string(i));
    EXPECT_DOUBLE_EQ(placed.radii[i], 50.0 * m.spheres()[i].radius);
  }
  placement.unitsPerMetre = 0;
  RobotPose out;
  EXPECT_THROW(m.pose(q.data(), placement, out), std::invalid_argument);
  EXPECT_THROW(m.pose(std::vector<double>(6, 0.0)), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Hand-written URDFs: prismatic, continuous and mimic joints, fixed joints folded, and errors.

std::string urdf(const std::string& body) { return "<?xml version=\"1.0\"?>\n<robot name=\"test\">\n" + body + "</robot>\n"; }

std::string sphereLink(const std::string& name, const std::string& xyz, double r) {
  return "<link name=\"" + name + "\"><collision><origin xyz=\"" + xyz +
         "\"/><geometry><sphere radius=\"" + std::to_string(r) + "\"/></geometry></collision></link>\n";
}

std::string joint(const std::string& name, const std::string& type, const std::string& parent, const std::string& child,
                  const std::string& xyz, const std::string& rpy, const std::string& extra) {
  return "<joint name=\"" + name + "\" type=\"" + type + "\"><parent link=\"" + parent + "\"/><child link=\"" + child +
         "\"/><origin xyz=\"" + xyz + "\" rpy=\"" + rpy + "\"/>" + extra + "</joint>\n";
}

// The byte form the viewer's WebAssembly build poses (RobotModel::toBytes): the same poses after
// the round trip, and any damage a LoadError, never a crash or a bad index.
TEST(RobotModel, BytesRoundTripAndRefuseDamage) {
  SKIP_WITHOUT_PANDA();
  const RobotModel panda = RobotModel::load(kPanda.string());
  const std::string bytes = panda.toBytes();
  const RobotModel back = RobotModel::fromBytes(bytes);
  EXPECT_EQ(back.name(), panda.name());
  EXPECT_EQ(back.jointNames(), panda.jointNames());
  EXPECT_EQ(back.toBytes(), bytes);
  RobotPlacement placement;
  placement.base.translation() = Eigen::Vector3d(1, 2, 3);
  placement.unitsPerMetre = 20;
  const std::vector<double> q = {0.3, -0.4, 0.1, -2.2, 0.2, 1.9, 0.7};
  const RobotPose a = panda.pose(q, placement), b = back.pose(q, placement);
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.centres[i], b.centres[i]) << "sphere " << i;
    EXPECT_EQ(a.radii[i], b.radii[i]) << "sphere " << i;
  }
  std::mt19937 rng(8);
  for (size_t cut = 0; cut < bytes.size(); cut += 1 + cut / 8)
    EXPECT_THROW(RobotModel::fromBytes(bytes.substr(0, cut)), eodm::robot::LoadError) << "cut at " << cut;
  EXPECT_THROW(RobotModel::fromBytes(bytes + "x"), eodm::robot::LoadError);
  for (int i = 0; i < 2000; ++i) {  // random damage: a model or a LoadError
    std::string d = bytes;
    d[std::uniform_int_distribution<size_t>(8, d.size() - 1)(rng)] ^= static_cast<char>(1 + rng() % 255);
    try {
      const RobotModel m = RobotModel::fromBytes(d);
      m.pose(std::vector<double>(m.dof(), 0.5), placement);
    } catch (const eodm::robot::LoadError&) {
    }
  }
}

TEST(RobotModel, PrismaticContinuousMimicAndFixedJoints) {
  UrdfDir dir;
  // base -slide(x, prismatic)-> carriage -fixed(+z 1, yaw 90)-> mount -spin(z, continuous)->
  // rotor -follow(mimics spin, x2 + 0.5)-> tip. Joint "spin" is listed before "slide" in the file.
  const std::string text = urdf(
      sphereLink("base", "0 0 0", 0.1) + sphereLink("carriage", "0 0 0", 0.1) + sphereLink("mount", "1 0 0", 0.1) +
      sphereLink("rotor", "1 0 0", 0.1) + sphereLink("tip", "1 0 0", 0.2) +
      joint("spin", "continuous", "mount", "rotor", "0 0 0", "0 0 0", "<axis xyz=\"0 0 2\"/>") +
      joint("slide", "prismatic", "base", "carriage", "0 0 0", "0 0 0",
            "<axis xyz=\"1 0 0\"/><limit lower=\"-1\" upper=\"2\" effort=\"1\" velocity=\"1\"/>") +
      joint("lift", "fixed", "carriage", "mount", "0 0 1", "0 0 1.5707963267948966", "") +
      joint("follow", "revolute", "rotor", "tip", "1 0 0", "0 0 0",
            "<axis xyz=\"0 0 1\"/><limit lower=\"-3\" upper=\"3\" effort=\"1\" velocity=\"1\"/>"
            "<mimic joint=\"spin\" multiplier=\"2\" offset=\"0.5\"/>"));
  const RobotModel m = RobotModel::load(dir.write("chain.urdf", text));
  ASSERT_EQ(m.dof(), 2u);
  EXPECT_EQ(m.jointNames(), (std::vector<std::string>{"spin", "slide"}));  // file order
  EXPECT_EQ(m.joints()[0].type, eodm::robot::JointType::Continuous);
  EXPECT_EQ(m.lowerLimits()[0], -M_PI);
  EXPECT_EQ(m.lowerLimits()[1], -1.0);
  EXPECT_EQ(m.upperLimits()[1], 2.0);
  ASSERT_EQ(m.sphereCount(), 5u);
  const double spin = 0.3, slide = 0.7;
  const RobotPose p = m.pose({spin, slide});
  expectNear(p.centres[0], {0, 0, 0}, "base");
  expectNear(p.centres[1], {slide, 0, 0}, "carriage");
  // mount: carriage + (0, 0, 1), turned 90 deg about z, so its x is the world's y.
  expectNear(p.centres[2], {slide, 1, 1}, "mount");
  // rotor: mount turned by spin about z (the axis is normalised).
  const Eigen::Matrix3d rotor = rotZ(M_PI / 2) * rotZ(spin);
  const Eigen::Vector3d rotorAt(slide, 0, 1);
  expectNear(p.centres[3], rotorAt + rotor * Eigen::Vector3d(1, 0, 0), "rotor");
  // tip: at rotor's (1, 0, 0), turned by 2 * spin + 0.5.
  expectNear(p.centres[4], rotorAt + rotor * (Eigen::Vector3d(1, 0, 0) + rotZ(2 * spin + 0.5) * Eigen::Vector3d(1, 0, 0)),
             "tip");
  EXPECT_EQ(p.radii[4], 0.2);
}

TEST(RobotModel, RevoluteAxesOfAnyDirection) {
  UrdfDir dir;
  // Two joints from the root: one about the diagonal (1, 1, 0), one about -z.
  const std::string limit = "<limit lower=\"-3\" upper=\"3\" effort=\"1\" velocity=\"1\"/>";
  const std::string text =
      urdf(sphereLink("root", "0 0 0", 0.1) + sphereLink("diagonal", "1 0 0", 0.1) + sphereLink("down", "1 0 0", 0.1) +
           joint("d", "revolute", "root", "diagonal", "0 0 0", "0 0 0", "<axis xyz=\"1 1 0\"/>" + limit) +
           joint("n", "revolute", "root", "down", "0 0 0", "0 0 0", "<axis xyz=\"0 0 -1\"/>" + limit));
  const RobotModel m = RobotModel::load(dir.write("axes.urdf", text));
  ASSERT_EQ(m.dof(), 2u);
  const RobotPose p = m.pose({0.8, 0.6});
  expectNear(p.centres[1], Eigen::AngleAxisd(0.8, Eigen::Vector3d(1, 1, 0).normalized()) * Eigen::Vector3d(1, 0, 0),
             "diagonal axis");
  expectNear(p.centres[2], {std::cos(0.6), -std::sin(0.6), 0}, "axis -z");
}

TEST(RobotModel, LoadErrorsNameTheFile) {
  UrdfDir dir;
  const std::string missing = dir.write("present.urdf", "") + ".absent";
  std::string e = loadError(missing);
  EXPECT_NE(e.find(missing), std::string::npos) << e;
  EXPECT_NE(e.find("cannot open"), std::string::npos) << e;

  // A FIFO is refused before it is opened (eodm/regular_file.hpp), never waited on.
  const std::string fifo = dir.write("pipe.urdf", "");
  ::unlink(fifo.c_str());
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  e = eodm::test::refusalOf(fifo, [&fifo] { RobotModel::load(fifo); });
  EXPECT_NE(e.find(fifo + ": not a regular file (a FIFO)"), std::string::npos) << e;

  const std::string notXml = dir.write("not.urdf", "this is not a robot\n");
  e = loadError(notXml);
  EXPECT_NE(e.find(notXml + ": not a valid URDF"), std::string::npos) << e;

  const std::string noSpheres = dir.write("bare.urdf", urdf("<link name=\"only\"/>\n"));
  e = loadError(noSpheres);
  EXPECT_NE(e.find(noSpheres + ": no sphere collision geometry"), std::string::npos) << e;

  const std::string box = dir.write(
      "box.urdf", urdf(sphereLink("a", "0 0 0", 0.1) +
                       "<link name=\"b\"><collision><geometry><box size=\"1 1 1\"/></geometry></collision></link>\n" +
                       joint("ab", "fixed", "a", "b", "0 0 0", "0 0 0", "")));
  e = loadError(box);
  EXPECT_NE(e.find(box + ": link 'b' has a box collision geometry"), std::string::npos) << e;

  const std::string floating = dir.write(
      "floating.urdf", urdf(sphereLink("a", "0 0 0", 0.1) + sphereLink("b", "0 0 0", 0.1) +
                            joint("ab", "floating", "a", "b", "0 0 0", "0 0 0", "")));
  e = loadError(floating);
  EXPECT_NE(e.find(floating + ": joint 'ab' is floating"), std::string::npos) << e;

  const std::string badMimic = dir.write(
      "mimic.urdf",
      urdf(sphereLink("a", "0 0 0", 0.1) + sphereLink("b", "0 0 0", 0.1) +
           joint("ab", "revolute", "a", "b", "0 0 0", "0 0 0",
                 "<axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/><mimic joint=\"nope\"/>")));
  e = loadError(badMimic);
  EXPECT_NE(e.find(badMimic + ": joint 'ab' mimics 'nope'"), std::string::npos) << e;
}

// ---------------------------------------------------------------------------------------------
// The classification against exact oracles, on random maps and random poses.

struct TestMap {
  std::vector<eodm::test::OracleBox> boxes;
  eodmc::AlignedBytes bytes;
  eodm::Map map;
};

// Random boxes in a 2^levels cube, kept as boxes for the oracles (the compiler gets their nodes).
TestMap randomMap(int levels, int count, uint32_t maxSide, std::mt19937& rng) {
  eodmc::NodeList list;
  list.dimension = 3;
  list.levels = levels;
  std::vector<eodm::test::OracleBox> boxes;
  const uint32_t n = 1u << levels;
  for (int i = 0; i < count; ++i) {
    uint32_t lo[3], hi[3];
    eodm::test::OracleBox b{};
    for (int a = 0; a < 3; ++a) {
      const uint32_t side = std::uniform_int_distribution<uint32_t>(1, maxSide)(rng);
      lo[a] = std::uniform_int_distribution<uint32_t>(0, n - side)(rng);
      hi[a] = lo[a] + side;
      b.lo[a] = lo[a], b.hi[a] = hi[a];
    }
    eodm::test::addBox(list, lo, hi);
    boxes.push_back(b);
  }
  eodmc::AlignedBytes bytes = eodmc::serialize(eodmc::buildEodm(list));
  eodm::Map map = eodm::Map::view(bytes.data(), bytes.size());
  return {std::move(boxes), std::move(bytes), std::move(map)};
}

// A 64^3 world of one box [lo, hi) voxels.
TestMap oneBoxMap(const uint32_t* lo, const uint32_t* hi) {
  eodmc::NodeList list;
  list.dimension = 3;
  list.levels = 6;
  eodm::test::addBox(list, lo, hi);
  eodmc::AlignedBytes bytes = eodmc::serialize(eodmc::buildEodm(list));
  eodm::Map map = eodm::Map::view(bytes.data(), bytes.size());
  eodm::test::OracleBox box{};
  for (int a = 0; a < 3; ++a) box.lo[a] = lo[a], box.hi[a] = hi[a];
  return {{box}, std::move(bytes), std::move(map)};
}

// A pose of the Panda's arm reaching forward and down, for the tests at a wall and a face.
const std::vector<double> kReachingPose = {0.3, -0.5, 0.2, -2.0, 0.1, 1.5, 0.7};

double l1Oracle(const std::vector<eodm::test::OracleBox>& boxes, const double* p) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& b : boxes) best = std::min(best, eodm::test::l1ToBox(p, b, 3));
  return best;
}

double euclideanOracle(const std::vector<eodm::test::OracleBox>& boxes, const double* p) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& b : boxes) {
    double s = 0;
    for (int a = 0; a < 3; ++a) {
      const double g = std::max({0.0, b.lo[a] - p[a], p[a] - b.hi[a]});
      s += g * g;
    }
    best = std::min(best, std::sqrt(s));
  }
  return best;
}

bool relNear(double a, double b) { return std::fabs(a - b) <= 1e-9 * std::max(1.0, std::fabs(b)); }

std::vector<double> randomJoints(const RobotModel& m, std::mt19937& rng) {
  std::vector<double> q;
  for (size_t j = 0; j < m.dof(); ++j)
    q.push_back(std::uniform_real_distribution<double>(m.lowerLimits()[j], m.upperLimits()[j])(rng));
  return q;
}

// Half the poses are arbitrary (any rotation, any scale); the other half stand upright on an
// integer voxel at a whole number of voxels per metre, with joints at multiples of 90 degrees,
// which puts many centres on or near grid lines and faces.
RobotPlacement randomPlacement(int levels, bool aligned, std::mt19937& rng, std::vector<double>& q) {
  const double n = std::ldexp(1.0, levels);
  std::uniform_real_distribution<double> u(0, 1);
  RobotPlacement p;
  if (aligned) {
    p.unitsPerMetre = std::uniform_int_distribution<int>(8, 30)(rng);
    const int yaw = std::uniform_int_distribution<int>(0, 3)(rng);
    p.base = Eigen::Translation3d(std::floor(n * (0.25 + 0.5 * u(rng))), std::floor(n * (0.25 + 0.5 * u(rng))),
                                  std::floor(n * 0.3 * u(rng))) *
             Eigen::AngleAxisd(yaw * M_PI / 2, Eigen::Vector3d::UnitZ());
    for (double& v : q) v = std::uniform_int_distribution<int>(-1, 1)(rng) * M_PI / 2;
  } else {
    p.unitsPerMetre = 8 + 20 * u(rng);
    // Anywhere in the world: some spheres reach beyond its faces (Outside).
    p.base = Eigen::Translation3d(n * u(rng), n * u(rng), n * u(rng)) *
             Eigen::Quaterniond::UnitRandom();
  }
  return p;
}

TEST(SphereCheck, SoundAgainstEuclideanAndExactAgainstL1) {
  SKIP_WITHOUT_SHARED();
  const RobotModel robots[2] = {RobotModel::load(kPanda.string()), RobotModel::load(kUr5.string())};
  const int levels = 6;
  const double n = std::ldexp(1.0, levels);
  std::mt19937 rng(20240611);
  long seen[4] = {0, 0, 0, 0};
  long nearTouching = 0, nearClear = 0, posesColliding = 0, posesFree = 0;
  int failures = 0;
  RobotPose pose;
  std::vector<SphereCheck> checks;
  for (int mapIndex = 0; mapIndex < 16 && failures < 10; ++mapIndex) {
    const TestMap tm = randomMap(levels, std::uniform_int_distribution<int>(5, 60)(rng), 16, rng);
    for (int poseIndex = 0; poseIndex < 40; ++poseIndex) {
      const RobotModel& robot = robots[poseIndex % 2];
      std::vector<double> q = randomJoints(robot, rng);
      const RobotPlacement placement = randomPlacement(levels, poseIndex % 4 >= 2, rng, q);
      robot.pose(q.data(), placement, pose);
      checks.resize(pose.size());
      const size_t notFree = eodm::robot::checkSpheres(tm.map, pose, checks.data(), SphereRule::Conservative);
      size_t counted = 0;
      for (size_t i = 0; i < pose.size(); ++i) {
        const double* c = pose.centres[i].data();
        const double r = pose.radii[i];
        const SphereCheck& got = checks[i];
        ++seen[static_cast<int>(got.status)];
        counted += got.status != SphereStatus::Free;
        const std::string where = "map " + std::to_string(mapIndex) + " pose " + std::to_string(poseIndex) + " sphere " +
                                  std::to_string(i) + " (" + robot.spheres()[i].link + ")";
        bool inside = true;
        for (int a = 0; a < 3; ++a) inside &= c[a] >= 0 && c[a] <= n;
        if (!inside) {
          EXPECT_EQ(got.status, SphereStatus::Outside) << where;
          EXPECT_TRUE(std::isnan(got.distance)) << where;
          continue;
        }
        const double l1 = l1Oracle(tm.boxes, c), euclid = euclideanOracle(tm.boxes, c);
        if (!relNear(got.distance, l1) && ++failures <= 10)
          ADD_FAILURE() << where << ": distance " << got.distance << ", L1 oracle " << l1;
        // Soundness: Collision truly touches an obstacle, Free truly does not.
        if (got.status == SphereStatus::Collision) {
          EXPECT_LE(euclid, r * (1 + 1e-12)) << where << ": reported collision, Euclidean distance " << euclid << " > r " << r;
        }
        if (got.status == SphereStatus::Free) {
          EXPECT_GT(euclid, r * (1 - 1e-12)) << where << ": reported free, Euclidean distance " << euclid << " <= r " << r;
        }
        if (got.status == SphereStatus::Near) ++(euclid <= r ? nearTouching : nearClear);
        // The class is the rule's, away from its two thresholds.
        const bool atThreshold = relNear(l1, r) || relNear(l1, eodm::robot::kL1PerEuclidean * r);
        if (!atThreshold) {
          EXPECT_EQ(got.status, eodm::robot::classify(l1, r)) << where << ": L1 " << l1 << ", r " << r;
        }
      }
      EXPECT_EQ(notFree, counted);
      const bool hit = eodm::robot::collides(tm.map, pose, SphereRule::Conservative);
      EXPECT_EQ(hit, counted > 0) << "map " << mapIndex << " pose " << poseIndex;
      EXPECT_EQ(eodm::robot::countNotFree(tm.map, pose, SphereRule::Conservative), counted)
          << "map " << mapIndex << " pose " << poseIndex;
      // The exact rule (the default) against the Euclidean oracle, sphere by sphere.
      std::vector<SphereCheck> exact(pose.size());
      const size_t exactNotFree = eodm::robot::checkSpheres(tm.map, pose, exact.data());
      size_t exactCounted = 0;
      for (size_t i = 0; i < pose.size(); ++i) {
        const double* c = pose.centres[i].data();
        const double r = pose.radii[i];
        exactCounted += exact[i].status != SphereStatus::Free;
        if (exact[i].status == SphereStatus::Outside) continue;
        const double euclid = euclideanOracle(tm.boxes, c);
        EXPECT_NE(exact[i].status, SphereStatus::Near);
        if (!relNear(exact[i].distance, euclid) && ++failures <= 10)
          ADD_FAILURE() << "exact distance " << exact[i].distance << ", Euclidean oracle " << euclid;
        if (!relNear(euclid, r)) {
          EXPECT_EQ(exact[i].status, euclid <= r ? SphereStatus::Collision : SphereStatus::Free)
              << "map " << mapIndex << " pose " << poseIndex << " sphere " << i;
        }
      }
      EXPECT_EQ(exactNotFree, exactCounted);
      EXPECT_EQ(eodm::robot::collides(tm.map, pose), exactCounted > 0);
      EXPECT_EQ(eodm::robot::countNotFree(tm.map, pose), exactCounted);
      EXPECT_LE(exactCounted, counted) << "the exact rule frees what the conservative one calls near";
      ++(hit ? posesColliding : posesFree);
    }
  }
  // Every class and both kinds of Near occurred, so none of the checks above ran empty.
  for (int s = 0; s < 4; ++s)
    EXPECT_GT(seen[s], 0) << eodm::robot::toString(static_cast<SphereStatus>(s)) << " never occurred";
  EXPECT_GT(nearTouching, 0);
  EXPECT_GT(nearClear, 0);
  EXPECT_GT(posesColliding, 0);
  EXPECT_GT(posesFree, 0);
  std::printf("spheres: %ld free, %ld near (%ld touching, %ld clear), %ld collision, %ld outside; poses: %ld colliding, %ld free\n",
              seen[0], seen[1], nearTouching, nearClear, seen[2], seen[3], posesColliding, posesFree);
}

// A body whose ball around its spheres is free, but one of whose centres is just beyond the
// extent, still collides (Outside): the one-ball shortcut never hides a sphere leaving the map.
TEST(SphereCheck, ABodyReachingPastTheExtentCollides) {
  SKIP_WITHOUT_PANDA();
  eodmc::NodeList list;
  list.dimension = 3;
  list.levels = 7;
  const uint32_t lo[3] = {0, 0, 0}, hi[3] = {2, 2, 2};  // one obstacle, far from the robot
  eodm::test::addBox(list, lo, hi);
  eodmc::AlignedBytes bytes = eodmc::serialize(eodmc::buildEodm(list));
  const eodm::Map map = eodm::Map::view(bytes.data(), bytes.size());
  const RobotModel m = RobotModel::load(kPanda.string());
  RobotPlacement placement;
  placement.unitsPerMetre = 20;
  const std::vector<double> q(m.dof(), 0.0);
  RobotPose pose = m.pose(q, placement);
  size_t far = 0;  // the sphere reaching furthest along x
  for (size_t i = 0; i < pose.size(); ++i)
    if (pose.centres[i].x() > pose.centres[far].x()) far = i;
  for (const double beyond : {-1e-3, 1e-3}) {
    placement.base = Eigen::Translation3d(128 + beyond - pose.centres[far].x(), 64, 64) * Eigen::Isometry3d::Identity();
    const RobotPose moved = m.pose(q, placement);
    bool outside = false;
    for (size_t i = 0; i < moved.size(); ++i) outside |= map.check(moved.centres[i].data(), 0) == eodm::Status::Outside;
    EXPECT_EQ(outside, beyond > 0);
    EXPECT_EQ(eodm::robot::collides(map, moved), outside) << beyond;
    EXPECT_EQ(eodm::robot::countNotFree(map, moved) > 0, outside) << beyond;
    EXPECT_EQ(eodm::robot::collides(map, moved, SphereRule::Conservative), outside) << beyond;
  }
}

TEST(SphereCheck, EmptyMapIsFreeAnd2DMapsAreRefused) {
  SKIP_WITHOUT_PANDA();
  const RobotModel m = RobotModel::load(kPanda.string());
  RobotPlacement placement;
  placement.base = Eigen::Translation3d(32, 32, 8) * Eigen::Isometry3d::Identity();
  placement.unitsPerMetre = 20;
  const RobotPose pose = m.pose(std::vector<double>(7, 0.0), placement);

  eodmc::NodeList empty;
  empty.dimension = 3;
  empty.levels = 6;
  const eodmc::AlignedBytes emptyBytes = eodmc::serialize(eodmc::buildEodm(empty));
  const eodm::Map emptyMap = eodm::Map::view(emptyBytes.data(), emptyBytes.size());
  std::vector<SphereCheck> checks(pose.size());
  EXPECT_EQ(eodm::robot::checkSpheres(emptyMap, pose, checks.data()), 0u);
  for (const SphereCheck& c : checks) EXPECT_TRUE(std::isinf(c.distance));
  EXPECT_FALSE(eodm::robot::collides(emptyMap, pose));

  eodmc::NodeList flat;
  flat.dimension = 2;
  flat.levels = 6;
  const eodmc::AlignedBytes flatBytes = eodmc::serialize(eodmc::buildEodm(flat));
  const eodm::Map flatMap = eodm::Map::view(flatBytes.data(), flatBytes.size());
  EXPECT_THROW(eodm::robot::collides(flatMap, pose), std::invalid_argument);
  EXPECT_THROW(eodm::robot::checkSpheres(flatMap, pose, checks.data()), std::invalid_argument);
}

TEST(SphereCheck, PosingAgainAndCheckingDoNotAllocate) {
  SKIP_WITHOUT_PANDA();
  const RobotModel m = RobotModel::load(kPanda.string());
  std::mt19937 rng(7);
  const TestMap tm = randomMap(6, 30, 12, rng);
  RobotPlacement placement;
  placement.base = Eigen::Translation3d(32, 32, 8) * Eigen::Isometry3d::Identity();
  placement.unitsPerMetre = 20;
  RobotPose pose;
  std::vector<double> q = randomJoints(m, rng);
  m.pose(q.data(), placement, pose);  // sizes the pose
  std::vector<SphereCheck> checks(pose.size());
  long hits = 0;
  const long before = gAllocations.load();
  for (int i = 0; i < 100; ++i) {
    q[i % 7] += 0.1;
    m.pose(q.data(), placement, pose);
    hits += eodm::robot::collides(tm.map, pose);
    hits += static_cast<long>(eodm::robot::countNotFree(tm.map, pose));
    hits += static_cast<long>(eodm::robot::checkSpheres(tm.map, pose, checks.data()));
  }
  EXPECT_EQ(gAllocations.load() - before, 0) << "(" << hits << " hits)";
}

// What the certified motion checks found, against discrete checks every 1 mm.
struct MotionTally {
  int collisions = 0, free = 0, sampledHits = 0;
};

// One motion: certified, then sampled so that no sphere moves more than 1 mm between samples.
// Every collision the samples find, the certified check finds no later; a collision it reports
// is a sphere within the tolerance there; and its steps stay within its bound.
void compareWithSamples(const eodm::Map& map, const RobotModel& m, const RobotPlacement& placement,
                        const std::vector<double>& q0, const std::vector<double>& q1, MotionTally& tally,
                        const std::string& what) {
  static eodm::robot::MotionScratch scratch;
  const double millimetre = 1e-3 * placement.unitsPerMetre, tolerance = 1e-4 * placement.unitsPerMetre;
  const eodm::robot::MotionCheck got = eodm::robot::checkMotion(map, m, placement, q0.data(), q1.data(), scratch);
  std::vector<double> speeds(m.sphereCount()), q(m.dof());
  m.sphereSpeeds(q0.data(), q1.data(), placement, speeds.data());
  const double fastest = *std::max_element(speeds.begin(), speeds.end());
  // motion_check.hpp's bound: every step at least a rounding short of tolerance / fastest.
  EXPECT_LE(got.steps, static_cast<size_t>(2 * (fastest / tolerance * (1 + 1e-8) + 2) + 1)) << what;
  const int samples = std::max(1, static_cast<int>(std::ceil(fastest / millimetre)));
  RobotPose pose;
  double firstSampledHit = -1;
  for (int i = 0; i <= samples && firstSampledHit < 0; ++i) {
    const double t = static_cast<double>(i) / samples;
    for (size_t j = 0; j < m.dof(); ++j) q[j] = q0[j] + t * (q1[j] - q0[j]);
    m.pose(q.data(), placement, pose);
    if (eodm::robot::collides(map, pose)) firstSampledHit = t;
  }
  if (firstSampledHit >= 0) {
    ++tally.sampledHits;
    EXPECT_NE(got.status, eodm::Status::Free) << what << ": missed a sampled hit at " << firstSampledHit;
    EXPECT_LE(got.t, firstSampledHit) << what;
  }
  if (got.status == eodm::Status::Collision) {
    ++tally.collisions;
    for (size_t j = 0; j < m.dof(); ++j) q[j] = q0[j] + got.t * (q1[j] - q0[j]);
    m.pose(q.data(), placement, pose);
    bool within = false;
    for (size_t i = 0; i < pose.size(); ++i)
      within |= map.collides(pose.centres[i].data(), pose.radii[i] + tolerance * (1 + 1e-9), eodm::Metric::Euclidean);
    EXPECT_TRUE(within) << what << ": no sphere within the tolerance at t " << got.t;
  } else if (got.status == eodm::Status::Free) {
    ++tally.free;
  }
}

// The speed bounds the certified check steps by, against the spheres' motion itself: along
// random straight motions, sampled finely, no centre moves farther between two samples than
// sphereSpeeds allows, nor from a pose farther within h than either of sphereTravelNear's two
// bounds, a h + b h^2 / 2 and velocity h + change h^2 / 2. No centre's second difference over
// three samples exceeds sphereSpeeds' bound of its change times dt^2 (the mean of x'' over a hat of that
// area), and between the two ends of random spans, short and long, no centre strays farther
// from their midpoint than pathReach allows, nor a body's centre (the mean of its spheres').
// The robots: the Panda, the UR5 (three parallel joints in a row) and a hand-made chain with
// parallel joints, a prismatic joint between two of them, a joint nearly parallel to its
// parent's (off by 1e-7 rad), a turned fixed joint and an axis off the frame's axes.
void checkSpeedBounds(const RobotModel& m, const std::string& what, std::mt19937& rng) {
  RobotPlacement placement;
  placement.unitsPerMetre = 20;
  placement.base = Eigen::Translation3d(3, -2, 5) * Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized());
  const size_t n = m.sphereCount();
  std::vector<double> speeds(n), changes(n), q(m.dof());
  RobotPose previous, pose, at;
  constexpr int kSamples = 4000;
  std::vector<Eigen::Vector3d> path((kSamples + 1) * n);  // every sample's centres
  for (int motion = 0; motion < 40; ++motion) {
    std::vector<double> q0 = randomJoints(m, rng), q1 = randomJoints(m, rng);
    if (motion % 2)
      for (size_t j = 0; j < m.dof(); ++j) q1[j] = q0[j] + 0.1 * (q1[j] - q0[j]);
    m.sphereSpeeds(q0.data(), q1.data(), placement, speeds.data(), changes.data());
    const double dt = 1.0 / kSamples;
    // sphereTravelNear at a random t, over the next 200 samples.
    const int from = static_cast<int>(rng() % (kSamples - 200));
    for (size_t j = 0; j < m.dof(); ++j) q[j] = q0[j] + from * dt * (q1[j] - q0[j]);
    m.pose(q.data(), placement, at);
    std::vector<RobotModel::NearTravel> near(m.sphereCount());
    for (size_t i = 0; i < m.sphereCount(); ++i) near[i] = m.sphereTravelNear(i, at, q0.data(), q1.data(), placement);
    int failures = 0;
    for (int k = 0; k <= kSamples && failures < 5; ++k) {
      for (size_t j = 0; j < m.dof(); ++j) q[j] = q0[j] + k * dt * (q1[j] - q0[j]);
      m.pose(q.data(), placement, pose);
      std::copy(pose.centres.begin(), pose.centres.end(), path.begin() + k * n);
      for (size_t i = 0; i < pose.size() && k > 0; ++i) {
        const double moved = (pose.centres[i] - previous.centres[i]).norm();
        if (moved > speeds[i] * dt * (1 + 1e-9) + 1e-12) {
          ADD_FAILURE() << what << " motion " << motion << " sphere " << i << ": moved " << moved << " in dt, bound " << speeds[i] * dt;
          ++failures;
        }
      }
      if (k > from && k <= from + 200) {
        const double h = (k - from) * dt;
        for (size_t i = 0; i < pose.size(); ++i) {
          const double away = (pose.centres[i] - at.centres[i]).norm();
          const double lengths = near[i].a * h + 0.5 * near[i].b * h * h;
          const double vectors = near[i].velocity * h + 0.5 * near[i].change * h * h;
          if (away > std::min(lengths, vectors) * (1 + 1e-9) + 1e-12) {
            ADD_FAILURE() << what << " motion " << motion << " sphere " << i << ": " << away << " from t " << from * dt
                          << " after " << h << ", bounds " << lengths << " and " << vectors;
            ++failures;
          }
        }
      }
      std::swap(previous, pose);
    }
    for (int k = 1; k < kSamples && failures < 5; ++k) {
      for (size_t i = 0; i < n; ++i) {
        const double bend = (path[(k + 1) * n + i] - 2 * path[k * n + i] + path[(k - 1) * n + i]).norm();
        if (bend > changes[i] * dt * dt * (1 + 1e-6) + 1e-11) {
          ADD_FAILURE() << what << " motion " << motion << " sphere " << i << ": second difference " << bend
                        << " at t " << k * dt << ", bound " << changes[i] * dt * dt;
          ++failures;
        }
      }
    }
    // Spans of 1 to 4000 samples (a step of the check is a few hundred).
    for (int span = 0; span < 24 && failures < 5; ++span) {
      const int length = std::clamp(static_cast<int>(std::pow(kSamples, (span % 8) / 7.0)), 1, kSamples);
      const int first = static_cast<int>(rng() % (kSamples - length + 1)), last = first + length;
      const double h = length * dt;
      for (size_t i = 0; i < n; ++i) {
        const Eigen::Vector3d &from = path[first * n + i], &to = path[last * n + i];
        const Eigen::Vector3d mid = 0.5 * (from + to);
        const double reach = eodm::robot::pathReach((to - from).norm(), changes[i], h);
        double farthest = 0;
        for (int k = first; k <= last; ++k) farthest = std::max(farthest, (path[k * n + i] - mid).norm());
        if (farthest > reach * (1 + 1e-9) + 1e-12) {
          ADD_FAILURE() << what << " motion " << motion << " sphere " << i << ": strays " << farthest << " from the midpoint of ["
                        << first * dt << ", " << last * dt << "], pathReach " << reach;
          ++failures;
        }
      }
      // A body's ball is centred on the mean of its spheres' centres, whose velocity changes no
      // faster than the fastest of theirs.
      for (size_t b = 0; b < m.bodyCount(); ++b) {
        const auto centreAt = [&](int k) {
          Eigen::Vector3d sum = Eigen::Vector3d::Zero();
          int count = 0;
          for (size_t i = 0; i < n; ++i)
            if (static_cast<size_t>(m.sphereBody(i)) == b) sum += path[k * n + i], ++count;
          return count > 0 ? Eigen::Vector3d(sum / count) : sum;
        };
        double change = 0;
        for (size_t i = 0; i < n; ++i)
          if (static_cast<size_t>(m.sphereBody(i)) == b) change = std::max(change, changes[i]);
        const Eigen::Vector3d from = centreAt(first), to = centreAt(last), mid = 0.5 * (from + to);
        const double reach = eodm::robot::pathReach((to - from).norm(), change, h);
        double farthest = 0;
        for (int k = first; k <= last; ++k) farthest = std::max(farthest, (centreAt(k) - mid).norm());
        if (farthest > reach * (1 + 1e-9) + 1e-12) {
          ADD_FAILURE() << what << " motion " << motion << " body " << b << ": its centre strays " << farthest
                        << " from the midpoint of [" << first * dt << ", " << last * dt << "], pathReach " << reach;
          ++failures;
        }
      }
    }
  }
}

TEST(MotionCheck, SpeedBoundsHoldAlongMotions) {
  std::mt19937 rng(17);
  UrdfDir dir;
  const std::string limit = "<limit lower=\"-3.1\" upper=\"3.1\" effort=\"1\" velocity=\"1\"/>";
  const std::string text = urdf(
      sphereLink("base", "0 0 0", 0.1) + sphereLink("l1", "0.1 0.2 0.3", 0.1) + sphereLink("l2", "0.4 0 0.1", 0.05) +
      sphereLink("l3", "0.3 -0.1 0", 0.05) + sphereLink("l4", "0.2 0.1 0.1", 0.05) + sphereLink("l5", "0.1 0.3 -0.2", 0.05) +
      sphereLink("l5b", "0 0.1 0.2", 0.04) + sphereLink("l6", "0.05 0 0.15", 0.03) +
      joint("j1", "revolute", "base", "l1", "0 0 0.2", "0 0 0", "<axis xyz=\"0 0 1\"/>" + limit) +
      joint("j2", "revolute", "l1", "l2", "0 0.15 0.1", "0 1.5707963267948966 0", "<axis xyz=\"0 1 0\"/>" + limit) +
      joint("j3", "revolute", "l2", "l3", "0.4 0 0.05", "0 0 0", "<axis xyz=\"0 1 0\"/>" + limit) +
      joint("j4", "prismatic", "l3", "l4", "0.3 0 0", "0 0 0",
            "<axis xyz=\"1 0 0\"/><limit lower=\"-0.2\" upper=\"0.5\" effort=\"1\" velocity=\"1\"/>") +
      joint("j5", "revolute", "l4", "l5", "0.1 0.05 0", "0.0000001 0 0", "<axis xyz=\"0 1 0\"/>" + limit) +
      joint("j5b", "fixed", "l5", "l5b", "0.1 0 0.1", "0.3 0.2 0.1", "") +
      joint("j6", "continuous", "l5b", "l6", "0.1 0.1 0", "0 0 0", "<axis xyz=\"0.6 0.8 0\"/>"));
  checkSpeedBounds(RobotModel::load(dir.write("parallel.urdf", text)), "hand-made chain", rng);
  if (fs::exists(kPanda)) checkSpeedBounds(RobotModel::load(kPanda.string()), "Panda", rng);
  if (fs::exists(kUr5)) checkSpeedBounds(RobotModel::load(kUr5.string()), "UR5", rng);
}

TEST(MotionCheck, NeverMissesWhatOneMillimetreSamplesFind) {
  SKIP_WITHOUT_SHARED();
  const RobotModel panda = RobotModel::load(kPanda.string()), ur5 = RobotModel::load(kUr5.string());
  std::mt19937 rng(11);
  RobotPlacement placement;
  placement.base = Eigen::Translation3d(32, 32, 24) * Eigen::Isometry3d::Identity();
  placement.unitsPerMetre = 20;  // 5 cm voxels
  MotionTally tally;
  for (int mapIndex = 0; mapIndex < 14; ++mapIndex) {
    // The UR5 on every third map: its three parallel joints take the bounds' parallel rule.
    const RobotModel& m = mapIndex % 3 == 2 ? ur5 : panda;
    const TestMap tm = randomMap(6, 10 + (mapIndex % 10) * 4, 10, rng);
    for (int k = 0; k < 12; ++k) {
      std::vector<double> q0 = randomJoints(m, rng), q1 = randomJoints(m, rng);
      if (k % 2)  // short motions too: a tenth of the way
        for (size_t j = 0; j < m.dof(); ++j) q1[j] = q0[j] + 0.1 * (q1[j] - q0[j]);
      compareWithSamples(tm.map, m, placement, q0, q1, tally, "map " + std::to_string(mapIndex) + " motion " + std::to_string(k));
    }
  }
  EXPECT_GT(tally.collisions, 10);
  EXPECT_GT(tally.free, 10);
  EXPECT_GT(tally.sampledHits, 10);
}

// The same through a real scan (geb079, 8 cm voxels): the Panda at free places of the scan.
TEST(MotionCheck, RandomMotionsThroughARealScan) {
  SKIP_WITHOUT_SHARED();
  const fs::path scan = fs::path(EODM_SHARED_DIR) / "maps" / "octomap" / "geb079.bt";
  if (!fs::exists(scan)) GTEST_SKIP() << scan.string() << " not found (the ../shared test data is absent)";
  eodm::test::ScratchDir dir;
  const eodm::test::RunResult built = dir.eodmc("build " + eodm::test::quote(scan.string()) + " -o " +
                                                eodm::test::quote((dir / "geb079.eodm").string()));
  ASSERT_EQ(built.status, 0) << built.err;
  const eodm::Map map = eodm::Map::open((dir / "geb079.eodm").string());
  const RobotModel m = RobotModel::load(kPanda.string());
  double lo[3], hi[3];
  map.extent(lo, hi);
  std::mt19937 rng(13);
  MotionTally tally;
  RobotPose pose;
  int placed = 0;
  for (int tries = 0; tries < 2000 && placed < 6; ++tries) {
    RobotPlacement placement;
    Eigen::Vector3d base;
    for (int a = 0; a < 3; ++a) base[a] = std::uniform_real_distribution<double>(lo[a] + 1.2, hi[a] - 1.2)(rng);
    placement.base = Eigen::Translation3d(base) * Eigen::Isometry3d::Identity();
    const std::vector<double> home(m.dof(), 0.0);
    m.pose(home.data(), placement, pose);
    if (map.distance(base.data()) < 0.3 || eodm::robot::collides(map, pose)) continue;
    ++placed;
    for (int k = 0; k < 6; ++k) {
      std::vector<double> q0 = randomJoints(m, rng), q1 = randomJoints(m, rng);
      if (k % 2)
        for (size_t j = 0; j < m.dof(); ++j) q1[j] = q0[j] + 0.1 * (q1[j] - q0[j]);
      compareWithSamples(map, m, placement, q0, q1, tally, "base " + std::to_string(placed) + " motion " + std::to_string(k));
    }
  }
  EXPECT_EQ(placed, 6);
  EXPECT_GT(tally.collisions + tally.free, 20);
}

// Contact counts as collision for a robot's sphere too: one exactly touching a box's face (the
// distance equal to the radius, exact in binary) collides, one a hair smaller does not.
TEST(SphereCheck, ASphereExactlyTouchingCollides) {
  eodmc::NodeList list;
  list.dimension = 3;
  list.levels = 5;
  const uint32_t lo[3] = {10, 10, 10}, hi[3] = {14, 14, 14};
  eodm::test::addBox(list, lo, hi);
  eodmc::AlignedBytes bytes = eodmc::serialize(eodmc::buildEodm(list));
  const eodm::Map map = eodm::Map::view(bytes.data(), bytes.size());
  RobotPose pose;
  pose.centres = {Eigen::Vector3d(16.5, 12, 12), Eigen::Vector3d(2, 2, 2)};
  for (SphereRule rule : {SphereRule::Exact, SphereRule::Conservative}) {
    pose.radii = {2.5, 0.5};  // the first touches the face x = 14
    EXPECT_TRUE(eodm::robot::collides(map, pose, rule));
    EXPECT_EQ(eodm::robot::countNotFree(map, pose, rule), 1u);
    SphereCheck checks[2];
    eodm::robot::checkSpheres(map, pose, checks, rule);
    EXPECT_EQ(checks[0].status, SphereStatus::Collision);  // touching, not near
    EXPECT_EQ(checks[1].status, SphereStatus::Free);
    pose.radii = {2.5 - 1.0 / 1024, 0.5};
    if (rule == SphereRule::Exact) {
      EXPECT_FALSE(eodm::robot::collides(map, pose, rule));
    }
  }
}

// A still motion (q0 = q1, every sphere's speed 0) is the pose's check with the tolerance: the
// Panda moved along x until its sphere nearest a wall has clearance c collides for c = 0 and
// c = tolerance / 2, and is free for c = 2 tolerance (every other sphere is farther).
TEST(MotionCheck, AStillMotionWithinTheToleranceCollides) {
  SKIP_WITHOUT_PANDA();
  const uint32_t lo[3] = {40, 0, 0}, hi[3] = {48, 64, 64};  // a wall: the distance is 40 - x
  const TestMap wall = oneBoxMap(lo, hi);
  const eodm::Map& map = wall.map;
  const RobotModel m = RobotModel::load(kPanda.string());
  const std::vector<double>& q = kReachingPose;
  RobotPlacement placement;
  placement.unitsPerMetre = 20;
  const double tolerance = 1e-4 * placement.unitsPerMetre;
  placement.base = Eigen::Translation3d(20, 32, 20) * Eigen::Isometry3d::Identity();
  const RobotPose pose = m.pose(q, placement);
  double gap = 1e300;  // the least clearance to the wall at this base
  for (size_t i = 0; i < pose.size(); ++i) {
    ASSERT_LT(pose.centres[i].x() + pose.radii[i], 40.0);
    gap = std::min(gap, 40.0 - pose.centres[i].x() - pose.radii[i]);
  }
  for (const double clearance : {0.0, 0.5 * tolerance, 2 * tolerance}) {
    RobotPlacement moved = placement;
    moved.base = Eigen::Translation3d(20 + gap - clearance, 32, 20) * Eigen::Isometry3d::Identity();
    const eodm::robot::MotionCheck got = eodm::robot::checkMotion(map, m, moved, q, q);
    EXPECT_EQ(got.status, clearance <= tolerance ? eodm::Status::Collision : eodm::Status::Free)
        << "clearance " << clearance;
    if (got.status == eodm::Status::Collision) {
      EXPECT_EQ(got.t, 0.0);
    }
  }
}

// At the map's face: a body whose ball (or whose spheres) reaches past the extent while every
// centre is inside is not Outside, and a centre a hair outside is, still or moving; motions
// along the face never miss what 1 mm samples find.
TEST(MotionCheck, ACentrePastTheFaceIsOutsideAndABallPastItIsNot) {
  SKIP_WITHOUT_PANDA();
  const uint32_t lo[3] = {0, 0, 0}, hi[3] = {64, 64, 2};  // a floor; everything else free
  const TestMap floor = oneBoxMap(lo, hi);
  const eodm::Map& map = floor.map;
  const RobotModel m = RobotModel::load(kPanda.string());
  const std::vector<double>& q = kReachingPose;
  RobotPlacement placement;
  placement.unitsPerMetre = 20;
  placement.base = Eigen::Translation3d(32, 32, 20) * Eigen::Isometry3d::Identity();
  const RobotPose pose = m.pose(q, placement);
  double farthest = -1e300;  // the largest x of a centre at this base
  for (size_t i = 0; i < pose.size(); ++i) farthest = std::max(farthest, pose.centres[i].x());
  const double tolerance = 1e-4 * placement.unitsPerMetre;  // a centre this near the face is leaving
  for (const double past : {-3 * tolerance, 1e-3}) {
    RobotPlacement moved = placement;
    moved.base = Eigen::Translation3d(32 + 64 - farthest + past, 32, 20) * Eigen::Isometry3d::Identity();
    const eodm::robot::MotionCheck still = eodm::robot::checkMotion(map, m, moved, q, q);
    EXPECT_EQ(still.status, past > 0 ? eodm::Status::Outside : eodm::Status::Free) << "past " << past;
    std::vector<double> q1 = q;
    q1[0] += 0.2;  // joint 1 swings the arm along the face
    const eodm::robot::MotionCheck moving = eodm::robot::checkMotion(map, m, moved, q1, q);
    EXPECT_EQ(moving.status, past > 0 ? eodm::Status::Outside : eodm::Status::Free) << "past " << past;
  }
  std::mt19937 rng(17);
  MotionTally tally;
  for (int k = 0; k < 40; ++k) {
    RobotPlacement moved = placement;
    moved.base = Eigen::Translation3d(32 + 64 - farthest + std::uniform_real_distribution<double>(-4, 1)(rng), 32, 20) *
                 Eigen::Isometry3d::Identity();
    std::vector<double> q0 = q, q1 = q;
    for (size_t j = 0; j < m.dof(); ++j) q1[j] += std::uniform_real_distribution<double>(-0.4, 0.4)(rng);
    compareWithSamples(map, m, moved, q0, q1, tally, "motion " + std::to_string(k));
  }
  EXPECT_GT(tally.sampledHits, 5);
  EXPECT_GT(tally.free, 5);
}

TEST(MotionCheck, BadInputIsRefusedAndScratchIsReused) {
  SKIP_WITHOUT_SHARED();
  const RobotModel m = RobotModel::load(kPanda.string());
  std::mt19937 rng(12);
  const TestMap tm = randomMap(6, 10, 8, rng);
  RobotPlacement placement;
  placement.base = Eigen::Translation3d(32, 32, 8) * Eigen::Isometry3d::Identity();
  placement.unitsPerMetre = 20;
  const std::vector<double> q0 = randomJoints(m, rng), q1 = randomJoints(m, rng);
  EXPECT_THROW(eodm::robot::checkMotion(tm.map, m, placement, q0, std::vector<double>(6, 0.0)), std::invalid_argument);
  std::vector<double> bad = q1;
  bad[3] = std::nan("");
  EXPECT_THROW(eodm::robot::checkMotion(tm.map, m, placement, q0, bad), std::invalid_argument);
  bad[3] = std::numeric_limits<double>::infinity();
  EXPECT_THROW(eodm::robot::checkMotion(tm.map, m, placement, q0, bad), std::invalid_argument);
  EXPECT_THROW(eodm::robot::checkMotion(tm.map, m, placement, q0, q1, 0.0), std::invalid_argument);
  // A base far outside the map: Outside at once.
  RobotPlacement away = placement;
  away.base = Eigen::Translation3d(1e6, 0, 0) * Eigen::Isometry3d::Identity();
  EXPECT_EQ(eodm::robot::checkMotion(tm.map, m, away, q0, q1).status, eodm::Status::Outside);
  // A second check with the same scratch allocates nothing.
  eodm::robot::MotionScratch scratch;
  eodm::robot::checkMotion(tm.map, m, placement, q0.data(), q1.data(), scratch);
  const long before = gAllocations.load();
  eodm::robot::checkMotion(tm.map, m, placement, q1.data(), q0.data(), scratch);
  EXPECT_EQ(gAllocations.load() - before, 0);
}

}  // namespace
