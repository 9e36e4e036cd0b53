#include "pcd_reader.hpp"

#include <lzf.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

#include "eodmc/input_error.hpp"
#include "memory_budget.hpp"
#include "reader_messages.hpp"

namespace eodmc {

namespace {

constexpr size_t kBatch = 4096;
constexpr uint64_t kChunkBytes = 1 << 20;
// PCL before 1.8 stretched a binary file by a page and never cut it back: the page's zeros
// follow the data. Larger pages than 64 KiB are not in use.
constexpr uint64_t kMaxPadding = 1 << 16;
// LZF's longest back reference, 3 bytes, unpacks to 264: no block unpacks to more than 88 times
// its size.
constexpr uint64_t kLzfMaxRatio = 88;

// a * b as text, or "more than 2^64" when it overflows.
std::string product(uint64_t a, uint64_t b) {
  if (a != 0 && b > UINT64_MAX / a) return "more than 2^64";
  return std::to_string(a * b);
}

uint32_t littleEndian32(const unsigned char* b) {
  return uint32_t{b[0]} | uint32_t{b[1]} << 8 | uint32_t{b[2]} << 16 | uint32_t{b[3]} << 24;
}

// A coordinate's bytes as the float or double they are (PCD is little-endian, as every host PCL
// runs on).
double coordinate(const unsigned char* b, uint32_t size) {
  if (size == 4) {
    float f;
    std::memcpy(&f, b, 4);
    return f;
  }
  double d;
  std::memcpy(&d, b, 8);
  return d;
}

// The byte offsets of x, y and z inside a record laid out field after field (`packed`: padding
// left out, as in binary_compressed planes).
void fieldOffsets(const PcdHeader& h, bool packed, uint64_t out[3]) {
  for (int a = 0; a < 3; ++a) {
    out[a] = 0;
    for (int i = 0; i < h.xyz[a]; ++i)
      if (!packed || !h.fields[static_cast<size_t>(i)].padding()) out[a] += h.fields[static_cast<size_t>(i)].bytes();
  }
}

}  // namespace

// Points on their way to the sink: NaN points counted and dropped, infinite ones refused.
class PcdReader::Batch {
 public:
  Batch(const PcdReader& reader, const std::function<void(const PcdPoint*, size_t)>& sink)
      : reader_(reader), sink_(sink) {
    points_.reserve(kBatch);
  }

  void add(double x, double y, double z, uint64_t at) {
    ++counts.points;
    if (std::isnan(x) || std::isnan(y) || std::isnan(z)) {
      ++counts.withoutReturn;
      return;
    }
    const double p[3] = {x, y, z};
    for (int a = 0; a < 3; ++a)
      if (std::isinf(p[a]))
        throw InputError(reader_.where(at) + ": point " + std::to_string(counts.points - 1) + " has " + "xyz"[a] +
                         " = " + (p[a] > 0 ? "inf" : "-inf") +
                         ": only NaN marks a point without a return, and an infinite point has no voxel");
    points_.push_back({{x, y, z}, at});
    if (points_.size() == kBatch) flush();
  }

  void flush() {
    if (!points_.empty()) sink_(points_.data(), points_.size());
    points_.clear();
  }

  PcdCounts counts;

 private:
  const PcdReader& reader_;
  const std::function<void(const PcdPoint*, size_t)>& sink_;
  std::vector<PcdPoint> points_;
};

PcdReader::PcdReader(const std::string& path, uint64_t maxMemory)
    : path_(path), maxMemory_(maxMemory), file_(path), header_(readPcdHeader(file_.stream(), path)) {}

std::string PcdReader::where(uint64_t at) const {
  switch (header_.data) {
    case PcdData::Ascii: return path_ + ":" + std::to_string(at);
    case PcdData::Binary: return path_ + ": byte " + std::to_string(at);
    case PcdData::BinaryCompressed: return path_ + ": point " + std::to_string(at) + " of the binary_compressed data";
  }
  return path_;
}

PcdCounts PcdReader::read(const std::function<void(const PcdPoint*, size_t)>& sink) {
  Batch batch(*this, sink);
  switch (header_.data) {
    case PcdData::Ascii: readAscii(batch); break;
    case PcdData::Binary: readBinary(batch); break;
    case PcdData::BinaryCompressed: readCompressed(batch); break;
  }
  batch.flush();
  return batch.counts;
}

void PcdReader::readAscii(Batch& batch) {
  const PcdHeader& h = header_;
  std::istream& in = file_.stream();
  auto fail = [&](uint64_t line, const std::string& why) {
    throw InputError(path_ + ":" + std::to_string(line) + ": " + why);
  };
  std::string text;
  uint64_t line = h.dataLine, read = 0;
  bool lastEnded = true;  // the last point's line ended with a newline
  // The coordinate fields' places among the tokens, and their sizes.
  uint64_t slot[3];
  for (int a = 0; a < 3; ++a) {
    slot[a] = 0;
    for (int i = 0; i < h.xyz[a]; ++i) slot[a] += h.fields[static_cast<size_t>(i)].count;
  }
  while (std::getline(in, text)) {
    ++line;
    const bool ended = !in.eof();
    if (!text.empty() && text.back() == '\r') text.pop_back();
    double xyz[3] = {0, 0, 0};
    uint64_t tokens = 0;
    size_t i = 0;
    while (i < text.size()) {
      const unsigned char b = static_cast<unsigned char>(text[i]);
      if (b == ' ' || b == '\t') {
        ++i;
        continue;
      }
      const size_t start = i;
      while (i < text.size() && text[i] != ' ' && text[i] != '\t') {
        const unsigned char c = static_cast<unsigned char>(text[i]);
        if (c < 0x20 || c >= 0x7f) {
          char hex[8];
          std::snprintf(hex, sizeof hex, "0x%02x", c);
          fail(line, std::string("binary data (byte ") + hex + ") in ascii point data");
        }
        ++i;
      }
      for (int a = 0; a < 3; ++a) {
        if (tokens != slot[a]) continue;
        const char* first = text.data() + start;
        const char* last = text.data() + i;
        if (last - first > 1 && *first == '+' && first[1] != '-' && first[1] != '+') ++first;
        std::from_chars_result r{};
        if (h.fields[static_cast<size_t>(h.xyz[a])].size == 4) {
          float f = 0;
          r = std::from_chars(first, last, f);
          xyz[a] = f;
        } else {
          r = std::from_chars(first, last, xyz[a]);
        }
        if (r.ec != std::errc() || r.ptr != last)
          fail(line, std::string(1, "xyz"[a]) + " '" + shortened(text.substr(start, i - start)) + "' is not a " +
                         (h.fields[static_cast<size_t>(h.xyz[a])].size == 4 ? "4-byte float" : "8-byte float"));
      }
      ++tokens;
    }
    if (tokens == 0) continue;  // a blank line
    if (read == h.points) fail(line, "a point beyond POINTS " + std::to_string(h.points));
    if (tokens != h.tokens)
      fail(line, "a point of " + std::to_string(tokens) + " values, where the FIELDS make " + std::to_string(h.tokens));
    batch.add(xyz[0], xyz[1], xyz[2], line);
    ++read;
    lastEnded = ended;
  }
  if (read < h.points)
    fail(line, "the file ends after " + std::to_string(read) + " of POINTS " + std::to_string(h.points) + " points");
  if (!lastEnded) fail(line, "the last point's line has no newline at its end: the file is cut short inside it");
}

void PcdReader::readBinary(Batch& batch) {
  const PcdHeader& h = header_;
  const uint64_t record = h.recordBytes, have = dataBytes();
  if (h.points > have / record)
    throw InputError(path_ + ":" + std::to_string(h.pointsLine) + ": POINTS " + std::to_string(h.points) + " of " +
                     std::to_string(record) + " bytes each need " + product(h.points, record) +
                     " bytes of binary data, but the file holds " + std::to_string(have) + " after its header");
  uint64_t offsets[3];
  fieldOffsets(h, false, offsets);
  uint32_t sizes[3];
  for (int a = 0; a < 3; ++a) sizes[a] = h.fields[static_cast<size_t>(h.xyz[a])].size;
  // Whole records per chunk: at most max(1 MiB, one record), and one record is in the file.
  const uint64_t perChunk = std::max<uint64_t>(1, kChunkBytes / record);
  std::vector<unsigned char> chunk(static_cast<size_t>(std::min(perChunk, h.points) * record));
  std::istream& in = file_.stream();
  uint64_t at = h.dataOffset;
  for (uint64_t done = 0; done < h.points;) {
    const uint64_t n = std::min(perChunk, h.points - done);
    in.read(reinterpret_cast<char*>(chunk.data()), static_cast<std::streamsize>(n * record));
    if (static_cast<uint64_t>(in.gcount()) != n * record)
      throw InputError(where(at + static_cast<uint64_t>(in.gcount())) + ": the file ends inside point " +
                       std::to_string(done + static_cast<uint64_t>(in.gcount()) / record) + " (it changed while read)");
    for (uint64_t k = 0; k < n; ++k, at += record) {
      const unsigned char* r = chunk.data() + k * record;
      batch.add(coordinate(r + offsets[0], sizes[0]), coordinate(r + offsets[1], sizes[1]),
                coordinate(r + offsets[2], sizes[2]), at);
    }
    done += n;
  }
  readPadding(at);
}

void PcdReader::readPadding(uint64_t from) {
  const uint64_t left = file_.size() - from;
  const std::string why = std::to_string(left) + " bytes after the point data: only PCL 1.7's page padding, fewer "
                          "than 64 KiB of zeros, may follow it (does the header say less than the file holds?)";
  if (left == 0) return;
  if (left >= kMaxPadding) throw InputError(path_ + ": byte " + std::to_string(from) + ": " + why);
  std::vector<char> rest(static_cast<size_t>(left));
  std::istream& in = file_.stream();
  in.read(rest.data(), static_cast<std::streamsize>(left));
  for (uint64_t i = 0; i < static_cast<uint64_t>(in.gcount()); ++i)
    if (rest[i] != 0) throw InputError(path_ + ": byte " + std::to_string(from + i) + ": " + why);
}

void PcdReader::readCompressed(Batch& batch) {
  const PcdHeader& h = header_;
  const std::string sizesAt = path_ + ": byte " + std::to_string(h.dataOffset);
  if (dataBytes() < 8)
    throw InputError(sizesAt + ": the file ends before the binary_compressed sizes (two 4-byte numbers)");
  std::istream& in = file_.stream();
  unsigned char sizes[8];
  in.read(reinterpret_cast<char*>(sizes), 8);
  if (in.gcount() != 8) throw InputError(sizesAt + ": the file ends before the binary_compressed sizes");
  const uint64_t packed = littleEndian32(sizes), unpacked = littleEndian32(sizes + 4);
  const uint64_t have = dataBytes() - 8;
  if (h.points > UINT64_MAX / h.packedBytes || unpacked != h.points * h.packedBytes)
    throw InputError(sizesAt + ": binary_compressed data of " + std::to_string(unpacked) + " bytes, but POINTS " +
                     std::to_string(h.points) + " of " + std::to_string(h.packedBytes) +
                     " bytes each (the fields but padding) make " + product(h.points, h.packedBytes));
  if (packed == 0 || packed > have)
    throw InputError(sizesAt + ": binary_compressed data of " + std::to_string(packed) + " compressed bytes, but the "
                     "file holds " + std::to_string(have) + " after the sizes");
  if (unpacked > kLzfMaxRatio * packed)
    throw InputError(sizesAt + ": " + std::to_string(packed) + " compressed bytes cannot unpack to " +
                     std::to_string(unpacked) + ": LZF unpacks at most 88 bytes from each");
  // LZF unpacks a block whole: the compressed and the unpacked bytes are held at once.
  if (maxMemory_ != 0 && packed + unpacked > maxMemory_)
    throw InputError(sizesAt + ": binary_compressed data of " + std::to_string(packed) + " bytes unpacking to " +
                     std::to_string(unpacked) + " needs both at once, " + formatBytes(packed + unpacked) +
                     ", more than --max-memory " + formatBytes(maxMemory_) + "; raise --max-memory");
  std::unique_ptr<unsigned char[]> in8(new unsigned char[packed]);
  in.read(reinterpret_cast<char*>(in8.get()), static_cast<std::streamsize>(packed));
  if (static_cast<uint64_t>(in.gcount()) != packed)
    throw InputError(sizesAt + ": the file ends inside the binary_compressed data (it changed while read)");
  readPadding(h.dataOffset + 8 + packed);
  std::unique_ptr<unsigned char[]> planes(new unsigned char[unpacked]);
  errno = 0;
  const unsigned got = lzf_decompress(in8.get(), static_cast<unsigned>(packed), planes.get(), static_cast<unsigned>(unpacked));
  if (got == 0)
    throw InputError(sizesAt + ": the binary_compressed data " +
                     (errno == E2BIG ? "unpacks to more than the " + std::to_string(unpacked) + " bytes it declares"
                                     : std::string("is not LZF data (liblzf: corrupt input)")));
  if (got != unpacked)
    throw InputError(sizesAt + ": the binary_compressed data unpacks to " + std::to_string(got) + " bytes, not the " +
                     std::to_string(unpacked) + " it declares");
  in8.reset();
  uint64_t offsets[3];
  fieldOffsets(h, true, offsets);
  const unsigned char* plane[3];
  uint32_t size[3];
  for (int a = 0; a < 3; ++a) {
    plane[a] = planes.get() + offsets[a] * h.points;  // the planes before it: their bytes per point, each
    size[a] = h.fields[static_cast<size_t>(h.xyz[a])].size;
  }
  for (uint64_t i = 0; i < h.points; ++i)
    batch.add(coordinate(plane[0] + i * size[0], size[0]), coordinate(plane[1] + i * size[1], size[1]),
              coordinate(plane[2] + i * size[2], size[2]), i);
}

}  // namespace eodmc
