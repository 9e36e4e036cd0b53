#include "pcd_stream.hpp"

#include <cstdio>
#include <limits>
#include <stdexcept>

namespace city {

namespace {

// WIDTH and POINTS are at most 2^32 - 1 (PCL keeps WIDTH as uint32): ten digits.
constexpr int kCountDigits = 10;
constexpr uint64_t kMaxPoints = std::numeric_limits<uint32_t>::max();

}  // namespace

std::string PcdStream::header(uint64_t points) {
  char count[32];
  // Padded with spaces after the number, so the header's length does not depend on the count.
  std::snprintf(count, sizeof count, "%-*llu", kCountDigits, static_cast<unsigned long long>(points));
  std::string h;
  h += "# .PCD v0.7 - Point Cloud Data file format (eodm_city: surface points of a synthetic city)\n";
  h += "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n";
  h += std::string("WIDTH ") + count + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n";
  h += std::string("POINTS ") + count + "\nDATA binary\n";
  return h;
}

PcdStream::PcdStream(const std::string& path, size_t bufferPoints) : file_(path), bufferPoints_(bufferPoints) {
  buffer_.resize(bufferPoints_ * 3);
  header_ = header(0);
  file_.write(header_.data(), header_.size());
}

void PcdStream::flush() {
  // x86 and every platform this project builds on are little-endian, as PCD's binary data is.
  file_.write(buffer_.data(), 12 * fill_);
  written_ += fill_;
  fill_ = 0;
  if (written_ > kMaxPoints)
    throw std::runtime_error(file_.path() + ": more than " + std::to_string(kMaxPoints) +
                             " points, more than a PCD's WIDTH holds: give a larger --spacing or a smaller --size");
}

void PcdStream::finish() {
  flush();
  const std::string h = header(written_);
  if (h.size() != header_.size()) throw std::logic_error("the PCD header changed its length");
  if (std::fflush(file_.file()) != 0 || std::fseek(file_.file(), 0, SEEK_SET) != 0) file_.fail("write failed");
  file_.write(h.data(), h.size());
  file_.finish();
}

}  // namespace city
