// The hard cap of --max-memory, checked against what the build measurably uses: while a
// MemoryWatch lives, a thread samples the process's resident memory (/proc/self/statm) every
// 5 ms, and past the cap it prints the error, removes any named temporary and ends the process
// with status 1. No output is left: a build names its output only when complete
// (temporary_file.hpp). The up-front estimate (memory_budget.hpp) still refuses what is
// certain to be too large before any work starts; the watch catches what the estimate cannot
// see (a build whose lists or face functions grow far beyond its input).
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <thread>
#include <utility>

namespace eodmc {

class MemoryWatch {
 public:
  // capBytes 0: no watch. The error names `name` (the input file), says `task` used the memory
  // ("the build", "eodmc verify's rebuild") and gives `advice`; a non-empty `stdoutPrefix` also
  // puts it on stdout after that prefix (eodmc verify's FAILED line, docs/cli.md).
  struct Wording {
    std::string task = "the build";
    std::string advice = "raise --max-memory, or crop the input";
    std::string stdoutPrefix;
    std::string cap;  // what the message calls the cap: "" for "--max-memory 1.0 GiB", the user's own
  };
  MemoryWatch(uint64_t capBytes, std::string name) : MemoryWatch(capBytes, std::move(name), Wording{}) {}
  MemoryWatch(uint64_t capBytes, std::string name, Wording wording);
  ~MemoryWatch();
  MemoryWatch(const MemoryWatch&) = delete;
  MemoryWatch& operator=(const MemoryWatch&) = delete;

  uint64_t peakBytes() const { return peak_.load(); }

  // The process's resident memory now, in bytes (0 when /proc is not there).
  static uint64_t residentBytes();

 private:
  void watch();

  uint64_t cap_;
  std::string name_;
  Wording wording_;
  std::atomic<bool> stop_{false};
  std::atomic<uint64_t> peak_{0};
  std::thread thread_;
};

}  // namespace eodmc
