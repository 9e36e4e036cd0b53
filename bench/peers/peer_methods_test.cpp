// The peers as the thesis harness runs them (bench/peer_methods.hpp): built from a standard
// environment's boxes, Euclidean, the exact ones agreeing with the Euclidean oracle on every
// query (the harness fails the run otherwise), the inexact ones as inexact as their exact()
// says, and the timed passes of TimedMethod counting the collisions collides() finds.
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "peer_methods.hpp"

namespace eodm::bench {
namespace {

constexpr int kLevels = 6;

Environment smallEnvironment() {
  return environment_detail::make("test", "40 boxes", 3, kLevels, randomBoxWorld(3, kLevels, 40, 1, 12, 11).boxes);
}

// Uniform points, then as many within Euclidean distance 3 of an obstacle; r in [1, 2].
QuerySet sample(const EuclideanBoxOracle& oracle) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(0, 1u << kLevels), radius(1, 2);
  QuerySet q;
  size_t nearCount = 0;
  while (q.size() < 20000) {
    const double p[3] = {u(rng), u(rng), u(rng)}, r = radius(rng);
    const double d2 = oracle.squaredDistance(p);
    if (q.size() < 10000 || (d2 > 0 && d2 < 9 && nearCount++ < 10000)) q.add(p, r);
  }
  return q;
}

TEST(PeerMethods, AnswerAsTheHarnessJudgesThem) {
  const Environment env = smallEnvironment();
  const eodmc::NodeList nodes = env.nodes();
  const eodmc::LeafSet octree = eodmc::buildOctree(nodes);
  const EuclideanBoxOracle oracle(env.boxes);
  const QuerySet q = sample(oracle);
  auto methods = peerMethods();
  ASSERT_FALSE(methods.empty()) << "eodm_bench_peers built without OctoMap";
  for (auto& m : methods) {
    SCOPED_TRACE(m->name());
    m->build(BuildInput{env, nodes, octree});
    EXPECT_EQ(m->metric(), Metric::Euclidean);
    EXPECT_GT(m->memoryBytes(), 0u);
    size_t wrong = 0, hits = 0;
    for (size_t i = 0; i < q.size(); ++i) {
      const bool hit = m->collides(q.point(i), q.radii[i]);
      const bool truth = m->pointQuery() ? oracle.squaredDistance(q.point(i)) == 0 : oracle.collides(q.point(i), q.radii[i]);
      wrong += hit != truth;
      hits += hit;
    }
    if (m->exact()) {
      EXPECT_EQ(wrong, 0u);
    }
    EXPECT_EQ(m->dependentPass(q), hits);
    EXPECT_EQ(m->independentPass(q), hits);
    EXPECT_EQ(m->batchPass(q), hits);
  }
}

// Why the harness reports OctoMap's search and DynamicEDT3D as inexact: the search answers for
// the voxel, so a point on a box's upper face reads the next (free) voxel; DynamicEDT3D measures
// between voxel centres, so it misses a sphere that reaches a box without reaching the centre
// of the box's nearest voxel.
TEST(PeerMethods, InexactOnesFailWhereTheirHeadersSay) {
  const std::vector<VoxelBox> one = {{{10, 10, 10}, {20, 20, 20}}};
  const Environment env = environment_detail::make("one", "one box", 3, kLevels, one);
  const eodmc::NodeList nodes = env.nodes();
  const eodmc::LeafSet octree = eodmc::buildOctree(nodes);
  const double upperFace[3] = {15, 15, 20}, nearFace[3] = {15.5, 15.5, 21.2};
  for (auto& m : peerMethods()) {
    SCOPED_TRACE(m->name());
    m->build(BuildInput{env, nodes, octree});
    const std::string name = m->name();
    if (name == "OctoMap search") {
      EXPECT_FALSE(m->exact());
      EXPECT_FALSE(m->collides(upperFace, 0));  // the closed box holds it
    } else if (name == "DynamicEDT3D") {
      EXPECT_FALSE(m->exact());
      EXPECT_FALSE(m->collides(nearFace, 1.5));  // Euclidean distance 1.2; centre to centre 2
    } else {
      EXPECT_TRUE(m->exact());
      EXPECT_TRUE(m->collides(upperFace, 0));
      EXPECT_TRUE(m->collides(nearFace, 1.5));
    }
  }
}

}  // namespace
}  // namespace eodm::bench
