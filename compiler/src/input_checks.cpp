#include "input_checks.hpp"

#include <sys/stat.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>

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
  // 2^16 voxels is the largest world the format holds; the runtime divides by the voxel size.
  constexpr double kEdge = 65536.0;
  if (!(voxelSize >= std::numeric_limits<double>::min()) || !std::isfinite(voxelSize * kEdge))
    throw InputError(what + ": the resolution (voxel size) must be a positive number from 2.3e-308 to 2.7e303");
  // Distinct too: coordinates up to |origin| + 2^16 voxels keep 12 bits below a voxel in a
  // double (2^40 voxels of range), so that the voxels and points within them stay apart.
  for (int a = 0; a < dimension; ++a)
    if (!std::isfinite(origin[a]) || !(std::fabs(origin[a]) + voxelSize * kEdge < voxelSize * 0x1p40))
      throw InputError(what + ": the origin must be finite and within 2^40 voxels of 0, so that the world's "
                       "voxels stay distinct in double precision");
}

namespace {

InputError isADirectory(const std::string& path) { return InputError(path + ": is a directory, not a file"); }

}  // namespace

void refuseDirectory(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) throw isADirectory(path);
}

uint64_t regularFileSize(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw cannotOpenForReading(path);
  if (S_ISDIR(st.st_mode)) throw isADirectory(path);
  if (!S_ISREG(st.st_mode))
    throw InputError(path + ": not a regular file (" +
                     std::string(S_ISFIFO(st.st_mode)  ? "a FIFO"
                                 : S_ISDIR(st.st_mode) ? "a directory"
                                 : S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode) ? "a device"
                                                                               : "not a plain file") +
                     "); eodmc reads maps from regular files only");
  return static_cast<uint64_t>(st.st_size);
}

}  // namespace eodmc
