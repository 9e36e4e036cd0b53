// An OMPL planner for a spherical robot through a compiled map or an atlas directory, with EODM
// as its collision checker (or FCL's OcTree checker, as MoveIt uses, for comparison on the same
// map and seed). An atlas answers as its single map, so a plan through it is the single map's
// plan for the same seed, however many tiles it crosses (test_planner.sh checks it).
//
//   ompl_planner MAP.eodm|ATLAS_DIR [--octomap MAP.bt] [--checker eodm|fcl] [--motion exact|clearance|discrete]
//                [--radius R] [--seed N]
//                [--bounds x0,y0,z0,x1,y1,z1] [--start x,y,z --goal x,y,z] [--time SECONDS] [--planner rrtconnect|prm]
//                [--path-out FILE]
//
// It prints the path and how many collision checks the planner made and how long they took,
// as a share of the planning time. examples/ompl_planner/run.sh runs both checkers on
// fr_078_tidyup; docs/embedding.md has its output.
#include <CLI/CLI.hpp>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <sys/stat.h>

#include "eodm/atlas.hpp"
#include "eodm/eodm.hpp"
#include "eodm_checkers.hpp"
#include "planning_run.hpp"
#ifdef EODM_EXAMPLE_HAVE_FCL
#include "fcl_checker.hpp"
#endif
#include <octomap/OcTree.h>

namespace ob = ompl::base;
namespace og = ompl::geometric;
using eodm::examples::CheckStats;

namespace {

using Point = std::array<double, 3>;

struct Box {
  Point lo, hi;
};

// The planning bounds: the map's extent, cut to the OctoMap's mapped extent when it is given.
template <class Space>
Box planningBounds(const Space& map, const octomap::OcTree* tree) {
  Box b;
  map.extent(b.lo.data(), b.hi.data());
  if (tree) {
    double lo[3], hi[3];
    tree->getMetricMin(lo[0], lo[1], lo[2]);
    tree->getMetricMax(hi[0], hi[1], hi[2]);
    for (int a = 0; a < 3; ++a) b.lo[a] = std::max(b.lo[a], lo[a]), b.hi[a] = std::min(b.hi[a], hi[a]);
  }
  return b;
}

// Start and goal when none is given: of 400 seeded samples certainly free for the robot (with
// a margin of one radius), the two farthest apart.
template <class Space>
std::pair<Point, Point> farthestFreePair(const Space& map, const Box& bounds, double radius, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<Point> free;
  for (int i = 0; i < 20000 && free.size() < 400; ++i) {
    Point p;
    for (int a = 0; a < 3; ++a) p[a] = std::uniform_real_distribution<double>(bounds.lo[a], bounds.hi[a])(rng);
    if (eodm::examples::clearanceOf(map, p.data(), 2 * radius) > 0) free.push_back(p);
  }
  if (free.size() < 2) throw std::runtime_error("no free start and goal found: give --start and --goal");
  std::pair<Point, Point> best{free[0], free[1]};
  double bestDistance = -1;
  for (size_t i = 0; i < free.size(); ++i)
    for (size_t j = i + 1; j < free.size(); ++j) {
      double s = 0;
      for (int a = 0; a < 3; ++a) s += (free[i][a] - free[j][a]) * (free[i][a] - free[j][a]);
      if (s > bestDistance) bestDistance = s, best = {free[i], free[j]};
    }
  return best;
}

Point parsePoint(const std::string& text, const char* what) {
  Point p;
  if (std::sscanf(text.c_str(), "%lf,%lf,%lf", &p[0], &p[1], &p[2]) != 3)
    throw std::runtime_error(std::string(what) + " '" + text + "': expected x,y,z");
  return p;
}

struct Options {
  std::string mapPath, octomapPath, checker = "eodm", plannerName = "rrtconnect", startText, goalText, pathOut,
      boundsText, motion = "clearance";
  double radius = 0, timeLimit = 10, resolution = 0;
  unsigned seed = 1;
};

bool isDirectory(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

template <class Space>
int plan(const Space& map, Options o) {
  if (map.dimension() != 3) throw std::runtime_error(o.mapPath + ": a 3D map is needed");
  if (o.radius <= 0) o.radius = 2 * map.voxelSize();
  if (o.resolution <= 0) o.resolution = 0.5 * map.voxelSize();
  std::shared_ptr<const octomap::OcTree> tree;
  if (!o.octomapPath.empty()) {
    auto t = std::make_shared<octomap::OcTree>(0.1);
    if (!t->readBinary(o.octomapPath)) throw std::runtime_error(o.octomapPath + ": not a readable OctoMap .bt file");
    tree = t;
  }
  if (o.checker == "fcl" && !tree) throw std::runtime_error("--checker fcl needs --octomap MAP.bt");

  Box bounds = planningBounds(map, tree.get());
  if (!o.boundsText.empty()) {
    Box b;
    if (std::sscanf(o.boundsText.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf", &b.lo[0], &b.lo[1], &b.lo[2], &b.hi[0], &b.hi[1],
                    &b.hi[2]) != 6)
      throw std::runtime_error("--bounds '" + o.boundsText + "': expected xmin,ymin,zmin,xmax,ymax,zmax");
    for (int a = 0; a < 3; ++a)
      if (!(b.lo[a] < b.hi[a])) throw std::runtime_error("--bounds '" + o.boundsText + "': an empty box");
    bounds = b;
  }
  auto [start, goal] = farthestFreePair(map, bounds, o.radius, o.seed);
  if (!o.startText.empty()) start = parsePoint(o.startText, "--start");
  if (!o.goalText.empty()) goal = parsePoint(o.goalText, "--goal");

  auto space = std::make_shared<ob::RealVectorStateSpace>(3);
  ob::RealVectorBounds ompBounds(3);
  for (int a = 0; a < 3; ++a) ompBounds.setLow(a, bounds.lo[a]), ompBounds.setHigh(a, bounds.hi[a]);
  space->setBounds(ompBounds);
  og::SimpleSetup ss(space);
  const ob::SpaceInformationPtr si = ss.getSpaceInformation();
  CheckStats stats;
  if (o.checker == "eodm") {
    ss.setStateValidityChecker(std::make_shared<eodm::examples::EodmStateValidityChecker<Space>>(si, map, o.radius, stats));
    if (o.motion == "exact")
      si->setMotionValidator(std::make_shared<eodm::examples::ExactMotionValidator<Space>>(si, map, o.radius, stats));
    else if (o.motion == "clearance")
      si->setMotionValidator(std::make_shared<eodm::examples::ClearanceMotionValidator<Space>>(si, map, o.radius, stats));
    else
      si->setStateValidityCheckingResolution(o.resolution / space->getMaximumExtent());
  } else {
#ifdef EODM_EXAMPLE_HAVE_FCL
    ss.setStateValidityChecker(std::make_shared<eodm::examples::FclStateValidityChecker>(si, tree, o.radius, stats));
    si->setStateValidityCheckingResolution(o.resolution / space->getMaximumExtent());
#else
    throw std::runtime_error("built without FCL (libfcl-dev)");
#endif
  }
  ob::ScopedState<> s(space), g(space);
  for (int a = 0; a < 3; ++a) s[a] = start[a], g[a] = goal[a];
  ss.setStartAndGoalStates(s, g);
  std::printf("planner %s, checker %s, seed %u, radius %g\n", o.plannerName.c_str(),
              o.checker == "eodm" ? (o.motion == "exact"       ? "eodm (Euclidean distance > r; exact swept-sphere motions)"
                                   : o.motion == "clearance" ? "eodm (Euclidean distance > r; clearance-stepping motions)"
                                                           : "eodm (Euclidean distance > r; discrete motions)")
                                : "fcl (fcl::Sphere vs fcl::OcTree; discrete motions)",
              o.seed, o.radius);
  std::printf("start %.4f %.4f %.4f\ngoal  %.4f %.4f %.4f\n", start[0], start[1], start[2], goal[0], goal[1], goal[2]);
  eodm::examples::RunOptions run;
  run.planner = o.plannerName;
  run.timeLimit = o.timeLimit;
  run.pathOut = o.pathOut;
  return eodm::examples::solveAndReport(ss, stats, run);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Plans for a spherical robot through an EODM map with OMPL"};
  Options o;
  auto& [mapPath, octomapPath, checker, plannerName, startText, goalText, pathOut, boundsText, motion, radius, timeLimit,
         resolution, seed] = o;
  app.add_option("map", mapPath, "the compiled map (.eodm) or an atlas directory (eodmc atlas build)")->required();
  app.add_option("--octomap", octomapPath, "the .bt it was compiled from: planning bounds, and needed by --checker fcl");
  app.add_option("--checker", checker, "eodm (exact Euclidean distance) or fcl (fcl::OcTree, as MoveIt)")
      ->check(CLI::IsMember({"eodm", "fcl"}));
  app.add_option("--motion", motion,
                 "eodm: exact (the swept sphere, Map::collides(a, b, r)), clearance (steps of the distance minus the "
                 "radius) or discrete (OMPL's sampling, as fcl)")
      ->check(CLI::IsMember({"exact", "clearance", "discrete"}));
  app.add_option("--planner", plannerName, "rrtconnect or prm")->check(CLI::IsMember({"rrtconnect", "prm"}));
  app.add_option("--radius", radius, "robot radius in world units (default: 2 voxels)");
  app.add_option("--bounds", boundsText, "xmin,ymin,zmin,xmax,ymax,zmax: the planning box (default: the mapped extent)");
  app.add_option("--start", startText, "x,y,z (default: see farthestFreePair)");
  app.add_option("--goal", goalText, "x,y,z");
  app.add_option("--seed", seed, "OMPL's and the start/goal sampler's seed");
  app.add_option("--time", timeLimit, "planning time limit, seconds");
  app.add_option("--resolution", resolution, "fcl: motion checking step in world units (default: half a voxel)");
  app.add_option("--path-out", pathOut, "write the path's states, one 'x y z' line each");
  CLI11_PARSE(app, argc, argv);

  try {
    ompl::RNG::setSeed(seed);  // before any OMPL object draws a seed
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    if (isDirectory(o.mapPath)) return plan(eodm::Atlas::open(o.mapPath), o);
    return plan(eodm::Map::open(o.mapPath), o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ompl_planner: error: %s\n", e.what());
    return 1;
  }
}
