// OMPL checkers for a spherical robot (a Euclidean ball of radius r, e.g. a drone) in R^3,
// backed by an EODM map or atlas: `Space` is eodm::Map or eodm::Atlas, whose query calls are the
// same and answer the same (an atlas exactly as its single map, docs/atlas.md).
//
// A state is valid when the exact Euclidean distance from the centre to the nearest obstacle
// exceeds r (Map::collides in Metric::Euclidean, docs/math.md §8): no collision is missed and no
// free state is refused.
//
// The motion validator needs no sampling resolution and misses nothing between samples: at a
// point with clearance c = distance - r > 0, every point within Euclidean distance c of it is
// still valid (the distance is 1-Lipschitz), so the robot may move c along the segment without
// another check (docs/embedding.md: a sphere of radius r at distance d may move d - r).
#pragma once

#include <ompl/base/MotionValidator.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>

#include <algorithm>
#include <cmath>

#include "check_stats.hpp"
#include "counting_motion_validator.hpp"
#include "eodm/eodm.hpp"

namespace eodm::examples {

// The clearance of a Euclidean sphere of radius `radius` at p: > 0 means free. NaN (outside the
// map) compares false everywhere, so it is never free.
template <class Space>
double clearanceOf(const Space& map, const double* p, double radius) {
  return map.distance(p, Metric::Euclidean) - radius;
}

inline const double* coordinates(const ompl::base::State* s) {
  return s->as<ompl::base::RealVectorStateSpace::StateType>()->values;
}

template <class Space>
class EodmStateValidityChecker : public ompl::base::StateValidityChecker {
 public:
  EodmStateValidityChecker(const ompl::base::SpaceInformationPtr& si, const Space& map, double radius, CheckStats& stats)
      : StateValidityChecker(si), map_(map), radius_(radius), stats_(stats) {}

  bool isValid(const ompl::base::State* state) const override {
    CheckTimer timer(stats_);
    ++stats_.stateChecks;
    ++stats_.queries;
    // The same test as clearanceOf() > 0, by the cheaper collision query (outside: a collision).
    return !map_.collides(coordinates(state), radius_, Metric::Euclidean);
  }

  double clearance(const ompl::base::State* state) const override {
    return clearanceOf(map_, coordinates(state), radius_);
  }

 private:
  const Space& map_;
  double radius_;
  CheckStats& stats_;
};

template <class Space>
class ClearanceMotionValidator : public CountingMotionValidator {
 public:
  ClearanceMotionValidator(const ompl::base::SpaceInformationPtr& si, const Space& map, double radius, CheckStats& stats)
      : CountingMotionValidator(si), map_(map), radius_(radius), stats_(stats),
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
  // Walks from a to b. At p, a free answer of collides(p, r + s) means distance(p) > r + s, so
  // the next s of the segment (Euclidean length) is valid: the walk asks that cheap question
  // with a step s that doubles while the answers are free, and asks for the exact clearance
  // (distance) only when one is not, then steps by that. True when b is reached; otherwise `t`
  // is the fraction of the segment known valid (0 when b itself is not valid).
  bool walk(const double* a, const double* b, double& t) const {
    CheckTimer timer(stats_);
    ++stats_.motionChecks;
    double squares = 0;
    for (int i = 0; i < 3; ++i) squares += (b[i] - a[i]) * (b[i] - a[i]);
    const double length = std::sqrt(squares);  // Euclidean length of the segment
    t = 0;
    // The end first: most refused motions end inside an obstacle, and this finds them at once.
    ++stats_.queries;
    if (map_.collides(b, radius_, Metric::Euclidean)) return false;
    double p[3] = {a[0], a[1], a[2]};
    double step = initialStep_;
    for (;;) {
      ++stats_.queries;
      double advance;
      if (!map_.collides(p, radius_ + step, Metric::Euclidean)) {
        advance = step;
        step *= 2;
      } else {
        ++stats_.queries;
        advance = clearanceOf(map_, p, radius_);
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

  const Space& map_;
  double radius_;
  CheckStats& stats_;
  double minStep_;
  double initialStep_;  // the first step tried at each motion: half a voxel
};

// The exact motion check (docs/math.md §11): the sphere swept along the segment touches no
// obstacle, with no resolution and no step floor; the last valid state of a refused motion is
// just before its first contact.
template <class Space>
class ExactMotionValidator : public CountingMotionValidator {
 public:
  ExactMotionValidator(const ompl::base::SpaceInformationPtr& si, const Space& map, double radius, CheckStats& stats)
      : CountingMotionValidator(si), map_(map), radius_(radius), stats_(stats) {}

  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2) const override {
    CheckTimer timer(stats_);
    ++stats_.motionChecks;
    ++stats_.queries;
    return record(!map_.collides(coordinates(s1), coordinates(s2), radius_, Metric::Euclidean));
  }

  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2,
                   std::pair<ompl::base::State*, double>& lastValid) const override {
    CheckTimer timer(stats_);
    ++stats_.motionChecks;
    ++stats_.queries;
    const Motion m = map_.firstContact(coordinates(s1), coordinates(s2), radius_, Metric::Euclidean);
    if (record(m.status == Status::Free)) return true;
    lastValid.second = std::max(0.0, m.t - 1e-9);  // the contact itself is not valid
    if (lastValid.first) si_->getStateSpace()->interpolate(s1, s2, lastValid.second, lastValid.first);
    return false;
  }

 private:
  const Space& map_;
  double radius_;
  CheckStats& stats_;
};

}  // namespace eodm::examples
