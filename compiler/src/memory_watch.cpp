#include "memory_watch.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "memory_budget.hpp"
#include "temporary_file.hpp"

namespace eodmc {

uint64_t MemoryWatch::residentBytes() {
  const int fd = ::open("/proc/self/statm", O_RDONLY | O_CLOEXEC);
  if (fd < 0) return 0;
  char buf[128];
  const ssize_t n = ::read(fd, buf, sizeof buf - 1);
  ::close(fd);
  if (n <= 0) return 0;
  buf[n] = '\0';
  unsigned long long size = 0, resident = 0;
  if (std::sscanf(buf, "%llu %llu", &size, &resident) != 2) return 0;
  return resident * static_cast<uint64_t>(::sysconf(_SC_PAGESIZE));
}

MemoryWatch::MemoryWatch(uint64_t capBytes, std::string name, Wording wording)
    : cap_(capBytes), name_(std::move(name)), wording_(std::move(wording)) {
  if (cap_ > 0 && residentBytes() > 0) thread_ = std::thread([this] { watch(); });
}

MemoryWatch::~MemoryWatch() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

void MemoryWatch::watch() {
  while (!stop_.load()) {
    const uint64_t now = residentBytes();
    if (now > peak_.load()) peak_.store(now);
    if (now > cap_) {
      const std::string cap = wording_.cap.empty() ? "--max-memory " + formatBytes(cap_) : wording_.cap;
      const std::string what = name_ + ": " + wording_.task + " used " + formatBytes(now) + ", more than " + cap +
                               "; stopped (" + wording_.advice + ")\n";
      std::fflush(stdout);
      if (!wording_.stdoutPrefix.empty()) {
        const std::string line = wording_.stdoutPrefix + what;
        [[maybe_unused]] const ssize_t o = ::write(1, line.data(), line.size());
      }
      const std::string message = "eodmc: error: " + what;
      [[maybe_unused]] const ssize_t w = ::write(2, message.data(), message.size());
      removeRegisteredTemporaries();
      std::_Exit(1);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

}  // namespace eodmc
