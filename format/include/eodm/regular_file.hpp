// Opening a file to read it, only when it is a regular file: the one rule every reader of the
// runtime and the compiler follows (docs/cli.md, "Only regular files"). A FIFO would block the
// open itself until a writer came, a device could never end, a directory is no map, so the
// path is refused before it is opened: stat() first, then open() without blocking (O_NONBLOCK,
// so that a FIFO swapped in between cannot hang it either) and fstat() of what was opened, which
// must still be a regular file. Header-only and POSIX-only, like the rest of eodm/format.
#pragma once

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <string>

namespace eodm {

// What a file that is neither a regular one nor a directory is, for the message.
inline const char* nonRegularKind(mode_t mode) {
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode) || S_ISBLK(mode)) return "a device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a plain file";
}

// The one answer every reader gives to a directory where it reads a file.
inline std::string isADirectory(const std::string& path) { return path + ": is a directory, not a file"; }

// An open descriptor of a regular file and its size, or, when the path could not be opened or
// is not a regular file, fd = -1 and a message naming the path.
struct RegularFile {
  int fd = -1;
  uint64_t size = 0;
  uint64_t device = 0, inode = 0;  // which file it is: a reader that reopens its path compares them
  std::string error;
};

inline RegularFile openRegularFile(const std::string& path) {
  RegularFile f;
  auto refuse = [&](const std::string& what) {
    f.error = path + ": " + what;
    return f;
  };
  auto notRegular = [&](mode_t mode) {
    if (S_ISDIR(mode)) {
      f.error = isADirectory(path);
      return f;
    }
    return refuse(std::string("not a regular file (") + nonRegularKind(mode) + "); only regular files are read");
  };
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return refuse(std::string("cannot open for reading: ") + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) return notRegular(st.st_mode);
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) return refuse(std::string("cannot open for reading: ") + std::strerror(errno));
  struct stat opened {};
  const bool statted = ::fstat(fd, &opened) == 0;
  const int e = errno;
  if (!statted || !S_ISREG(opened.st_mode)) {
    ::close(fd);
    return statted ? notRegular(opened.st_mode) : refuse(std::string("cannot stat: ") + std::strerror(e));
  }
  // Reads of a regular file never see O_NONBLOCK; cleared anyway, for whatever reads it next.
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  f.fd = fd;
  f.size = static_cast<uint64_t>(opened.st_size);
  f.device = static_cast<uint64_t>(opened.st_dev);
  f.inode = static_cast<uint64_t>(opened.st_ino);
  return f;
}

}  // namespace eodm
