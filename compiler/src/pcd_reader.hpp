// The points of a PCD v0.7 point cloud (docs/cli.md, "Point cloud input"), streamed: after the
// header (pcd_header.hpp) the records are read in order and handed on in batches, so that the
// reader holds a batch and a buffer, never the cloud.
//
// - ascii: one point per line, each field's elements as whitespace-separated tokens (padding
//   fields "_" too); x, y and z are parsed as the float or double they are (a 4-byte float's
//   text reads back as that float, so ascii and binary clouds of the same floats are the same
//   points), the other fields' tokens are counted, not interpreted. Blank lines are skipped; the
//   last point's line must end with a newline (else the file was cut inside it).
// - binary: fixed-size little-endian records, read in chunks of about 1 MiB.
// - binary_compressed: two little-endian uint32 sizes (compressed, unpacked), then one LZF block
//   of the fields' planes (every point's x, then every y, ...; padding fields left out), as
//   PCL writes it. LZF decompresses a block whole, so this one encoding holds the compressed and
//   the unpacked bytes at once: checked against the header, the file and --max-memory before
//   anything is allocated, and decompressed by Debian's liblzf.
// After the last point only PCL 1.7's page padding may follow a binary file: fewer than 64 KiB of
// zero bytes.
//
// A point with a NaN coordinate is skipped and counted: PCL's mark of a point without a return
// (an organized cloud's empty pixel). An infinite coordinate is an error naming the point: no
// sensor measures one. Every error is an InputError naming the file and the line or byte.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "input_checks.hpp"
#include "pcd_header.hpp"

namespace eodmc {

struct PcdPoint {
  double xyz[3];
  uint64_t at;  // where it is (PcdReader::where): its line, its record's first byte, or its index
};

struct PcdCounts {
  uint64_t points = 0;         // every point the file holds
  uint64_t withoutReturn = 0;  // of them, those with a NaN coordinate, skipped
};

class PcdReader {
 public:
  // Opens the file (a regular file: eodm/regular_file.hpp) and reads its header. maxMemory bounds
  // the binary_compressed buffers (0: no limit).
  PcdReader(const std::string& path, uint64_t maxMemory);

  const PcdHeader& header() const { return header_; }

  // Reads the points once, handing every point whose coordinates are finite to `sink`, in the
  // file's order, in batches of up to 4096.
  PcdCounts read(const std::function<void(const PcdPoint* points, size_t count)>& sink);

  // What a message names for a point's `at`: "cloud.pcd:12", "cloud.pcd: byte 1234" or
  // "cloud.pcd: point 17 of the binary_compressed data".
  std::string where(uint64_t at) const;

 private:
  class Batch;
  void readAscii(Batch& batch);
  void readBinary(Batch& batch);
  void readCompressed(Batch& batch);
  void readPadding(uint64_t from);
  uint64_t dataBytes() const { return file_.size() - header_.dataOffset; }

  std::string path_;
  uint64_t maxMemory_;
  RegularFileStream file_;
  PcdHeader header_;
};

}  // namespace eodmc
