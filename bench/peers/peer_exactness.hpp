// How often a sphere checker disagrees with an oracle on a sample of queries, split by the
// direction of the mistake: a missed collision lets a planner through an obstacle, a false
// collision only costs it free space. Run against EuclideanBoxOracle it is a correctness
// measure for the Euclidean peers. Against EODM's L1 answer it is not: the Euclidean ball of
// radius r contains the L1 ball of radius r and lies inside the L1 ball of radius sqrt(3) r,
// so two exact checkers disagree exactly when the Euclidean distance is at most r and the L1
// distance more (which needs the L1 distance in (r, sqrt(3) r]).
#pragma once

#include <cstddef>
#include <vector>

namespace eodm::bench {

struct SphereQuery {
  double p[3];
  double r;
};

struct Disagreement {
  size_t queries = 0;
  size_t missedCollisions = 0;  // reference collides, checker says free
  size_t falseCollisions = 0;   // reference free, checker says collides

  size_t total() const { return missedCollisions + falseCollisions; }
  double rate() const { return queries ? double(total()) / double(queries) : 0.0; }
};

// reference[i] and answer[i]: the collision verdicts on query i.
inline Disagreement countDisagreement(const std::vector<bool>& reference, const std::vector<bool>& answer) {
  Disagreement d;
  for (size_t i = 0; i < reference.size() && i < answer.size(); ++i) {
    ++d.queries;
    if (reference[i] && !answer[i]) ++d.missedCollisions;
    if (!reference[i] && answer[i]) ++d.falseCollisions;
  }
  return d;
}

}  // namespace eodm::bench
