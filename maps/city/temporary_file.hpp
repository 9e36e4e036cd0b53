// An output written as a hidden temporary beside its path and renamed into place only when
// complete, so that an error or a signal leaves nothing behind: the generator's rule for every
// file it writes (the cloud, the OctoMap tree, the layout). SIGINT, SIGTERM and SIGHUP remove
// every temporary still open, then end the process as the signal would.
#pragma once

#include <cstdio>
#include <string>

namespace city {

class TemporaryFile {
 public:
  // Creates the temporary (mode as an ordinary new file's); throws std::runtime_error naming
  // `path` on failure.
  explicit TemporaryFile(const std::string& path);
  TemporaryFile(const TemporaryFile&) = delete;
  TemporaryFile& operator=(const TemporaryFile&) = delete;
  ~TemporaryFile();  // unless published: the temporary is removed

  const std::string& path() const { return path_; }
  FILE* file() const { return file_; }

  void write(const void* data, size_t bytes);  // throws on a short write (disk full)
  // Flushes, syncs and closes the temporary; throws on any failure.
  void finish();
  // Renames the finished temporary into place.
  void publish();

  [[noreturn]] void fail(const char* what) const;

 private:
  std::string path_, tmp_;
  FILE* file_ = nullptr;
  int slot_ = -1;  // in the table the signal handler reads
};

}  // namespace city
