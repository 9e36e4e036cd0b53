// A file written beside its destination that becomes the destination only once complete, and
// otherwise leaves nothing behind (docs/cli.md, "No partial outputs"):
//   - Where the filesystem has unnamed files (Linux O_TMPFILE), the data goes into one, which gets
//     a name (linkat) only when complete and is then renamed over the destination: a SIGKILL at
//     any earlier point leaves nothing, and only the instant between link and rename has a name.
//   - Elsewhere, a named temporary DESTINATION.tmp.XXXXXX (mkstemp).
// Named temporaries are registered while they exist: the handlers that
// installTemporaryCleanup() sets up for TERM, INT and HUP remove them before the process ends
// with the signal, and an exception or a failed commit removes them too.
#pragma once

#include <string>

namespace eodmc {

class TemporaryFile {
 public:
  // Throws std::runtime_error naming `destination` when the temporary cannot be created.
  explicit TemporaryFile(const std::string& destination);
  ~TemporaryFile();  // not committed: nothing of it remains
  TemporaryFile(const TemporaryFile&) = delete;
  TemporaryFile& operator=(const TemporaryFile&) = delete;

  int fd() const { return fd_; }

  // Mode 0644, fsync, then in place of the destination (atomically: a reader sees the old file or
  // the new one). Throws std::runtime_error, leaving no temporary behind.
  void commit();

 private:
  [[noreturn]] void fail(const char* what, int error);
  void discard();

  std::string destination_;
  std::string name_;  // the named temporary, when there is one
  int fd_ = -1;
  int slot_ = -1;     // its registration for the signal handlers
  bool unnamed_ = false;
};

// Installs the TERM, INT and HUP handlers that remove registered temporaries (once; safe to call
// again). eodmc calls it at start-up; a program using the compiler library may too.
void installTemporaryCleanup();

// Removes every registered temporary now (async-signal-safe): for a process about to end
// without unwinding (the memory watch).
void removeRegisteredTemporaries();

}  // namespace eodmc
