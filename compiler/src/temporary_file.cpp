#include "temporary_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace eodmc {

namespace {

// The registry the signal handlers read: fixed slots of NUL-terminated paths, claimed and
// released through an atomic flag, so that a handler touches no lock and no allocation.
constexpr int kSlots = 16;
constexpr size_t kPathMax = 4096;
struct Slot {
  std::atomic<int> state{0};  // 0 free, 1 being written, 2 holds a path
  char path[kPathMax];
};
Slot slots[kSlots];

int registerPath(const std::string& path) {
  if (path.size() >= kPathMax) return -1;
  for (int i = 0; i < kSlots; ++i) {
    int expected = 0;
    if (!slots[i].state.compare_exchange_strong(expected, 1)) continue;
    std::memcpy(slots[i].path, path.c_str(), path.size() + 1);
    slots[i].state.store(2);
    return i;
  }
  return -1;  // more than kSlots at once: still removed on exceptions, not on signals
}

void unregister(int slot) {
  if (slot >= 0) slots[slot].state.store(0);
}

extern "C" void removeTemporariesAndDie(int sig) {
  removeRegisteredTemporaries();
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

// The file the symbolic links of `path` end at (`path` itself when it is no link, or is new).
std::string finalTarget(const std::string& path) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) return path;
  char* resolved = ::realpath(path.c_str(), nullptr);
  if (resolved == nullptr)
    throw std::runtime_error(path + ": a symbolic link to nothing (" + std::strerror(errno) +
                             "); give the file itself as the output");
  const std::string target = resolved;
  std::free(resolved);
  return target;
}

std::string directoryOf(const std::string& path) {
  const size_t slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

}  // namespace

void removeRegisteredTemporaries() {
  for (Slot& s : slots)
    if (s.state.load() == 2) ::unlink(s.path);
}

void installTemporaryCleanup() {
  static std::atomic<bool> installed{false};
  if (installed.exchange(true)) return;
  for (const int sig : {SIGTERM, SIGINT, SIGHUP}) {
    struct sigaction sa {};
    sa.sa_handler = removeTemporariesAndDie;
    sigemptyset(&sa.sa_mask);
    ::sigaction(sig, &sa, nullptr);
  }
}

bool writesInPlace(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return false;
  if (S_ISDIR(st.st_mode)) throw std::runtime_error(path + ": is a directory");
  return !S_ISREG(st.st_mode);
}

void refuseOutputOverInputs(const std::vector<std::string>& inputs, const std::string& output) {
  struct stat out {};
  if (output == "-" || ::stat(output.c_str(), &out) != 0) return;  // stdout, or a new file
  // A device or FIFO is written in place (writesInPlace), never replaced; stdin and stdout may
  // be one terminal.
  if (!S_ISREG(out.st_mode) && !S_ISDIR(out.st_mode)) return;
  for (const std::string& input : inputs) {
    struct stat in {};
    if (input != "-" && ::stat(input.c_str(), &in) == 0 && in.st_dev == out.st_dev && in.st_ino == out.st_ino)
      throw std::runtime_error(output + ": is the input " + input + " itself; write the output to another " +
                               (S_ISDIR(out.st_mode) ? "directory" : "file"));
  }
}

TemporaryFile::TemporaryFile(const std::string& destination)
    : shown_(destination), destination_(finalTarget(destination)) {
  struct stat st {};
  if (::stat(destination_.c_str(), &st) == 0 && S_ISREG(st.st_mode)) {
    replaces_ = true;
    mode_ = st.st_mode & 07777;
    owner_ = st.st_uid;
    group_ = st.st_gid;
  }
#ifdef O_TMPFILE
  // EODMC_NAMED_TEMPORARIES: the named path everywhere (docs/cli.md), for a filesystem whose
  // unnamed files misbehave, and for the tests of that path.
  static const bool namedOnly = std::getenv("EODMC_NAMED_TEMPORARIES") != nullptr;
  if (!namedOnly) fd_ = ::open(directoryOf(destination_).c_str(), O_TMPFILE | O_RDWR | O_CLOEXEC, 0644);
  unnamed_ = fd_ >= 0;
#endif
  if (fd_ < 0) {
    // Block the handled signals while the name is created and registered: a signal between
    // the two would leave it behind.
    sigset_t block, old;
    sigemptyset(&block);
    for (const int sig : {SIGTERM, SIGINT, SIGHUP}) sigaddset(&block, sig);
    ::pthread_sigmask(SIG_BLOCK, &block, &old);
    name_ = destination_ + ".tmp.XXXXXX";
    fd_ = ::mkstemp(name_.data());
    const int e = errno;
    if (fd_ >= 0) slot_ = registerPath(name_);
    ::pthread_sigmask(SIG_SETMASK, &old, nullptr);
    if (fd_ < 0) {
      name_.clear();
      throw std::runtime_error(shown_ + ": cannot create a temporary file: " + std::strerror(e));
    }
  }
}

TemporaryFile::~TemporaryFile() { discard(); }

void TemporaryFile::discard() {
  if (fd_ >= 0) ::close(fd_), fd_ = -1;
  if (!name_.empty()) ::unlink(name_.c_str()), name_.clear();
  unregister(slot_);
  slot_ = -1;
}

void TemporaryFile::fail(const char* what, int error) {
  discard();
  throw std::runtime_error(shown_ + ": " + what + ": " + std::strerror(error));
}

void TemporaryFile::commit() {
  if (fd_ < 0) throw std::runtime_error(shown_ + ": the temporary file is gone");
  // The owner first (changing it clears set-id bits), then the mode. Only root may give a file
  // away: for anyone else a refused chown leaves the new file theirs, as any file they write is.
  if (replaces_ && ::fchown(fd_, owner_, group_) != 0 && ::geteuid() == 0)
    fail("cannot keep the replaced file's owner", errno);
  if (::fchmod(fd_, mode_) != 0 || ::fsync(fd_) != 0) fail("cannot finish writing", errno);
  if (unnamed_) {
    // The unnamed file gets a unique name beside the destination (linkat through /proc: no
    // privilege needed), registered like any temporary until the rename.
    char proc[64];
    std::snprintf(proc, sizeof proc, "/proc/self/fd/%d", fd_);
    sigset_t block, old;
    sigemptyset(&block);
    for (const int sig : {SIGTERM, SIGINT, SIGHUP}) sigaddset(&block, sig);
    for (int attempt = 0; attempt < 100 && name_.empty(); ++attempt) {
      char suffix[32];
      std::snprintf(suffix, sizeof suffix, ".tmp.%d.%d", static_cast<int>(::getpid()), attempt);
      const std::string candidate = destination_ + suffix;
      ::pthread_sigmask(SIG_BLOCK, &block, &old);
      if (::linkat(AT_FDCWD, proc, AT_FDCWD, candidate.c_str(), AT_SYMLINK_FOLLOW) == 0) {
        name_ = candidate;
        slot_ = registerPath(name_);
      }
      const int e = errno;
      ::pthread_sigmask(SIG_SETMASK, &old, nullptr);
      if (name_.empty() && e != EEXIST) fail("cannot name the finished temporary file", e);
    }
    if (name_.empty()) fail("cannot name the finished temporary file", EEXIST);
  }
  if (::close(fd_) != 0) {
    fd_ = -1;
    fail("cannot finish writing", errno);
  }
  fd_ = -1;
  if (::rename(name_.c_str(), destination_.c_str()) != 0) fail("cannot rename the temporary file into place", errno);
  name_.clear();  // it is the destination now
  unregister(slot_);
  slot_ = -1;
}

}  // namespace eodmc
