// What every reader checks before it trusts a number or a file (docs/cli.md, "Hostile input"):
// numbers are read strictly (decimal only: no hex, inf or nan, no fraction where a count is
// meant), a world's units must leave its corners finite and its voxel size divisible, and only
// regular files are read (a FIFO or a device could block or never end).
#pragma once

#include <cstdint>
#include <istream>
#include <optional>
#include <streambuf>
#include <string>

namespace eodmc {

// A decimal number in full: an optional sign, digits with at most one point, an optional
// exponent. nullopt for anything else, or when it overflows a double.
std::optional<double> parseDecimal(const std::string& text);

// A count: decimal digits only, at most `max`. nullopt for anything else.
std::optional<uint64_t> parseCount(const std::string& text, uint64_t max);

// Throws InputError("<what>: ...") unless voxelSize is a positive normal number and the world of
// 2^16 voxels from `origin` (its first `dimension` coordinates) has finite corners, within 2^40
// voxels of 0: eodm/world_units.hpp, the rule Map::open applies to a header too.
void checkWorldUnits(const std::string& what, double voxelSize, const double* origin, int dimension);

// Throws InputError("PATH: is a directory, not a file") when `path` is one: the one answer every
// command and reader gives to a directory where it reads a file.
void refuseDirectory(const std::string& path);

// A regular file open for reading, refused before it is opened when it is anything else (a FIFO,
// a device, a directory: eodm/regular_file.hpp), read as a stream from the descriptor that was
// checked. Every reader of the compiler opens its files through it.
class RegularFileStream {
 public:
  // Throws InputError naming `path` when it cannot be opened or is not a regular file.
  explicit RegularFileStream(const std::string& path);
  ~RegularFileStream();
  RegularFileStream(const RegularFileStream&) = delete;
  RegularFileStream& operator=(const RegularFileStream&) = delete;

  uint64_t size() const { return size_; }
  int fd() const { return buffer_.fd; }
  std::istream& stream() { return stream_; }

 private:
  // Reads the descriptor through a fixed buffer; seeks with lseek (tellg, seekg).
  struct Buffer : std::streambuf {
    int fd = -1;
    char bytes[1 << 16];
    int_type underflow() override;
    pos_type seekoff(off_type off, std::ios_base::seekdir dir, std::ios_base::openmode) override;
    pos_type seekpos(pos_type pos, std::ios_base::openmode which) override;
  };

  Buffer buffer_;
  std::istream stream_{&buffer_};
  uint64_t size_ = 0;
};

// The size in bytes of the regular file at `path`; throws InputError naming it when it cannot be
// opened or is not a regular file (a FIFO, a device, a directory).
uint64_t regularFileSize(const std::string& path);

}  // namespace eodmc
