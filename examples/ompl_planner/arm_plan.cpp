// The planner example for a robot arm: OMPL's RRTConnect (or PRM) in the joint space of a
// spherized URDF (the Panda of ../shared/maps/robots/), mounted at a given point of a compiled
// map, with every pose checked by eodm::robot against the map.
//
//   ompl_arm_planner MAP.eodm URDF --base x,y,z [--units-per-metre S] [--seed N] [--time SECONDS]
//                    [--checker eodm|fcl --octomap MAP.bt] [--motion certified|discrete] [--planner rrtconnect|prm]
//                    [--resolution R]
//                    [--path-out FILE]
//
// --checker fcl checks the same poses with FCL as MoveIt would (needs --octomap).
//
// Start and goal: of up to 200 seeded free configurations (free by EODM's exact check, as FCL
// would find them) within the joint limits, the two
// farthest apart in joint space. Prints the path (joint values) and the collision checking
// statistics, like ompl_planner (planning_run.hpp).
#include <CLI/CLI.hpp>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "arm_checker.hpp"
#include "planning_run.hpp"
#include "eodm/eodm.hpp"
#include "eodm/robot/robot_model.hpp"
#include "eodm/robot/sphere_check.hpp"
#include <octomap/OcTree.h>

namespace ob = ompl::base;
namespace og = ompl::geometric;

int main(int argc, char** argv) {
  CLI::App app{"Plans for a spherized robot arm through an EODM map with OMPL"};
  std::string mapPath, urdfPath, baseText, plannerName = "rrtconnect", pathOut, checker = "eodm", octomapPath,
      motion = "discrete";
  double unitsPerMetre = 1, timeLimit = 10, resolution = 0.01;
  unsigned seed = 1;
  app.add_option("map", mapPath, "the compiled map (.eodm)")->required();
  app.add_option("urdf", urdfPath, "a URDF with sphere collision geometry")->required();
  app.add_option("--base", baseText, "x,y,z: the arm's base in map units")->required();
  app.add_option("--units-per-metre", unitsPerMetre, "map units per URDF metre (1 for OctoMap maps)");
  app.add_option("--checker", checker, "eodm, or fcl (one fcl::Sphere per sphere against fcl::OcTree, as MoveIt)")
      ->check(CLI::IsMember({"eodm", "fcl"}));
  app.add_option("--motion", motion,
                 "eodm: certified (eodm::robot::checkMotion: no contact missed between states) or discrete "
                 "(OMPL's sampling at --resolution, as fcl)")
      ->check(CLI::IsMember({"certified", "discrete"}));
  app.add_option("--octomap", octomapPath, "the .bt the map was compiled from (needed by --checker fcl)");
  app.add_option("--planner", plannerName, "rrtconnect or prm")->check(CLI::IsMember({"rrtconnect", "prm"}));
  app.add_option("--seed", seed, "OMPL's and the start/goal sampler's seed");
  app.add_option("--time", timeLimit, "planning time limit, seconds");
  app.add_option("--resolution", resolution, "motion checking step, as a fraction of the joint space's extent");
  app.add_option("--path-out", pathOut, "write the path's states, one line of joint values each");
  CLI11_PARSE(app, argc, argv);

  try {
    ompl::RNG::setSeed(seed);
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    const eodm::Map map = eodm::Map::open(mapPath);
    const eodm::robot::RobotModel arm = eodm::robot::RobotModel::load(urdfPath);
    eodm::robot::RobotPlacement placement;
    placement.unitsPerMetre = unitsPerMetre;
    double b[3];
    if (std::sscanf(baseText.c_str(), "%lf,%lf,%lf", &b[0], &b[1], &b[2]) != 3)
      throw std::runtime_error("--base '" + baseText + "': expected x,y,z");
    placement.base.translation() << b[0], b[1], b[2];

    const size_t dof = arm.dof();
    auto space = std::make_shared<ob::RealVectorStateSpace>(static_cast<unsigned>(dof));
    ob::RealVectorBounds bounds(static_cast<unsigned>(dof));
    for (size_t j = 0; j < dof; ++j) bounds.setLow(j, arm.joints()[j].lower), bounds.setHigh(j, arm.joints()[j].upper);
    space->setBounds(bounds);

    // Start and goal from the seed, before OMPL draws anything of its own.
    std::mt19937 rng(seed);
    std::vector<std::vector<double>> free;
    eodm::robot::RobotPose pose;
    for (int i = 0; i < 20000 && free.size() < 200; ++i) {
      std::vector<double> q(dof);
      for (size_t j = 0; j < dof; ++j)
        q[j] = std::uniform_real_distribution<double>(arm.joints()[j].lower, arm.joints()[j].upper)(rng);
      arm.pose(q.data(), placement, pose);
      if (!eodm::robot::collides(map, pose)) free.push_back(q);
    }
    if (free.size() < 2) throw std::runtime_error("fewer than two free configurations at this base: move --base");
    size_t si0 = 0, si1 = 1;
    double best = -1;
    for (size_t i = 0; i < free.size(); ++i)
      for (size_t k = i + 1; k < free.size(); ++k) {
        double s = 0;
        for (size_t j = 0; j < dof; ++j) s += (free[i][j] - free[k][j]) * (free[i][j] - free[k][j]);
        if (s > best) best = s, si0 = i, si1 = k;
      }

    og::SimpleSetup ss(space);
    const ob::SpaceInformationPtr si = ss.getSpaceInformation();
    eodm::examples::CheckStats stats;
    if (checker == "eodm") {
      ss.setStateValidityChecker(
          std::make_shared<eodm::examples::ArmStateValidityChecker>(si, map, arm, placement, stats));
      if (motion == "certified")
        si->setMotionValidator(std::make_shared<eodm::examples::ArmMotionValidator>(si, map, arm, placement, stats));
    } else {
#ifdef EODM_EXAMPLE_HAVE_FCL
      if (octomapPath.empty()) throw std::runtime_error("--checker fcl needs --octomap MAP.bt");
      auto tree = std::make_shared<octomap::OcTree>(0.1);
      if (!tree->readBinary(octomapPath)) throw std::runtime_error(octomapPath + ": not a readable OctoMap .bt file");
      ss.setStateValidityChecker(
          std::make_shared<eodm::examples::FclArmValidityChecker>(si, tree, arm, placement, stats));
#else
      throw std::runtime_error("built without FCL (libfcl-dev)");
#endif
    }
    si->setStateValidityCheckingResolution(resolution);
    ob::ScopedState<> start(space), goal(space);
    for (size_t j = 0; j < dof; ++j) start[j] = free[si0][j], goal[j] = free[si1][j];
    ss.setStartAndGoalStates(start, goal);
    std::printf("planner %s, checker %s, robot %s (%zu joints, %zu spheres) at %g %g %g, seed %u\n",
                plannerName.c_str(),
                checker != "eodm"      ? "fcl (fcl::Sphere per sphere vs fcl::OcTree; discrete motions)"
                : motion == "certified" ? "eodm (eodm::robot, exact Euclidean check; certified motions)"
                                        : "eodm (eodm::robot, exact Euclidean check; discrete motions)",
                arm.name().c_str(), dof, arm.sphereCount(), b[0], b[1], b[2], seed);
    eodm::examples::RunOptions run;
    run.planner = plannerName;
    run.timeLimit = timeLimit;
    run.pathOut = pathOut;
    run.stateWord = "pose";
    run.queryWord = "sphere";
    run.queriesAreBounds = checker == "eodm";
    return eodm::examples::solveAndReport(ss, stats, run);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ompl_arm_planner: error: %s\n", e.what());
    return 1;
  }
}
