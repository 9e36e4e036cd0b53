// File descriptor 2 pointed at /dev/null for a scope: some of liboctomap's progress and error
// lines ("Writing N nodes to output stream") go to the C stream stderr, past std::cerr, and would
// mix with a tool's own output. Header-only, so that the city generator (maps/city/), which
// writes OctoMap trees without linking the compiler, uses the same one.
#pragma once

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>

namespace eodmc {

class StderrSilence {
 public:
  StderrSilence() {
    std::fflush(stderr);
    saved_ = ::dup(2);
    const int null = ::open("/dev/null", O_WRONLY);
    if (saved_ >= 0 && null >= 0) ::dup2(null, 2);
    if (null >= 0) ::close(null);
  }
  ~StderrSilence() {
    std::fflush(stderr);
    if (saved_ >= 0) ::dup2(saved_, 2), ::close(saved_);
  }
  StderrSilence(const StderrSilence&) = delete;
  StderrSilence& operator=(const StderrSilence&) = delete;

 private:
  int saved_ = -1;
};

}  // namespace eodmc
