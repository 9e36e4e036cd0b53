// Thesis Table 4.5 rerun: a 7-DOF arm covered by spheres, checked against a
// standard 3D environment by every method of thesis chapter 4, all spheres with and without
// first-hit stopping.
//
//   eodm_robot_arm_bench URDF OUT.csv [--repetitions K] [--environment NAME] [--base x,y,z]
//
// The arm: the spherized Franka Panda (maps/samples/vamp_panda_spherized.urdf, bundled; 59
// spheres) at 1 cm voxels (100 map units per metre), its base at voxel (128, 128, 128) of
// 3d-3-many (128 boxes, sides 8-32; bench/standard_environments.hpp). The thesis' arm had 159
// L1 spheres; the Panda's are Euclidean. The thesis' methods (L1) are asked the conservative
// question per sphere, "is the L1 ball of radius sqrt(3) r free?" (docs/robot.md), answered
// exactly by the exact ones; the Euclidean methods (EODM's exact Euclidean check and today's
// peers, FCL as in MoveIt among them, bench/peer_methods.hpp) are asked the sphere itself, "is
// the Euclidean ball of radius r free?", and the exact ones must agree with EODM's.
//
// Configurations: seeded uniform joint samples within the limits, posed with eodm::robot; the
// first two whose spheres are all free and the first two with at least one sphere not free
// (and every centre inside the world), as the thesis' "two in collision and two free".
// Timing: per method and configuration, the median of K runs of 2000 checks of the whole
// pose, as ns per pose; "all" checks every sphere (the thesis' protocol: "we report on all the
// spheres in collision"), "first hit" stops at the first sphere not free, "batch" checks all in
// one collidesBatch call (EODM: the runtime's batch API; the others: a loop). The DM's answers
// are its voxel's, so its count of spheres not free is printed beside the exact one.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "comparison_method.hpp"
#include "peer_methods.hpp"
#include "eodm/robot/robot_model.hpp"
#include "eodm/robot/sphere_check.hpp"
#include "standard_environments.hpp"
#include "thesis_methods.hpp"

namespace {

using eodm::bench::Method;
using eodm::robot::kL1PerEuclidean;
using Clock = std::chrono::steady_clock;

struct Configuration {
  std::vector<double> q;
  eodm::bench::QuerySet spheres;  // the same centres and L1 radii, for collidesBatch
  eodm::bench::QuerySet balls;    // the same centres and the spheres' own (Euclidean) radii
  std::vector<double> centres;    // packed x y z per sphere, map units
  std::vector<double> radii;      // L1 radii: sqrt(3) r, rounded up
  std::vector<double> euclidean;  // the spheres' radii r
  size_t notFree = 0;             // spheres whose L1 ball of radius sqrt(3) r touches an obstacle
  size_t certain = 0;             // spheres whose own ball certainly touches (L1 distance <= r)
  size_t touching = 0;            // spheres whose own Euclidean ball touches an obstacle (exact)
};

// The radii a method is asked with: its metric's.
const std::vector<double>& radiiFor(const Method& m, const Configuration& c) {
  return m.metric() == eodm::bench::Metric::Euclidean ? c.euclidean : c.radii;
}

// Spheres not free by method m; with `firstHit`, 0 or 1.
template <bool FirstHit>
size_t checkPose(const Method& m, const Configuration& c) {
  const std::vector<double>& radii = radiiFor(m, c);
  size_t hits = 0;
  for (size_t i = 0; i < radii.size(); ++i) {
    if (m.collides(c.centres.data() + 3 * i, radii[i])) {
      ++hits;
      if (FirstHit) break;
    }
  }
  return hits;
}

// Every sphere in one collidesBatch call (the runtime's batch API for EODM).
size_t checkPoseBatch(const Method& m, const Configuration& c) {
  const eodm::bench::QuerySet& set = m.metric() == eodm::bench::Metric::Euclidean ? c.balls : c.spheres;
  bool out[256];
  const size_t n = std::min<size_t>(set.size(), 256);
  m.collidesBatch(set, 0, n, out);
  return static_cast<size_t>(std::count(out, out + n, true));
}

enum class Mode { All, FirstHit, Batch };

template <Mode M>
double nsPerPose(const Method& m, const Configuration& c, int repetitions) {
  constexpr int kPoses = 2000;
  std::vector<double> runs;
  size_t sink = 0;
  for (int k = 0; k < repetitions; ++k) {
    const auto t0 = Clock::now();
    for (int i = 0; i < kPoses; ++i) {
      if constexpr (M == Mode::Batch) sink += checkPoseBatch(m, c);
      else sink += checkPose<M == Mode::FirstHit>(m, c);
    }
    runs.push_back(std::chrono::duration<double, std::nano>(Clock::now() - t0).count() / kPoses);
  }
  if (sink == 1) std::fputc(' ', stderr);  // keeps the loop
  std::nth_element(runs.begin(), runs.begin() + runs.size() / 2, runs.end());
  return runs[runs.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s URDF OUT.csv [--repetitions K] [--environment NAME] [--base x,y,z]\n", argv[0]);
    return 2;
  }
  int repetitions = 7;
  std::string envName = "3d-3-many";
  double base[3] = {128, 128, 128};
  for (int i = 3; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--repetitions") == 0) repetitions = std::max(1, std::atoi(argv[i + 1]));
    else if (std::strcmp(argv[i], "--environment") == 0) envName = argv[i + 1];
    else if (std::strcmp(argv[i], "--base") == 0 && std::sscanf(argv[i + 1], "%lf,%lf,%lf", &base[0], &base[1], &base[2]) == 3) {
    } else {
      std::fprintf(stderr, "unknown option %s\n", argv[i]);
      return 2;
    }
  }
  try {
    const eodm::robot::RobotModel arm = eodm::robot::RobotModel::load(argv[1]);
    eodm::bench::Environment env;
    for (const auto& e : eodm::bench::standardEnvironments(3))
      if (e.name == envName) env = e;
    if (env.name.empty()) throw std::runtime_error("no standard 3D environment named " + envName);
    const eodmc::NodeList nodes = env.nodes();
    const eodmc::LeafSet octree = eodmc::buildOctree(nodes);
    auto methods = eodm::bench::thesisMethods<3>();
    const Method* eodmPointer = methods.back().get();  // EODM: decides which configurations to keep
    methods.push_back(std::make_unique<eodm::bench::EodmEuclideanMethod>());
    const Method* euclideanPointer = methods.back().get();  // the exact Euclidean answer
    for (auto& peer : eodm::bench::peerMethods()) methods.push_back(std::move(peer));
    for (auto& m : methods) m->build(eodm::bench::BuildInput{env, nodes, octree});
    const Method& eodmMethod = *eodmPointer;
    const Method& euclideanMethod = *euclideanPointer;

    eodm::robot::RobotPlacement place;
    place.unitsPerMetre = 100;
    place.base.translation() << base[0], base[1], base[2];
    const double world = std::ldexp(1.0, env.levels);

    std::mt19937 rng(45);
    std::vector<Configuration> freeOnes, hitOnes;
    eodm::robot::RobotPose pose;
    for (int sample = 0; sample < 100000 && (freeOnes.size() < 2 || hitOnes.size() < 2); ++sample) {
      Configuration c;
      for (const auto& j : arm.joints()) c.q.push_back(std::uniform_real_distribution<double>(j.lower, j.upper)(rng));
      arm.pose(c.q.data(), place, pose);
      bool inside = true;
      for (size_t i = 0; i < pose.size(); ++i) {
        for (int a = 0; a < 3; ++a) {
          const double v = pose.centres[i][a];
          inside &= v >= 0 && v <= world;
          c.centres.push_back(v);
        }
        c.radii.push_back(kL1PerEuclidean * pose.radii[i]);
        c.euclidean.push_back(pose.radii[i]);
        c.spheres.add(c.centres.data() + 3 * i, c.radii.back());
        c.balls.add(c.centres.data() + 3 * i, c.euclidean.back());
      }
      if (!inside) continue;
      c.notFree = checkPose<false>(eodmMethod, c);
      c.touching = checkPose<false>(euclideanMethod, c);
      for (size_t i = 0; i < pose.size(); ++i)
        c.certain += eodmMethod.collides(c.centres.data() + 3 * i, pose.radii[i]);
      auto& bucket = c.notFree == 0 ? freeOnes : hitOnes;
      if (bucket.size() < 2) bucket.push_back(std::move(c));
    }
    if (freeOnes.size() < 2 || hitOnes.size() < 2)
      throw std::runtime_error("too few configurations found: " + std::to_string(freeOnes.size()) + " free, " +
                               std::to_string(hitOnes.size()) + " in collision");
    const std::vector<Configuration> configs = {hitOnes[0], hitOnes[1], freeOnes[0], freeOnes[1]};

    std::FILE* csv = std::fopen(argv[2], "w");
    if (!csv) throw std::runtime_error(std::string(argv[2]) + ": cannot write");
    std::fprintf(csv, "environment,base,configuration,q,spheres,not_free,certain,touching,method,metric,method_not_free,"
                      "ns_all,ns_first_hit,ns_batch_all\n");
    std::printf("%s: %zu spheres, environment %s; medians of %d runs of 2000 poses\n", arm.name().c_str(),
                arm.sphereCount(), env.name.c_str(), repetitions);
    for (size_t k = 0; k < configs.size(); ++k) {
      const Configuration& c = configs[k];
      std::string q;
      for (double v : c.q) q += (q.empty() ? "" : " ") + std::to_string(v);
      for (const auto& m : methods) {
        const size_t count = checkPose<false>(*m, c);
        const bool euclidean = m->metric() == eodm::bench::Metric::Euclidean;
        if (m->exact() && count != (euclidean ? c.touching : c.notFree))
          throw std::runtime_error(std::string(m->name()) + " disagrees with EODM on configuration " +
                                   std::to_string(k + 1));
        if (checkPoseBatch(*m, c) != count) throw std::runtime_error(std::string(m->name()) + ": batch disagrees");
        const double all = nsPerPose<Mode::All>(*m, c, repetitions);
        const double first = nsPerPose<Mode::FirstHit>(*m, c, repetitions);
        const double batch = nsPerPose<Mode::Batch>(*m, c, repetitions);
        std::fprintf(csv, "%s,%g %g %g,%zu,%s,%zu,%zu,%zu,%zu,%s,%s,%zu,%.1f,%.1f,%.1f\n", env.name.c_str(), base[0],
                     base[1], base[2], k + 1, q.c_str(), c.radii.size(), c.notFree, c.certain, c.touching, m->name(),
                     euclidean ? "L2" : "L1", count, all, first, batch);
        std::printf("config %zu (%zu not free, %zu certain, %zu touching): %-13s %s %9.1f ns all, %9.1f ns first hit,"
                    " %9.1f ns batch (%zu not free)\n",
                    k + 1, c.notFree, c.certain, c.touching, m->name(), euclidean ? "L2" : "L1", all, first, batch,
                    count);
      }
    }
    std::fclose(csv);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "eodm_robot_arm_bench: error: %s\n", e.what());
    return 1;
  }
}
