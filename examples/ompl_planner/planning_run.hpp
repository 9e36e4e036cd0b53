// What ompl_planner and ompl_arm_planner share once their problem is set up: choose the planner,
// solve within the time limit, print and save the path, and report the collision checking.
#pragma once

#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>

#include "check_stats.hpp"

namespace eodm::examples {

// A state's coordinate as --path-out writes it: decimal, with the 17 significant digits that
// read back as the same double, so the oracle checks the states exactly as planned.
inline std::string decimalText(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", v);
  return text;
}

struct RunOptions {
  std::string planner = "rrtconnect";  // or "prm"
  double timeLimit = 10;               // seconds
  std::string pathOut;                 // "" or a file for the path's states, one line of decimals each
  const char* stateWord = "state";     // what the report calls a validity check ("pose" for an arm)
  const char* queryWord = "map";       // ... and one of its queries ("sphere")
  bool queriesAreBounds = false;       // the query count is an upper bound (first-hit stopping)
};

// Solves the problem of `ss` (start, goal and checkers set) and prints the path and the checking
// statistics: `stats` counts from after setup(), so only planning is measured. Returns the exit
// status: 0 with an exact solution, 3 without.
inline int solveAndReport(ompl::geometric::SimpleSetup& ss, CheckStats& stats, const RunOptions& o) {
  namespace og = ompl::geometric;
  const ompl::base::SpaceInformationPtr si = ss.getSpaceInformation();
  if (o.planner == "prm") ss.setPlanner(std::make_shared<og::PRM>(si));
  else ss.setPlanner(std::make_shared<og::RRTConnect>(si));
  ss.setup();
  stats = CheckStats{};  // setup() may check states

  const auto t0 = std::chrono::steady_clock::now();
  const ompl::base::PlannerStatus solved = ss.solve(o.timeLimit);
  const double planning = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const bool exact = solved == ompl::base::PlannerStatus::EXACT_SOLUTION;
  if (exact) {
    const og::PathGeometric& path = ss.getSolutionPath();
    const unsigned n = si->getStateDimension();
    std::printf("path: %zu states, length %.4f\n", path.getStateCount(), path.length());
    std::ofstream out;
    if (!o.pathOut.empty()) out.open(o.pathOut);
    for (size_t i = 0; i < path.getStateCount(); ++i) {
      const double* v = path.getState(i)->as<ompl::base::RealVectorStateSpace::StateType>()->values;
      std::printf(" ");
      for (unsigned j = 0; j < n; ++j) std::printf(" %.6f", v[j]);
      std::printf("\n");
      if (out.is_open())
        for (unsigned j = 0; j < n; ++j) out << decimalText(v[j]) << (j + 1 == n ? '\n' : ' ');
    }
    if (out.is_open() && !out) throw std::runtime_error(o.pathOut + ": could not be written");
  } else {
    std::printf("no exact solution within %g s (%s)\n", o.timeLimit, solved.asString().c_str());
  }
  std::printf("planning %.6f s; collision checking %.6f s (%.1f%%): %llu %s checks, %llu motion checks, "
              "%s%llu %s queries\n",
              planning, stats.seconds, 100.0 * stats.seconds / planning, (unsigned long long)stats.stateChecks,
              o.stateWord, (unsigned long long)si->getMotionValidator()->getCheckedMotionCount(),
              o.queriesAreBounds ? "at most " : "", (unsigned long long)stats.queries, o.queryWord);
  return exact ? 0 : 3;
}

}  // namespace eodm::examples
