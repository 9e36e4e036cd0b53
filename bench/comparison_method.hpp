// A method of the thesis comparison (bench/thesis_bench.cpp): anything that builds a
// collision checker for a standard environment and answers the sphere query collides(p, r)
// (the ball of radius r at p in the method's metric; contact counts as collision) on it. A new
// method (the peers of bench/peer_methods.hpp, the robot-arm table) is a class with
//     const char* name() const;  bool exact() const;
//     void build(const BuildInput&);  size_t memoryBytes() const;
//     bool collides(const double* p, double r) const;
// and, when it is not an L1 sphere test, metric() and pointQuery(); deriving from
// TimedMethod<itself>, which adds the timing loops with collides() called directly (no virtual
// call inside a timed loop), and optionally overriding collidesBatch().
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "eodmc/node_list.hpp"
#include "octree.hpp"
#include "standard_environments.hpp"

namespace eodm::bench {

// What every method may build from: the environment's boxes, its node list (what eodmc reads)
// and its canonical octree (made once per environment, timed separately).
struct BuildInput {
  const Environment& environment;
  const eodmc::NodeList& nodes;
  const eodmc::LeafSet& octree;
};

// Queries packed as the runtime's batch API takes them: dimension coordinates per point.
struct QuerySet {
  int dimension = 3;
  std::vector<double> points;
  std::vector<double> radii;

  size_t size() const { return radii.size(); }
  const double* point(size_t i) const { return points.data() + i * dimension; }
  void add(const double* p, double r) {
    points.insert(points.end(), p, p + dimension);
    radii.push_back(r);
  }
};

// Which ball a method's sphere is: the thesis' methods and EODM use the L1 ball, today's peers
// (OctoMap, FCL, DynamicEDT3D) the Euclidean one. The harness judges each method against the
// brute-force oracle of its own metric (tests/support/oracle.hpp, bench/peers/euclidean_box_oracle.hpp).
enum class Metric { L1, Euclidean };

inline const char* metricName(Metric m) { return m == Metric::L1 ? "L1" : "Euclidean"; }

class Method {
 public:
  virtual ~Method() = default;
  virtual const char* name() const = 0;
  // Whether every answer must equal its oracle's (the harness fails when one does not); false
  // for methods that answer for a voxel, not the point, whose disagreement rate is reported.
  virtual bool exact() const = 0;
  virtual Metric metric() const { return Metric::L1; }
  // True for a point lookup (OctoMap's OcTree::search): it answers collides(p, 0) whatever r is
  // asked, and is judged against the oracle at r = 0.
  virtual bool pointQuery() const { return false; }
  virtual void build(const BuildInput& input) = 0;
  virtual size_t memoryBytes() const = 0;
  virtual bool collides(const double* p, double r) const = 0;
  // Queries [first, first + n) of q into out (TimedMethod: one collides() call each).
  virtual void collidesBatch(const QuerySet& q, size_t first, size_t n, bool* out) const = 0;

  // The timed passes over every query of q; each returns the number of collisions so that no
  // answer can be optimised away.
  // Latency: each query's point index depends on the previous answer, so no two overlap.
  virtual uint64_t dependentPass(const QuerySet& q) const = 0;
  // Throughput: independent calls in a loop, which the CPU may overlap.
  virtual uint64_t independentPass(const QuerySet& q) const = 0;
  // The same through collidesBatch (the runtime's batch API for EODM), in batches of 4096.
  uint64_t batchPass(const QuerySet& q) const {
    constexpr size_t kBatch = 4096;
    bool out[kBatch];
    uint64_t hits = 0;
    for (size_t i = 0; i < q.size(); i += kBatch) {
      const size_t n = std::min(kBatch, q.size() - i);
      collidesBatch(q, i, n, out);
      for (size_t k = 0; k < n; ++k) hits += out[k];
    }
    return hits;
  }
  // One query `times` times over (thesis Figure 4.3: a location's time, repeated).
  virtual uint64_t repeatPass(const double* p, double r, int times) const = 0;
};

// A zero the compiler cannot see through: the dependency of the latency loop.
inline volatile uint32_t opaqueZero = 0;

template <class Derived>
class TimedMethod : public Method {
 public:
  uint64_t dependentPass(const QuerySet& q) const final {
    const Derived& m = static_cast<const Derived&>(*this);
    const uint32_t zero = opaqueZero;
    const size_t n = q.size();
    uint64_t hits = 0;
    size_t i = 0;
    for (size_t k = 0; k < n; ++k) {
      const bool hit = m.Derived::collides(q.point(i), q.radii[i]);
      hits += hit;
      i += 1 + (hit & zero);  // i + 1, but only once the answer is known
      if (i == n) i = 0;
    }
    return hits;
  }

  uint64_t independentPass(const QuerySet& q) const final {
    const Derived& m = static_cast<const Derived&>(*this);
    uint64_t hits = 0;
    for (size_t i = 0; i < q.size(); ++i) hits += m.Derived::collides(q.point(i), q.radii[i]);
    return hits;
  }

  // The default batch: one direct collides() call per query, like independentPass.
  void collidesBatch(const QuerySet& q, size_t first, size_t n, bool* out) const override {
    const Derived& m = static_cast<const Derived&>(*this);
    for (size_t i = 0; i < n; ++i) out[i] = m.Derived::collides(q.point(first + i), q.radii[first + i]);
  }

  uint64_t repeatPass(const double* p, double r, int times) const final {
    const Derived& m = static_cast<const Derived&>(*this);
    const uint32_t zero = opaqueZero;
    uint64_t hits = 0;
    const double* at = p;
    for (int k = 0; k < times; ++k) {
      const bool hit = m.Derived::collides(at, r);
      hits += hit;
      at = p + (hit & zero);  // dependent, as in the latency loop
    }
    return hits;
  }
};

}  // namespace eodm::bench
