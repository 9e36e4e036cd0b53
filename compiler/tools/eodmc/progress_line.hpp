// The one-line progress report of long commands: "eodmc build: encoding 42%" on stderr,
// rewritten in place, only when stderr is a terminal, at most ten times a second, and erased when
// the command ends so that what it prints afterwards starts on a clean line.
#pragma once

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>

namespace eodmc::cli {

class ProgressLine {
 public:
  // `enabled` false (--quiet) or stderr not a terminal: report() does nothing.
  ProgressLine(const char* command, bool enabled) : command_(command), enabled_(enabled && ::isatty(2)) {}
  ~ProgressLine() { clear(); }
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  void report(const char* stage, double fraction) {
    if (!enabled_) return;
    const int percent = static_cast<int>(fraction * 100);
    const auto now = std::chrono::steady_clock::now();
    if (stage == stage_ && percent == percent_) return;
    if (stage == stage_ && now - last_ < std::chrono::milliseconds(100) && percent < 100) return;
    stage_ = stage;
    percent_ = percent;
    last_ = now;
    std::fprintf(stderr, "\r\033[K%s: %s %d%%", command_, stage, percent);
    std::fflush(stderr);
    shown_ = true;
  }

  void clear() {
    if (!shown_) return;
    std::fprintf(stderr, "\r\033[K");
    std::fflush(stderr);
    shown_ = false;
  }

 private:
  const char* command_;
  bool enabled_;
  bool shown_ = false;
  std::string stage_;
  int percent_ = -1;
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace eodmc::cli
