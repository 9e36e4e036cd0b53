// eodmc atlas build of point clouds through a plan (atlas_plan.hpp): the same three steps any
// engine runs, here in one process with `jobs` threads compiling tiles.
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <exception>
#include <filesystem>
#include <mutex>
#include <thread>

#include "atlas_plan.hpp"

namespace eodmc {

namespace {

AtlasResult buildThroughPlan(const std::vector<std::string>& sources, const std::string& dir, const AtlasPlanOptions& options,
                             int jobs, const std::function<void(size_t done, size_t total)>& progress) {
  std::string planDir = dir + "/plan.tmp.XXXXXX";
  if (::mkdtemp(planDir.data()) == nullptr) throw std::runtime_error(dir + ": cannot create a plan in it: " + std::strerror(errno));
  ::rmdir(planDir.c_str());  // makeAtlasPlan makes it, complete, by rename
  struct Cleanup {
    std::string path;
    ~Cleanup() {
      std::error_code ignored;
      std::filesystem::remove_all(path, ignored);
    }
  } cleanup{planDir};
  const AtlasPlan plan = makeAtlasPlan(sources, planDir, options);
  const uint64_t count = plan.grid.count;
  const int workers = std::max(1, std::min<int>(jobs, static_cast<int>(std::min<uint64_t>(count, 1024))));
  std::atomic<uint64_t> next{0}, done{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex lock;
  auto work = [&](bool reports) {
    for (uint64_t i; !failed && (i = next++) < count;) {
      try {
        buildPlannedTile(plan, i, options.maxMemory, workers > 1 ? 1 : 0);
      } catch (...) {
        std::lock_guard<std::mutex> guard(lock);
        if (!error) error = std::current_exception();
        failed = true;
      }
      const uint64_t finished = ++done;
      if (reports && progress) progress(finished, count);
    }
  };
  std::vector<std::thread> threads;
  for (int j = 1; j < workers; ++j) threads.emplace_back(work, false);
  work(true);
  for (std::thread& t : threads) t.join();
  if (error) std::rethrow_exception(error);
  return commitAtlasPlan(plan, dir);
}

}  // namespace

AtlasResult buildAtlasFromClouds(const std::vector<std::string>& sources, const std::string& dir, const AtlasPlanOptions& options,
                                 int jobs, const std::function<void(size_t done, size_t total)>& progress) {
  const bool created = ::mkdir(dir.c_str(), 0755) == 0;
  if (!created && errno != EEXIST) throw std::runtime_error(dir + ": cannot create: " + std::strerror(errno));
  try {
    return buildThroughPlan(sources, dir, options, jobs, progress);
  } catch (...) {
    if (created) ::rmdir(dir.c_str());  // a failed build leaves no directory it made (it is empty unless committed)
    throw;
  }
}

}  // namespace eodmc
