// The cost of one read that waits for the one before, from memory the cache does not hold: a
// chase through the cache lines of a buffer as large as a map, in one random cycle. It is the
// unit in which a query's chain of reads is paid (docs/design.md, "Known limits"), measured in
// the same process and passes as the queries it is set beside.
#pragma once

#include <sys/mman.h>

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <utility>
#include <vector>

namespace eodm_bench {

class DependentReads {
 public:
  // A buffer of at least `bytes`, in 2 MiB pages where the kernel gives them, as it does for a
  // mapped .eodm file, so that the chase pays for memory rather than for page walks.
  explicit DependentReads(size_t bytes) {
    lines_ = std::max<size_t>(bytes / kLine, 2);
    size_ = (lines_ * kLine + kHugePage - 1) / kHugePage * kHugePage;
    void* p = mmap(nullptr, size_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED) throw std::runtime_error("DependentReads: mmap failed");
    madvise(p, size_, MADV_HUGEPAGE);
    next_ = static_cast<uint64_t*>(p);
    // Sattolo's shuffle: one cycle through every line, so the chase never settles in a loop
    // small enough to be cached.
    std::vector<uint64_t> order(lines_);
    for (size_t i = 0; i < lines_; ++i) order[i] = i;
    std::mt19937_64 rng(7);
    for (size_t i = lines_ - 1; i > 0; --i) std::swap(order[i], order[std::uniform_int_distribution<size_t>(0, i - 1)(rng)]);
    for (size_t i = 0; i < lines_; ++i) next_[order[i] * kWords] = order[(i + 1) % lines_] * kWords;
  }
  ~DependentReads() { munmap(next_, size_); }
  DependentReads(const DependentReads&) = delete;
  DependentReads& operator=(const DependentReads&) = delete;

  // ns per read of `steps` reads, each at the address the one before returned.
  double passNs(size_t steps) {
    const auto t0 = std::chrono::steady_clock::now();
    uint64_t at = position_;
    for (size_t i = 0; i < steps; ++i) at = next_[at];
    position_ = at;
    return std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() /
           static_cast<double>(steps);
  }

 private:
  static constexpr size_t kLine = 64, kWords = kLine / sizeof(uint64_t), kHugePage = size_t{2} << 20;
  uint64_t* next_ = nullptr;
  size_t lines_ = 0, size_ = 0;
  uint64_t position_ = 0;
};

}  // namespace eodm_bench
