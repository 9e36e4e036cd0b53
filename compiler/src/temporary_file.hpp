// A file written beside its destination that becomes the destination only once complete, and
// otherwise leaves nothing behind (docs/cli.md, "No partial outputs"):
//   - Where the filesystem has unnamed files (Linux O_TMPFILE), the data goes into one, which gets
//     a name (linkat) only when complete and is then renamed over the destination: a SIGKILL at
//     any earlier point leaves nothing, and only the instant between link and rename has a name.
//   - Elsewhere, a named temporary DESTINATION.tmp.XXXXXX (mkstemp).
// Named temporaries are registered while they exist: the handlers that
// installTemporaryCleanup() sets up for TERM, INT and HUP remove them before the process ends
// with the signal, and an exception or a failed commit removes them too.
//
// One rule for every output (docs/cli.md, "No partial outputs"): symbolic links are followed. A
// destination that is, or whose links end at, a device, FIFO or terminal is written in place
// (writesInPlace); renaming over it would replace the device itself (as root, even /dev/full).
// A regular file is replaced by a temporary beside the file the links end at, renamed over
// that file, so the links stay and keep naming it; the replaced file's mode and owner are kept.
// A link to nothing is refused, and so is a directory.
#pragma once

#include <string>
#include <vector>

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

  std::string shown_;        // the destination as given, for messages
  std::string destination_;  // the file its symbolic links end at, which commit() replaces
  std::string name_;  // the named temporary, when there is one
  bool replaces_ = false;    // an existing file: its mode and owner are kept
  unsigned mode_ = 0644;
  unsigned owner_ = 0, group_ = 0;
  int fd_ = -1;
  int slot_ = -1;     // its registration for the signal handlers
  bool unnamed_ = false;
};

// True when `path` exists and is not a regular file (after its symbolic links): a device, a
// FIFO, a terminal, which outputs are written to in place. Throws std::runtime_error for a
// directory.
bool writesInPlace(const std::string& path);

// Throws std::runtime_error when `output`, an existing regular file or directory, is one of
// `inputs` (the same device and inode, by any path or link): writing it would destroy a source
// it is made from. A device or FIFO output is written in place and replaces nothing; "-" is
// stdin or stdout.
void refuseOutputOverInputs(const std::vector<std::string>& inputs, const std::string& output);

// Installs the TERM, INT and HUP handlers that remove registered temporaries (once; safe to call
// again). eodmc calls it at start-up; a program using the compiler library may too.
void installTemporaryCleanup();

// Removes every registered temporary now (async-signal-safe): for a process about to end
// without unwinding (the memory watch).
void removeRegisteredTemporaries();

}  // namespace eodmc
