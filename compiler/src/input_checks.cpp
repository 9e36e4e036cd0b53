#include "input_checks.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>

#include "eodm/regular_file.hpp"
#include "eodm/world_units.hpp"

#include "eodmc/node_list.hpp"
#include "reader_messages.hpp"

namespace eodmc {

std::optional<double> parseDecimal(const std::string& text) {
  auto digit = [&](size_t i) { return i < text.size() && std::isdigit(static_cast<unsigned char>(text[i])); };
  size_t i = 0, digits = 0;
  if (i < text.size() && (text[i] == '+' || text[i] == '-')) ++i;
  while (digit(i)) ++i, ++digits;
  if (i < text.size() && text[i] == '.')
    for (++i; digit(i); ++i) ++digits;
  if (digits == 0) return std::nullopt;
  if (i < text.size() && (text[i] == 'e' || text[i] == 'E')) {
    ++i;
    if (i < text.size() && (text[i] == '+' || text[i] == '-')) ++i;
    size_t exponent = 0;
    while (digit(i)) ++i, ++exponent;
    if (exponent == 0) return std::nullopt;
  }
  if (i != text.size()) return std::nullopt;
  errno = 0;
  const double v = std::strtod(text.c_str(), nullptr);
  if (!std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<uint64_t> parseCount(const std::string& text, uint64_t max) {
  if (text.empty() || text.size() > 20) return std::nullopt;
  uint64_t v = 0;
  for (char c : text) {
    if (!std::isdigit(static_cast<unsigned char>(c))) return std::nullopt;
    const uint64_t d = static_cast<uint64_t>(c - '0');
    if (v > (max - d) / 10) return std::nullopt;
    v = v * 10 + d;
  }
  return v;
}

void checkWorldUnits(const std::string& what, double voxelSize, const double* origin, int dimension) {
  if (const char* why = eodm::voxelSizeProblem(voxelSize)) throw InputError(what + ": " + why);
  for (int a = 0; a < dimension; ++a)
    if (const char* why = eodm::originProblem(voxelSize, origin[a])) throw InputError(what + ": " + why);
}

void refuseDirectory(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) throw InputError(eodm::isADirectory(path));
}

RegularFileStream::RegularFileStream(const std::string& path) {
  const eodm::RegularFile file = eodm::openRegularFile(path);
  if (file.fd < 0) throw InputError(file.error);
  buffer_.fd = file.fd;
  size_ = file.size;
}

RegularFileStream::~RegularFileStream() { ::close(buffer_.fd); }

RegularFileStream::Buffer::int_type RegularFileStream::Buffer::underflow() {
  if (gptr() < egptr()) return traits_type::to_int_type(*gptr());
  ssize_t got;
  do got = ::read(fd, bytes, sizeof bytes);
  while (got < 0 && errno == EINTR);
  if (got < 0) throw InputError(std::string("read error: ") + std::strerror(errno));
  setg(bytes, bytes, bytes + got);
  return got == 0 ? traits_type::eof() : traits_type::to_int_type(*gptr());
}

RegularFileStream::Buffer::pos_type RegularFileStream::Buffer::seekoff(off_type off, std::ios_base::seekdir dir,
                                                        std::ios_base::openmode) {
  if (dir == std::ios_base::cur) off -= egptr() - gptr();  // the descriptor is ahead by the buffered bytes
  const off_t at = ::lseek(fd, off, dir == std::ios_base::beg ? SEEK_SET : dir == std::ios_base::cur ? SEEK_CUR : SEEK_END);
  setg(bytes, bytes, bytes);
  return at < 0 ? pos_type(off_type(-1)) : pos_type(at);
}

RegularFileStream::Buffer::pos_type RegularFileStream::Buffer::seekpos(pos_type pos, std::ios_base::openmode which) {
  return seekoff(off_type(pos), std::ios_base::beg, which);
}

uint64_t regularFileSize(const std::string& path) { return RegularFileStream(path).size(); }

}  // namespace eodmc
