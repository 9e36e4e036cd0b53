// A binary PCD v0.7 cloud of float x, y, z written as a stream: points go through a fixed buffer
// to a temporary file beside the output (temporary_file.hpp), the header's WIDTH and POINTS
// (unknown until the end) are patched in place, and the file is renamed into place only when
// complete, so an error or a signal leaves nothing behind. Memory: the buffer, whatever the
// cloud's size.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "temporary_file.hpp"

namespace city {

class PcdStream {
 public:
  // Opens a temporary beside `path`; throws std::runtime_error naming the path on failure.
  explicit PcdStream(const std::string& path, size_t bufferPoints = 1 << 16);
  PcdStream(const PcdStream&) = delete;
  PcdStream& operator=(const PcdStream&) = delete;
  // Without publish(): the temporary is removed.

  void add(float x, float y, float z) {
    float* p = &buffer_[fill_ * 3];
    p[0] = x;
    p[1] = y;
    p[2] = z;
    if (++fill_ == bufferPoints_) flush();
  }

  uint64_t points() const { return written_ + fill_; }
  uint64_t bytes() const { return header_.size() + 12 * points(); }

  // Writes the rest, patches the header, syncs and closes the temporary.
  void finish();
  // Renames the finished file into place.
  void publish() { file_.publish(); }

  // The header for `points` points: fixed length, whatever the count (the counts are padded).
  static std::string header(uint64_t points);

 private:
  void flush();

  TemporaryFile file_;
  std::string header_;
  std::vector<float> buffer_;
  size_t bufferPoints_, fill_ = 0;
  uint64_t written_ = 0;
};

}  // namespace city
