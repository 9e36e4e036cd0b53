// PCD v0.7 point clouds written by the tests, one cloud in each of the three encodings PCL
// writes: ascii, binary and binary_compressed (LZF, through liblzf, as PCL's writer does: the
// fields' planes, padding fields "_" left out). Floats are printed with enough digits to read
// back as the same floats, so the three files hold the same points.
#pragma once

#include <lzf.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

namespace eodm::test {

struct PcdFieldSpec {
  std::string name;
  char type;      // 'I', 'U', 'F'
  int size;       // bytes
  int count = 1;  // elements
  int bytes() const { return size * count; }
};

struct PcdCloud {
  std::vector<PcdFieldSpec> fields;
  uint64_t width = 0, height = 1;
  std::string viewpoint = "0 0 0 1 0 0 0";
  std::vector<unsigned char> records;  // width * height binary records, field after field

  int recordBytes() const {
    int n = 0;
    for (const PcdFieldSpec& f : fields) n += f.bytes();
    return n;
  }
  uint64_t points() const { return width * height; }
};

// A cloud of float x, y, z points, and the fields that ride along: padding ("_", 4 bytes), an
// intensity, a packed rgb (U 4) and a normal of COUNT 3 (F 4), each filled from the point.
inline PcdCloud xyzCloud(const std::vector<std::array<double, 3>>& points, int coordinateSize = 4, uint64_t height = 1) {
  PcdCloud c;
  c.fields = {{"x", 'F', coordinateSize}, {"y", 'F', coordinateSize}, {"z", 'F', coordinateSize}, {"_", 'U', 1, 4},
              {"intensity", 'F', 4},     {"rgb", 'U', 4},            {"normal", 'F', 4, 3}};
  c.height = height;
  c.width = points.size() / height;
  for (const std::array<double, 3>& p : points) {
    auto put = [&](const void* v, size_t n) {
      const unsigned char* b = static_cast<const unsigned char*>(v);
      c.records.insert(c.records.end(), b, b + n);
    };
    for (int a = 0; a < 3; ++a) {
      if (coordinateSize == 4) {
        const float f = static_cast<float>(p[a]);
        put(&f, 4);
      } else {
        put(&p[a], 8);
      }
    }
    const unsigned char pad[4] = {0, 0, 0, 0};
    put(pad, 4);
    const float intensity = static_cast<float>(std::fabs(p[0]) * 3);
    put(&intensity, 4);
    const uint32_t rgb = 0xFF102030u;
    put(&rgb, 4);
    const float normal[3] = {0, 0, 1};
    put(normal, 12);
  }
  return c;
}

inline std::string pcdHeader(const PcdCloud& c, const char* data, bool withPadding) {
  std::string names, sizes, types, counts;
  for (const PcdFieldSpec& f : c.fields) {
    if (!withPadding && f.name == "_") continue;
    names += " " + f.name;
    sizes += " " + std::to_string(f.size);
    types += std::string(" ") + f.type;
    counts += " " + std::to_string(f.count);
  }
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS" + names + "\nSIZE" + sizes + "\nTYPE" +
         types + "\nCOUNT" + counts + "\nWIDTH " + std::to_string(c.width) + "\nHEIGHT " + std::to_string(c.height) +
         "\nVIEWPOINT " + c.viewpoint + "\nPOINTS " + std::to_string(c.points()) + "\nDATA " + data + "\n";
}

// One element as PCL's ascii writer prints it (floats to read back exactly).
inline std::string pcdValue(const unsigned char* b, char type, int size) {
  char buf[64];
  if (type == 'F' && size == 4) {
    float f;
    std::memcpy(&f, b, 4);
    if (std::isnan(f)) return "nan";
    std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(f));
  } else if (type == 'F') {
    double d;
    std::memcpy(&d, b, 8);
    if (std::isnan(d)) return "nan";
    std::snprintf(buf, sizeof buf, "%.17g", d);
  } else if (type == 'U') {
    uint64_t v = 0;
    std::memcpy(&v, b, static_cast<size_t>(size));
    std::snprintf(buf, sizeof buf, "%llu", static_cast<unsigned long long>(v));
  } else {
    int64_t v = 0;
    std::memcpy(&v, b, static_cast<size_t>(size));
    if (size < 8 && (v >> (8 * size - 1)) & 1) v -= int64_t{1} << (8 * size);  // sign-extend
    std::snprintf(buf, sizeof buf, "%lld", static_cast<long long>(v));
  }
  return buf;
}

inline std::string pcdAscii(const PcdCloud& c) {
  std::string s = pcdHeader(c, "ascii", true);
  const int record = c.recordBytes();
  for (uint64_t i = 0; i < c.points(); ++i) {
    const unsigned char* r = c.records.data() + i * record;
    std::string line;
    for (const PcdFieldSpec& f : c.fields) {
      for (int k = 0; k < f.count; ++k, r += f.size) line += (line.empty() ? "" : " ") + pcdValue(r, f.type, f.size);
    }
    s += line + "\n";
  }
  return s;
}

inline std::string pcdBinary(const PcdCloud& c) {
  return pcdHeader(c, "binary", true) + std::string(c.records.begin(), c.records.end());
}

inline std::string pcdCompressed(const PcdCloud& c) {
  const int record = c.recordBytes();
  std::vector<unsigned char> planes;
  int offset = 0;
  for (const PcdFieldSpec& f : c.fields) {
    if (f.name != "_")
      for (uint64_t i = 0; i < c.points(); ++i) {
        const unsigned char* b = c.records.data() + i * record + offset;
        planes.insert(planes.end(), b, b + f.bytes());
      }
    offset += f.bytes();
  }
  std::vector<unsigned char> packed(planes.size() + planes.size() / 16 + 64);
  const unsigned n = lzf_compress(planes.data(), static_cast<unsigned>(planes.size()), packed.data(),
                                  static_cast<unsigned>(packed.size()));
  if (n == 0) throw std::runtime_error("lzf_compress failed");
  auto le32 = [](uint32_t v) {
    return std::string{char(v & 0xFF), char((v >> 8) & 0xFF), char((v >> 16) & 0xFF), char(v >> 24)};
  };
  return pcdHeader(c, "binary_compressed", false) + le32(n) + le32(static_cast<uint32_t>(planes.size())) +
         std::string(packed.begin(), packed.begin() + n);
}

}  // namespace eodm::test
