// The header of a PCD v0.7 point cloud (PCL's format; docs/cli.md, "Point cloud input"), read
// line by line and strictly: the entries in the order v0.7 prescribes,
//   VERSION 0.7 / FIELDS / SIZE / TYPE / [COUNT] / WIDTH / HEIGHT / [VIEWPOINT] / POINTS / DATA
// each once (COUNT defaults to 1 per field, VIEWPOINT to 0 0 0 1 0 0 0, as in PCL), '#' comment
// and blank lines anywhere before DATA. Every error is an InputError "file:line: reason".
//
// Why not PCL: libpcl-dev pulls in about 459 Debian packages (Boost, VTK, Qt) for a format whose
// header is ten lines (docs/design.md).
#pragma once

#include <cstdint>
#include <istream>
#include <string>
#include <vector>

namespace eodmc {

enum class PcdData { Ascii, Binary, BinaryCompressed };

struct PcdField {
  std::string name;
  char type = 'F';      // 'I' (signed), 'U' (unsigned) or 'F' (floating point)
  uint32_t size = 4;    // bytes of one element: 1, 2, 4 or 8 (F: 4 or 8)
  uint64_t count = 1;   // elements per point
  uint64_t bytes() const { return size * count; }
  // PCL's padding field: bytes in a binary record, tokens in an ascii line, nothing in
  // binary_compressed data (PCL's writer and reader leave it out there).
  bool padding() const { return name == "_"; }
};

struct PcdHeader {
  std::vector<PcdField> fields;
  uint64_t width = 0, height = 0, points = 0;  // points = width * height; height > 1: organized
  double viewpoint[7] = {0, 0, 0, 1, 0, 0, 0}; // tx ty tz qw qx qy qz: the sensor's pose
  PcdData data = PcdData::Ascii;
  int xyz[3] = {-1, -1, -1};  // the fields x, y and z (TYPE F, SIZE 4 or 8, COUNT 1)
  uint64_t recordBytes = 0;   // one binary record: every field, padding included
  uint64_t packedBytes = 0;   // one point in binary_compressed data: padding left out
  uint64_t tokens = 0;        // one ascii line: every field's elements
  uint64_t dataOffset = 0;    // the first byte after the DATA line
  uint64_t dataLine = 0;      // the DATA line's number (ascii points follow it)
  uint64_t pointsLine = 0;    // the POINTS line's number
};

// "ascii", "binary", "binary_compressed".
const char* pcdDataName(PcdData data);

// Reads the header from the start of `in`, a file of `fileBytes` bytes called `name` in messages.
PcdHeader readPcdHeader(std::istream& in, const std::string& name);

}  // namespace eodmc
