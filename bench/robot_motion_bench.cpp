// The certified motion check of eodm::robot (motion_check.hpp) against discrete checking at
// OMPL's default resolution, on one map, the same motions in one process.
//
//   build/bench/eodm_robot_motion_bench MAP.eodm URDF [--units-per-metre S] [--motions N]
//
// Bases: uniform in the map's extent (1.2 m from its faces), where the robot at its zero pose
// is free. Motions: straight joint-space lines between uniform joint samples within the limits,
// half of them shortened to a tenth (a planner's extensions), N in all. Discrete: OMPL's
// DiscreteMotionValidator at its default resolution, states every 0.01 of the joint space's
// extent (the diagonal of the joint limits' box), each checked exactly (robot::collides), the
// end state included, stopping at the first state in collision. The two take turns motion by
// motion; each figure is the median of 9 passes; "missed" counts the motions the certified check finds in collision
// and the discrete one passes as free.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "eodm/eodm.hpp"
#include "eodm/robot/motion_check.hpp"
#include "eodm/robot/robot_model.hpp"
#include "eodm/robot/sphere_check.hpp"

namespace {

using eodm::robot::RobotModel;
using eodm::robot::RobotPlacement;
using eodm::robot::RobotPose;

struct Motion {
  RobotPlacement placement;
  std::vector<double> q0, q1;
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// OMPL's DiscreteMotionValidator: states every `resolution` (joint-space L2) from q0 to q1.
// Returns whether one collides; `checks` counts the poses checked.
bool discreteCollides(const eodm::Map& map, const RobotModel& model, const Motion& m, double resolution,
                      RobotPose& pose, std::vector<double>& q, size_t& checks) {
  double length = 0;
  for (size_t j = 0; j < model.dof(); ++j) length += (m.q1[j] - m.q0[j]) * (m.q1[j] - m.q0[j]);
  const int states = std::max(1, static_cast<int>(std::ceil(std::sqrt(length) / resolution)));
  for (int i = 1; i <= states; ++i) {  // q0 is a valid state already, as OMPL assumes
    const double t = static_cast<double>(i) / states;
    for (size_t j = 0; j < model.dof(); ++j) q[j] = m.q0[j] + t * (m.q1[j] - m.q0[j]);
    model.pose(q.data(), m.placement, pose);
    ++checks;
    if (eodm::robot::collides(map, pose)) return true;
  }
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s MAP.eodm URDF [--units-per-metre S] [--motions N]\n", argv[0]);
    return 2;
  }
  double unitsPerMetre = 1.0;
  size_t count = 400;
  for (int i = 3; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--units-per-metre")) unitsPerMetre = std::atof(argv[i + 1]);
    if (!std::strcmp(argv[i], "--motions")) count = std::strtoul(argv[i + 1], nullptr, 10);
  }
  const eodm::Map map = eodm::Map::open(argv[1]);
  const RobotModel model = RobotModel::load(argv[2]);
  double lo[3], hi[3];
  map.extent(lo, hi);
  const double margin = 1.2 * unitsPerMetre;
  std::mt19937 rng(1);
  RobotPose pose;
  std::vector<double> q(model.dof());
  auto joints = [&] {
    std::vector<double> v(model.dof());
    for (size_t j = 0; j < model.dof(); ++j)
      v[j] = std::uniform_real_distribution<double>(model.lowerLimits()[j], model.upperLimits()[j])(rng);
    return v;
  };
  std::vector<Motion> motions;
  while (motions.size() < count) {
    Motion m;
    m.placement.unitsPerMetre = unitsPerMetre;
    Eigen::Vector3d base;
    for (int a = 0; a < 3; ++a) base[a] = std::uniform_real_distribution<double>(lo[a] + margin, hi[a] - margin)(rng);
    m.placement.base = Eigen::Translation3d(base) * Eigen::Isometry3d::Identity();
    const std::vector<double> home(model.dof(), 0.0);
    model.pose(home.data(), m.placement, pose);
    if (eodm::robot::collides(map, pose)) continue;
    for (int k = 0; k < 10 && motions.size() < count; ++k) {
      m.q0 = joints();
      m.q1 = joints();
      if (k % 2)
        for (size_t j = 0; j < model.dof(); ++j) m.q1[j] = m.q0[j] + 0.1 * (m.q1[j] - m.q0[j]);
      model.pose(m.q0.data(), m.placement, pose);
      if (!eodm::robot::collides(map, pose)) motions.push_back(m);  // planners extend from valid states
    }
  }
  double extent = 0;
  for (size_t j = 0; j < model.dof(); ++j)
    extent += (model.upperLimits()[j] - model.lowerLimits()[j]) * (model.upperLimits()[j] - model.lowerLimits()[j]);
  const double resolution = 0.01 * std::sqrt(extent);

  eodm::robot::MotionScratch scratch;
  std::vector<double> certifiedNs, discreteNs, ratios;
  size_t distanceCalls = 0, poseChecks = 0, certifiedSteps = 0, collide = 0, missed = 0;
  // The two checks take turns motion by motion, so that a noisy machine slows both alike.
  for (int pass = 0; pass < 9; ++pass) {
    double certifiedSum = 0, discreteSum = 0;
    size_t calls = 0, steps = 0, hits = 0, checks = 0;
    for (const Motion& m : motions) {
      auto t0 = std::chrono::steady_clock::now();
      const auto r = eodm::robot::checkMotion(map, model, m.placement, m.q0.data(), m.q1.data(), scratch);
      auto t1 = std::chrono::steady_clock::now();
      discreteCollides(map, model, m, resolution, pose, q, checks);
      auto t2 = std::chrono::steady_clock::now();
      certifiedSum += std::chrono::duration<double, std::nano>(t1 - t0).count();
      discreteSum += std::chrono::duration<double, std::nano>(t2 - t1).count();
      calls += r.distanceCalls, steps += r.steps, hits += r.status != eodm::Status::Free;
    }
    certifiedNs.push_back(certifiedSum / motions.size());
    discreteNs.push_back(discreteSum / motions.size());
    ratios.push_back(certifiedSum / discreteSum);
    distanceCalls = calls, certifiedSteps = steps, collide = hits, poseChecks = checks;
  }
  for (const Motion& m : motions) {
    size_t checks = 0;
    const bool certified =
        eodm::robot::checkMotion(map, model, m.placement, m.q0.data(), m.q1.data(), scratch).status != eodm::Status::Free;
    missed += certified && !discreteCollides(map, model, m, resolution, pose, q, checks);
  }
  const double n = static_cast<double>(motions.size());
  std::printf("%s, %s (%zu spheres), %zu motions from valid states, %zu in collision (certified)\n\n", argv[1],
              model.name().c_str(), model.sphereCount(), motions.size(), collide);
  std::printf("| check | us per motion | per motion | missed collisions |\n|---|---:|---|---:|\n");
  std::printf("| certified (eodm::robot::checkMotion) | %.1f | %.1f poses, %.0f distance calls | 0 |\n",
              median(certifiedNs) / 1e3, certifiedSteps / n, distanceCalls / n);
  std::printf("| discrete, OMPL's default resolution (%.3f rad) | %.1f | %.1f poses | %zu |\n", resolution,
              median(discreteNs) / 1e3, poseChecks / n, missed);
  std::printf("\ncertified / discrete: %.2f (median over 9 passes of the ratio of their sums)\n", median(ratios));
  return 0;
}
