// The Output of output_file.hpp: temporary, fsync, rename.
#include "output_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace eodmc::cli {

namespace {

// An existing path that is not a regular file: /dev/null, a FIFO, a terminal. Such outputs are
// written in place: renaming a temporary over them would replace the device or pipe itself
// with a regular file (as root, even /dev/null).
bool isSpecialFile(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode);
}

}  // namespace

Output::Output(const std::string& path) : path_(path) {
  if (path == "-") {
    file_ = stdout;
  } else if (isSpecialFile(path)) {
    file_ = std::fopen(path.c_str(), "w");
    if (file_ == nullptr) throw std::runtime_error(path + ": cannot open for writing: " + std::strerror(errno));
  } else {
    openTemporary();
  }
}

Output::~Output() {
  if (file_ == nullptr || file_ == stdout) return;
  std::fclose(file_);
  if (!tmp_.empty()) ::unlink(tmp_.c_str());
}

void Output::commit() {
  if (std::fflush(file_) != 0 || std::ferror(file_)) fail("write failed");
  if (file_ == stdout) return;
  // 0644 as for .eodm files (mkstemp creates 0600); fsync before the rename makes it atomic
  // across a crash too.
  const bool synced = tmp_.empty() || (::fchmod(::fileno(file_), 0644) == 0 && ::fsync(::fileno(file_)) == 0);
  const int syncError = errno;
  FILE* f = file_;
  file_ = nullptr;
  if (std::fclose(f) != 0 || !synced) {
    if (!synced) errno = syncError;
    if (!tmp_.empty()) ::unlink(tmp_.c_str());
    fail("cannot finish writing");
  }
  if (tmp_.empty()) return;
  if (::rename(tmp_.c_str(), path_.c_str()) != 0) {
    const int e = errno;
    ::unlink(tmp_.c_str());
    errno = e;
    fail("cannot rename the temporary file into place");
  }
}

void Output::openTemporary() {
  tmp_ = path_ + ".tmp.XXXXXX";
  const int fd = ::mkstemp(tmp_.data());
  if (fd < 0) {
    tmp_.clear();
    fail("cannot create a temporary file");
  }
  file_ = ::fdopen(fd, "w");
  if (file_ == nullptr) {
    const int e = errno;
    ::close(fd);
    ::unlink(tmp_.c_str());
    errno = e;
    fail("cannot open the temporary file");
  }
}

void Output::fail(const char* what) const {
  throw std::runtime_error(path_ + ": " + what + ": " + std::strerror(errno));
}

}  // namespace eodmc::cli
