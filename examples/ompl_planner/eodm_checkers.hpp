// OMPL checkers for a spherical robot (a Euclidean ball of radius r, e.g. a drone) in R^3,
// backed by an EODM map.
//
// EODM's distance is L1. A Euclidean ball of radius r lies inside the L1 ball of radius sqrt(3) r,
// so a state is valid when the L1 distance from the centre to the nearest obstacle exceeds
// sqrt(3) r: never a missed collision, at the price of some free states reported as blocked
// (docs/robot.md, "Euclidean spheres and the L1 metric").
//
// The motion validator needs no sampling resolution and misses nothing between samples: at a
// point with L1 clearance c = distance - sqrt(3) r > 0, every point within L1 distance c of it is
// still valid (distance is 1-Lipschitz in L1), so the robot may move c along the segment without
// another check (docs/embedding.md: a sphere of radius r at distance d may move d - r).
#pragma once

#include <ompl/base/MotionValidator.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>

#include <algorithm>
#include <cmath>

#include "check_stats.hpp"
#include "eodm/eodm.hpp"

namespace eodm::examples {

// sqrt(3) rounded up (and one double further, as eodm::robot::kL1PerEuclidean), so that
// kSqrt3 * r is never below the true sqrt(3) r and a state found free is free.
inline constexpr double kSqrt3 = 0x1.bb67ae8584cacp+0;

// The L1 clearance of a Euclidean sphere of radius `radius` at p: > 0 means certainly free.
// NaN (outside the world) compares false everywhere, so it is never free.
inline double l1Clearance(const Map& map, const double* p, double radius) {
  return map.distance(p) - kSqrt3 * radius;
}

inline const double* coordinates(const ompl::base::State* s) {
  return s->as<ompl::base::RealVectorStateSpace::StateType>()->values;
}

class EodmStateValidityChecker : public ompl::base::StateValidityChecker {
 public:
  EodmStateValidityChecker(const ompl::base::SpaceInformationPtr& si, const Map& map, double radius, CheckStats& stats)
      : StateValidityChecker(si), map_(map), radius_(radius), stats_(stats) {}

  bool isValid(const ompl::base::State* state) const override {
    CheckTimer timer(stats_);
    ++stats_.stateChecks;
    ++stats_.queries;
    // The same test as l1Clearance() > 0, by the cheaper collision query (outside: a collision).
    return !map_.collides(coordinates(state), kSqrt3 * radius_);
  }

  double clearance(const ompl::base::State* state) const override {
    return l1Clearance(map_, coordinates(state), radius_);
  }

 private:
  const Map& map_;
  double radius_;
  CheckStats& stats_;
};

class ClearanceMotionValidator : public ompl::base::MotionValidator {
 public:
  ClearanceMotionValidator(const ompl::base::SpaceInformationPtr& si, const Map& map, double radius, CheckStats& stats)
      : MotionValidator(si), map_(map), radius_(radius), stats_(stats),
        // Below this clearance the walk gives up (the motion grazes an obstacle): a millionth of
        // a voxel, so a motion is never refused for want of steps unless it nearly touches.
        minStep_(1e-6 * map.voxelSize()),
        initialStep_(0.5 * map.voxelSize()) {}

  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2) const override {
    double t;
    return record(walk(coordinates(s1), coordinates(s2), t));
  }

  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2,
                   std::pair<ompl::base::State*, double>& lastValid) const override {
    double t;
    if (record(walk(coordinates(s1), coordinates(s2), t))) return true;
    lastValid.second = t;
    if (lastValid.first) si_->getStateSpace()->interpolate(s1, s2, t, lastValid.first);
    return false;
  }

 private:
  // Walks from a to b. At p, a free answer of collides(p, sqrt(3) r + s) means distance(p) >
  // sqrt(3) r + s, so the next s of the segment (L1) is valid: the walk asks that cheap question
  // with a step s that doubles while the answers are free, and asks for the exact clearance
  // (distance) only when one is not, then steps by that. True when b is reached; otherwise `t`
  // is the fraction of the segment known valid (0 when b itself is not valid).
  bool walk(const double* a, const double* b, double& t) const {
    CheckTimer timer(stats_);
    ++stats_.motionChecks;
    double length = 0;  // L1 length of the segment
    for (int i = 0; i < 3; ++i) length += std::fabs(b[i] - a[i]);
    t = 0;
    // The end first: most refused motions end inside an obstacle, and this finds them at once.
    ++stats_.queries;
    if (map_.collides(b, kSqrt3 * radius_)) return false;
    double p[3] = {a[0], a[1], a[2]};
    double step = initialStep_;
    for (;;) {
      ++stats_.queries;
      double advance;
      if (!map_.collides(p, kSqrt3 * radius_ + step)) {
        advance = step;
        step *= 2;
      } else {
        ++stats_.queries;
        advance = l1Clearance(map_, p, radius_);
        if (!(advance > minStep_)) return false;
        step = std::max(advance, initialStep_);
      }
      if (length == 0) return true;
      const double next = t + advance / length;
      if (next >= 1) {  // the last advance reaches b, which was checked first
        t = 1;
        return true;
      }
      t = next;
      for (int i = 0; i < 3; ++i) p[i] = a[i] + t * (b[i] - a[i]);
    }
  }

  bool record(bool valid) const {
    if (valid) ++valid_;
    else ++invalid_;
    return valid;
  }

  const Map& map_;
  double radius_;
  CheckStats& stats_;
  double minStep_;
  double initialStep_;  // the first step tried at each motion: half a voxel
};

}  // namespace eodm::examples
