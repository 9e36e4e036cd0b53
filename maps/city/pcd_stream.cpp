#include "pcd_stream.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <csignal>
#include <cerrno>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace city {

namespace {

// The temporary a signal must remove (one stream at a time in this program).
char g_tmpPath[4096] = {0};

extern "C" void removeTemporaryAndExit(int sig) {
  if (g_tmpPath[0]) ::unlink(g_tmpPath);
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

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

PcdStream::PcdStream(const std::string& path, size_t bufferPoints)
    : path_(path), bufferPoints_(bufferPoints) {
  const size_t slash = path.rfind('/');
  const std::string dir = slash == std::string::npos ? "." : path.substr(0, slash);
  const std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
  if (base.empty()) throw std::runtime_error(path + ": not a file name");
  std::string tmpl = dir + "/." + base + ".tmp-XXXXXX";
  std::vector<char> name(tmpl.begin(), tmpl.end());
  name.push_back('\0');
  const int fd = ::mkstemp(name.data());
  if (fd < 0) throw std::runtime_error(path + ": cannot create a temporary in " + dir + ": " + std::strerror(errno));
  tmp_ = name.data();
  const mode_t mask = ::umask(0);  // mkstemp's 0600, widened to what an ordinary file gets
  ::umask(mask);
  ::fchmod(fd, 0666 & ~mask);
  if (tmp_.size() < sizeof g_tmpPath) {
    std::memcpy(g_tmpPath, tmp_.c_str(), tmp_.size() + 1);
    std::signal(SIGINT, removeTemporaryAndExit);
    std::signal(SIGTERM, removeTemporaryAndExit);
    std::signal(SIGHUP, removeTemporaryAndExit);
  }
  file_ = ::fdopen(fd, "wb");
  if (!file_) {
    ::close(fd);
    fail("cannot open the temporary");
  }
  std::setvbuf(file_, nullptr, _IOFBF, 1 << 20);
  buffer_.resize(bufferPoints_ * 3);
  header_ = header(0);
  if (std::fwrite(header_.data(), 1, header_.size(), file_) != header_.size()) fail("write failed");
}

PcdStream::~PcdStream() {
  if (file_) std::fclose(file_);
  if (!tmp_.empty()) ::unlink(tmp_.c_str());
  g_tmpPath[0] = 0;
}

void PcdStream::fail(const char* what) const {
  throw std::runtime_error(path_ + ": " + what + (errno ? std::string(": ") + std::strerror(errno) : ""));
}

void PcdStream::flush() {
  // x86 and every platform this project builds on are little-endian, as PCD's binary data is.
  if (fill_ && std::fwrite(buffer_.data(), 12, fill_, file_) != fill_) fail("write failed (disk full?)");
  written_ += fill_;
  fill_ = 0;
  if (written_ > kMaxPoints)
    throw std::runtime_error(path_ + ": more than " + std::to_string(kMaxPoints) +
                             " points, more than a PCD's WIDTH holds: give a larger --spacing or a smaller --size");
}

void PcdStream::commit() {
  flush();
  const std::string h = header(written_);
  if (h.size() != header_.size()) throw std::logic_error("the PCD header changed its length");
  if (std::fflush(file_) != 0 || std::fseek(file_, 0, SEEK_SET) != 0 ||
      std::fwrite(h.data(), 1, h.size(), file_) != h.size() || std::fflush(file_) != 0)
    fail("write failed");
  if (::fsync(::fileno(file_)) != 0) fail("fsync failed");
  const int closed = std::fclose(file_);
  file_ = nullptr;
  if (closed != 0) fail("close failed");
  if (::rename(tmp_.c_str(), path_.c_str()) != 0) fail("cannot rename the temporary into place");
  tmp_.clear();
  g_tmpPath[0] = 0;
}

}  // namespace city
