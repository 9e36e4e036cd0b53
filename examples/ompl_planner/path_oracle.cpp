// The test of the planner example: every state of a returned path, and points every quarter
// voxel along each of its segments, checked against a brute force over the map's obstacles,
// independent of EODM: the occupied leaves of the .bt (liboctomap) or the nodes of the .lin.
//
//   ompl_path_oracle SOURCE.bt|SOURCE.lin PATH_FILE RADIUS (l1|euclidean)
//   ompl_path_oracle SOURCE.bt|SOURCE.lin PATH_FILE --arm URDF X,Y,Z UNITS_PER_METRE
//
// l1: the path of the EODM checker must keep L1 distance > sqrt(3) r (which implies the
// Euclidean ball is free), at its states and along its segments. euclidean: the FCL checker's
// states must keep Euclidean distance > r; its segments were only sampled (OMPL's discrete motion
// checking), so segment points in collision are counted and reported, not failed.
// --arm: the path of ompl_arm_planner (joint values); at every state each sphere of the posed
// arm (eodm::robot's forward kinematics, tested on its own in tests/robot_test.cpp) must keep
// Euclidean distance > its radius from every obstacle box.
#include <octomap/OcTree.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "eodm/morton.hpp"
#ifdef EODM_ORACLE_HAVE_ROBOT
#include "eodm/robot/robot_model.hpp"
#endif
#include "eodmc/eodmc.hpp"

namespace {

struct Box {
  double lo[3], hi[3];
};

std::vector<Box> obstacles(const std::string& path, double& voxel) {
  std::vector<Box> boxes;
  if (path.size() > 4 && path.substr(path.size() - 4) == ".lin") {
    const eodmc::NodeList list = eodmc::readSource(path);
    voxel = 1;
    for (const eodmc::BlackNode& n : list.nodes) {
      uint32_t base[3];
      eodm::morton::decode<3>(n.morton, base);
      const double size = std::ldexp(1.0, list.levels - n.depth);
      Box b;
      for (int a = 0; a < 3; ++a) b.lo[a] = base[a], b.hi[a] = base[a] + size;
      boxes.push_back(b);
    }
    return boxes;
  }
  octomap::OcTree tree(0.1);
  if (!tree.readBinary(path)) throw std::runtime_error(path + ": unreadable");
  voxel = tree.getResolution();
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const double h = it.getSize() / 2;
    Box b;
    for (int a = 0; a < 3; ++a) {
      const double c = tree.keyToCoord(it.getKey()[a], it.getDepth());
      b.lo[a] = c - h, b.hi[a] = c + h;
    }
    boxes.push_back(b);
  }
  return boxes;
}

double distanceToBoxes(const std::vector<Box>& boxes, const double* p, bool l1) {
  double best = INFINITY;
  for (const Box& b : boxes) {
    double s = 0;
    for (int a = 0; a < 3; ++a) {
      const double g = std::max({0.0, b.lo[a] - p[a], p[a] - b.hi[a]});
      s += l1 ? g : g * g;
    }
    best = std::min(best, l1 ? s : std::sqrt(s));
  }
  return best;
}

std::vector<std::vector<double>> readStates(const char* path) {
  std::ifstream in(path);
  std::vector<std::vector<double>> states;
  for (std::string line; std::getline(in, line);) {
    std::vector<double> v;
    size_t used = 0;
    while (line.find_first_not_of(" \t") != std::string::npos) {
      v.push_back(std::stod(line, &used));  // %.17g: the states exactly as planned
      line = line.substr(used);
    }
    states.push_back(v);
  }
  if (states.size() < 2) throw std::runtime_error(std::string(path) + ": fewer than two states");
  return states;
}

#ifdef EODM_ORACLE_HAVE_ROBOT
int checkArmPath(const std::vector<Box>& boxes, const char* pathFile, const char* urdf, const char* baseText,
                 double unitsPerMetre) {
  const eodm::robot::RobotModel arm = eodm::robot::RobotModel::load(urdf);
  eodm::robot::RobotPlacement place;
  place.unitsPerMetre = unitsPerMetre;
  double b[3];
  if (std::sscanf(baseText, "%lf,%lf,%lf", &b[0], &b[1], &b[2]) != 3) throw std::runtime_error("bad base");
  place.base.translation() << b[0], b[1], b[2];
  const auto states = readStates(pathFile);
  size_t bad = 0, spheres = 0;
  double least = INFINITY;
  eodm::robot::RobotPose pose;
  for (const auto& q : states) {
    if (q.size() != arm.dof()) throw std::runtime_error("a state with the wrong number of joints");
    arm.pose(q.data(), place, pose);
    for (size_t i = 0; i < pose.size(); ++i, ++spheres) {
      const double gap = distanceToBoxes(boxes, pose.centres[i].data(), false) - pose.radii[i];
      least = std::min(least, gap);
      if (!(gap > 0) && ++bad <= 5)
        std::fprintf(stderr, "sphere %zu of a state: Euclidean gap %.9g\n", i, gap);
    }
  }
  std::printf("arm path oracle: %zu states, %zu spheres checked against %zu obstacle boxes, least Euclidean gap "
              "%.6g: %s\n",
              states.size(), spheres, boxes.size(), least, bad ? "FAIL" : "ok");
  return bad ? 1 : 0;
}
#endif

}  // namespace

int main(int argc, char** argv) {
#ifdef EODM_ORACLE_HAVE_ROBOT
  if (argc == 7 && std::string(argv[3]) == "--arm") {
    try {
      double voxel = 1;
      return checkArmPath(obstacles(argv[1], voxel), argv[2], argv[4], argv[5], std::stod(argv[6]));
    } catch (const std::exception& e) {
      std::fprintf(stderr, "ompl_path_oracle: error: %s\n", e.what());
      return 1;
    }
  }
#endif
  if (argc != 5) {
    std::fprintf(stderr, "usage: %s SOURCE.bt|SOURCE.lin PATH_FILE RADIUS l1|euclidean\n", argv[0]);
    return 2;
  }
  try {
    double voxel = 1;
    const std::vector<Box> boxes = obstacles(argv[1], voxel);
    const double radius = std::stod(argv[3]);
    const bool l1 = std::string(argv[4]) == "l1";
    const double need = l1 ? std::sqrt(3.0) * radius : radius;
    std::vector<std::array<double, 3>> path;
    for (const auto& state : readStates(argv[2])) {
      if (state.size() != 3) throw std::runtime_error(std::string(argv[2]) + ": a state without 3 coordinates");
      path.push_back({state[0], state[1], state[2]});
    }
    size_t checked = 0, bad = 0, badSegmentPoints = 0;
    double least = INFINITY;
    const auto check = [&](const double* p, bool state) {
      const double d = distanceToBoxes(boxes, p, l1);
      least = std::min(least, d);
      ++checked;
      if (d > need) return;
      if (!state && !l1) {
        ++badSegmentPoints;
        return;
      }
      if (++bad <= 5)
        std::fprintf(stderr, "%s (%g, %g, %g): %s distance %.9g, needs > %.9g\n", state ? "state" : "segment point",
                     p[0], p[1], p[2], l1 ? "L1" : "Euclidean", d, need);
    };
    for (size_t i = 0; i < path.size(); ++i) {
      check(path[i].data(), true);
      if (i + 1 == path.size()) break;
      double length = 0;
      for (int a = 0; a < 3; ++a) length += std::fabs(path[i + 1][a] - path[i][a]);
      const int steps = static_cast<int>(std::ceil(length / (0.25 * voxel)));
      for (int k = 1; k < steps; ++k) {
        double p[3];
        for (int a = 0; a < 3; ++a) p[a] = path[i][a] + (path[i + 1][a] - path[i][a]) * k / steps;
        check(p, false);
      }
    }
    std::printf("path oracle: %zu states, %zu points checked against %zu obstacle boxes, least %s distance %.6g "
                "(needs > %.6g), segment points in collision %zu: %s\n",
                path.size(), checked, boxes.size(), l1 ? "L1" : "Euclidean", least, need, badSegmentPoints,
                bad ? "FAIL" : "ok");
    return bad ? 1 : 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ompl_path_oracle: error: %s\n", e.what());
    return 1;
  }
}
