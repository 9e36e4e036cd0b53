// The Output of output_file.hpp: temporary, fsync, rename.
#include "output_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace eodmc::cli {

Output::Output(const std::string& path) : path_(path) {
  if (path == "-") {
    file_ = stdout;
  } else if (writesInPlace(path)) {  // temporary_file.hpp: the one rule for outputs
    file_ = std::fopen(path.c_str(), "w");
    if (file_ == nullptr) throw std::runtime_error(path + ": cannot open for writing: " + std::strerror(errno));
  } else {
    openTemporary();
  }
}

Output::~Output() {
  if (file_ == nullptr || file_ == stdout) return;
  std::fclose(file_);  // an uncommitted temporary goes with tmp_
}

void Output::commit() {
  if (std::fflush(file_) != 0 || std::ferror(file_)) fail("write failed");
  if (file_ == stdout) return;
  FILE* f = file_;
  file_ = nullptr;
  if (std::fclose(f) != 0) fail("cannot finish writing");
  if (tmp_) tmp_->commit();  // 0644, fsync, rename
}

void Output::openTemporary() {
  tmp_ = std::make_unique<TemporaryFile>(path_);
  const int fd = ::dup(tmp_->fd());  // the stream's own descriptor; commit() syncs the file through tmp_
  file_ = fd >= 0 ? ::fdopen(fd, "w") : nullptr;
  if (file_ == nullptr) {
    const int e = errno;
    if (fd >= 0) ::close(fd);
    tmp_.reset();
    errno = e;
    fail("cannot open the temporary file");
  }
}

void Output::fail(const char* what) const {
  throw std::runtime_error(path_ + ": " + what + ": " + std::strerror(errno));
}

}  // namespace eodmc::cli
