#include "temporary_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <stdexcept>
#include <vector>

namespace city {

namespace {

// The temporaries a signal must remove: fixed storage, since a handler may only call
// async-signal-safe functions (unlink, signal, raise) and read plain memory.
constexpr int kSlots = 4;
constexpr size_t kPathBytes = 4096;
char g_paths[kSlots][kPathBytes];
volatile std::sig_atomic_t g_used[kSlots];

extern "C" void removeTemporariesAndExit(int sig) {
  for (int k = 0; k < kSlots; ++k)
    if (g_used[k]) ::unlink(g_paths[k]);
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

int registerPath(const std::string& path) {
  if (path.size() >= kPathBytes) return -1;  // too long to keep: an error still removes it
  for (int k = 0; k < kSlots; ++k)
    if (!g_used[k]) {
      std::memcpy(g_paths[k], path.c_str(), path.size() + 1);
      g_used[k] = 1;
      std::signal(SIGINT, removeTemporariesAndExit);
      std::signal(SIGTERM, removeTemporariesAndExit);
      std::signal(SIGHUP, removeTemporariesAndExit);
      return k;
    }
  return -1;
}

}  // namespace

TemporaryFile::TemporaryFile(const std::string& path) : path_(path) {
  const size_t slash = path.rfind('/');
  const std::string dir = slash == std::string::npos ? "." : path.substr(0, slash);
  const std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
  if (base.empty()) throw std::runtime_error(path + ": not a file name");
  const std::string tmpl = dir + "/." + base + ".tmp-XXXXXX";
  std::vector<char> name(tmpl.begin(), tmpl.end());
  name.push_back('\0');
  const int fd = ::mkstemp(name.data());
  if (fd < 0) throw std::runtime_error(path + ": cannot create a temporary in " + dir + ": " + std::strerror(errno));
  tmp_ = name.data();
  slot_ = registerPath(tmp_);
  const mode_t mask = ::umask(0);  // mkstemp's 0600, widened to what an ordinary file gets
  ::umask(mask);
  ::fchmod(fd, 0666 & ~mask);
  file_ = ::fdopen(fd, "wb");
  if (!file_) {
    ::close(fd);
    fail("cannot open the temporary");
  }
  std::setvbuf(file_, nullptr, _IOFBF, 1 << 20);
}

TemporaryFile::~TemporaryFile() {
  if (file_) std::fclose(file_);
  if (!tmp_.empty()) ::unlink(tmp_.c_str());
  if (slot_ >= 0) g_used[slot_] = 0;
}

void TemporaryFile::fail(const char* what) const {
  throw std::runtime_error(path_ + ": " + what + (errno ? std::string(": ") + std::strerror(errno) : ""));
}

void TemporaryFile::write(const void* data, size_t bytes) {
  if (bytes && std::fwrite(data, 1, bytes, file_) != bytes) fail("write failed (disk full?)");
}

void TemporaryFile::finish() {
  if (std::fflush(file_) != 0) fail("write failed (disk full?)");
  if (::fsync(::fileno(file_)) != 0) fail("fsync failed");
  const int closed = std::fclose(file_);
  file_ = nullptr;
  if (closed != 0) fail("close failed");
}

void TemporaryFile::publish() {
  if (file_) throw std::logic_error(path_ + ": published before it was finished");
  if (::rename(tmp_.c_str(), path_.c_str()) != 0) fail("cannot rename the temporary into place");
  tmp_.clear();
  if (slot_ >= 0) g_used[slot_] = 0;
  slot_ = -1;
}

}  // namespace city
