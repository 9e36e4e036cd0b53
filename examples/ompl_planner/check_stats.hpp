// What the planner example reports about collision checking: how many checks of each kind and
// the time spent in them, measured around each checker call (so the figure includes one pair of
// clock reads per call, about 40 ns on this machine; docs/embedding.md).
#pragma once

#include <chrono>
#include <cstdint>

namespace eodm::examples {

struct CheckStats {
  uint64_t stateChecks = 0;   // StateValidityChecker::isValid calls
  uint64_t motionChecks = 0;  // MotionValidator::checkMotion calls
  uint64_t queries = 0;       // map queries (EODM distance calls, FCL collide calls)
  double seconds = 0;         // wall time inside the checker calls
};

// Adds the wall time of its scope to `stats.seconds`.
class CheckTimer {
 public:
  explicit CheckTimer(CheckStats& stats) : stats_(stats), start_(std::chrono::steady_clock::now()) {}
  ~CheckTimer() { stats_.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }
  CheckTimer(const CheckTimer&) = delete;
  CheckTimer& operator=(const CheckTimer&) = delete;

 private:
  CheckStats& stats_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace eodm::examples
